#pragma once
// Outbox<T>: telemetry written off the loop's critical path, nothing lost.
//
// The loop post()s a sample (a copy into a preallocated ring: no allocation once every slot held
// a full-size message, no system call, no wake-up unless the ring is half full); the outbox's own
// thread writes the samples in order, waking about every millisecond, so a fast lockstep loop
// costs one wake-up per batch, not per sample. A full ring blocks the poster until the thread
// catches up (back-pressure, counted): the run slows down instead of losing data. flush() waits
// until everything posted is written and the readers acknowledged it. (How far the readers may
// lag is the service's flow control: the plant's, see plant_service.hpp.)
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "dds/participant.hpp"

namespace dcalnet::svc {

template <class T>
class Outbox {
 public:
  /// `writer` must outlive the outbox.
  Outbox(dds::Writer<T>& writer, std::size_t capacity) : writer_(writer), slots_(capacity < 2 ? 2 : capacity) {
    thread_ = std::thread([this] { run(); });
  }
  ~Outbox() {
    {
      std::lock_guard lk(m_);
      quit_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Outbox(const Outbox&) = delete;
  Outbox& operator=(const Outbox&) = delete;

  /// Queues a copy of `v`; blocks while the ring is full.
  void post(const T& v) {
    std::unique_lock lk(m_);
    if (count_ == slots_.size()) {
      ++blocked_;
      cv_.notify_all();
      space_.wait(lk, [&] { return count_ < slots_.size() || quit_; });
      if (quit_) return;
    }
    slots_[(head_ + count_) % slots_.size()] = v;
    ++count_;
    ++posted_;
    if (count_ * 2 >= slots_.size()) cv_.notify_all();  // half full: don't wait for the tick
  }

  /// Waits until every posted sample is written and acknowledged by the reliable readers — at
  /// most `timeout`, and no longer than until `give_up()` says so (checked every 20 ms).
  bool flush(std::chrono::milliseconds timeout, const std::function<bool()>& give_up = {}) {
    using Clock = std::chrono::steady_clock;
    constexpr auto kSlice = std::chrono::milliseconds(20);
    const auto until = Clock::now() + timeout;
    const auto abandoned = [&] { return give_up && give_up(); };
    {
      std::unique_lock lk(m_);
      cv_.notify_all();
      while (!(count_ == 0 && !writing_)) {
        if (Clock::now() >= until || abandoned()) return false;
        space_.wait_until(lk, std::min(until, Clock::now() + kSlice));
      }
    }
    while (true) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
      if (writer_.wait_for_acknowledgments(std::clamp(left, std::chrono::milliseconds(0), kSlice))) return true;
      if (left <= kSlice || abandoned()) return false;
    }
  }

  std::uint64_t posted() const { std::lock_guard lk(m_); return posted_; }
  std::uint64_t written() const { std::lock_guard lk(m_); return written_; }
  std::uint64_t failed() const { std::lock_guard lk(m_); return failed_; }
  /// Times the poster found the ring full and waited.
  std::uint64_t blocked() const { std::lock_guard lk(m_); return blocked_; }

 private:
  void run() {
    T v{};
    std::unique_lock lk(m_);
    while (true) {
      cv_.wait_for(lk, std::chrono::milliseconds(1), [&] { return quit_ || count_ * 2 >= slots_.size(); });
      if (count_ == 0 && quit_) break;
      while (count_ > 0) {
        v = slots_[head_];
        head_ = (head_ + 1) % slots_.size();
        --count_;
        writing_ = true;
        lk.unlock();
        space_.notify_all();
        const bool ok = writer_.write(v);
        lk.lock();
        writing_ = false;
        ++written_;
        if (!ok) ++failed_;
      }
      space_.notify_all();
    }
  }

  dds::Writer<T>& writer_;
  mutable std::mutex m_;
  std::condition_variable cv_, space_;
  std::vector<T> slots_;
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t posted_ = 0, written_ = 0, failed_ = 0, blocked_ = 0;
  bool writing_ = false, quit_ = false;
  std::thread thread_;
};

}  // namespace dcalnet::svc
