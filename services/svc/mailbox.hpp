#pragma once
// Mailbox<T>: a bounded queue between a DDS listener thread and a service loop. Slots are
// preallocated and exchanged by copy-assignment into kept storage, so once every slot has held a
// message of full size (bounded Eigen vectors, short strings) push/pop allocate nothing.
// A full mailbox drops the new item and counts it (the loop is too slow: that is a finding).
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <vector>

namespace dcalnet::svc {

template <class T>
class Mailbox {
 public:
  explicit Mailbox(std::size_t capacity) : slots_(capacity) {}

  /// False (and counted) if full.
  bool push(const T& v, std::int64_t stamp_ns = 0) {
    {
      std::lock_guard lk(m_);
      if (count_ == slots_.size()) {
        ++dropped_;
        return false;
      }
      Slot& s = slots_[(head_ + count_) % slots_.size()];
      s.value = v;
      s.stamp_ns = stamp_ns;
      ++count_;
      ++pushed_;
    }
    cv_.notify_one();
    return true;
  }

  /// Takes the oldest item; false if empty.
  bool pop(T& out, std::int64_t* stamp_ns = nullptr) {
    std::lock_guard lk(m_);
    return pop_locked(out, stamp_ns);
  }

  /// Waits up to `timeout` for an item.
  template <class Rep, class Period>
  bool pop_wait(T& out, std::chrono::duration<Rep, Period> timeout, std::int64_t* stamp_ns = nullptr) {
    std::unique_lock lk(m_);
    if (!cv_.wait_for(lk, timeout, [&] { return count_ > 0; })) return false;
    return pop_locked(out, stamp_ns);
  }

  std::uint64_t dropped() const {
    std::lock_guard lk(m_);
    return dropped_;
  }
  std::uint64_t pushed() const {
    std::lock_guard lk(m_);
    return pushed_;
  }
  std::size_t size() const {
    std::lock_guard lk(m_);
    return count_;
  }

 private:
  struct Slot {
    T value{};
    std::int64_t stamp_ns = 0;
  };
  bool pop_locked(T& out, std::int64_t* stamp_ns) {
    if (count_ == 0) return false;
    Slot& s = slots_[head_];
    out = s.value;
    if (stamp_ns) *stamp_ns = s.stamp_ns;
    head_ = (head_ + 1) % slots_.size();
    --count_;
    return true;
  }

  mutable std::mutex m_;
  std::condition_variable cv_;
  std::vector<Slot> slots_;
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t dropped_ = 0, pushed_ = 0;
};

}  // namespace dcalnet::svc
