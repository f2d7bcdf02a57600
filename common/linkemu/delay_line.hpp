#pragma once
// DelayLine<T>: holds samples until their release tick (ns in realtime, steps in lockstep).
//
// In-order copies get release = max(due, previous in-order release), so jitter never reorders a
// link; their releases are monotone and they live in a FIFO. Copies the emulator marked
// `reordered` skip that rule and wait in a second queue sorted by release, which is the only way a
// sample overtakes (or is overtaken by) another. Both queues are preallocated; a queue that fills
// up doubles (counted in growths()) rather than dropping, so the line never adds loss of its own.
// The in-order path never allocates once warm (slots are copy-assigned, popped by swap); the rare
// reordered path may, for a T holding heap memory.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

namespace dcalnet::linkemu {

template <class T>
class DelayLine {
 public:
  explicit DelayLine(std::size_t capacity = 1024) : fifo_(std::max<std::size_t>(capacity, 2)) {
    late_.reserve(std::max<std::size_t>(capacity / 4, 16));
  }

  /// Queues a copy due at `due` (arrival + delay, in ticks). Returns the release tick it got.
  std::int64_t push(const T& value, std::int64_t due, bool reordered = false) {
    if (reordered) {
      if (late_.size() == late_.capacity()) ++growths_;
      const auto pos = std::upper_bound(late_.begin(), late_.end(), due,
                                        [](std::int64_t d, const Item& it) { return d < it.release; });
      late_.insert(pos, Item{value, due});  // shifts within capacity: no allocation when not full
      return due;
    }
    const std::int64_t release = std::max(due, last_in_order_);
    last_in_order_ = release;
    if (count_ == fifo_.size()) grow();
    auto& slot = fifo_[(head_ + count_) % fifo_.size()];
    slot.value = value;  // copy-assign reuses the slot's storage
    slot.release = release;
    ++count_;
    return release;
  }

  /// Moves the earliest copy with release <= now into `out`; false if none is due.
  bool pop(std::int64_t now, T& out) {
    const bool fifo_ready = count_ > 0 && fifo_[head_].release <= now;
    const bool late_ready = !late_.empty() && late_.front().release <= now;
    if (!fifo_ready && !late_ready) return false;
    // Ties go to the in-order queue: a reordered copy overtakes only when strictly earlier.
    using std::swap;  // swap, not move: both sides keep their heap capacity for the next sample
    if (fifo_ready && (!late_ready || fifo_[head_].release <= late_.front().release)) {
      swap(out, fifo_[head_].value);
      head_ = (head_ + 1) % fifo_.size();
      --count_;
    } else {
      swap(out, late_.front().value);
      late_.erase(late_.begin());
    }
    return true;
  }

  /// Tick of the next release, if anything is queued.
  std::optional<std::int64_t> next_release() const {
    std::optional<std::int64_t> r;
    if (count_ > 0) r = fifo_[head_].release;
    if (!late_.empty() && (!r || late_.front().release < *r)) r = late_.front().release;
    return r;
  }

  std::size_t size() const { return count_ + late_.size(); }
  bool empty() const { return size() == 0; }
  std::size_t growths() const { return growths_; }

  /// Forgets every queued copy and the in-order release floor (e.g. between runs).
  void clear() {
    head_ = count_ = 0;
    late_.clear();
    last_in_order_ = std::numeric_limits<std::int64_t>::min();
  }

 private:
  struct Item {
    T value{};
    std::int64_t release = 0;
  };

  void grow() {
    std::vector<Item> bigger(fifo_.size() * 2);
    for (std::size_t i = 0; i < count_; ++i) bigger[i] = std::move(fifo_[(head_ + i) % fifo_.size()]);
    fifo_ = std::move(bigger);
    head_ = 0;
    ++growths_;
  }

  std::vector<Item> fifo_;  ///< ring buffer of in-order copies
  std::size_t head_ = 0, count_ = 0;
  std::vector<Item> late_;  ///< reordered copies, sorted by release (stable for equal ticks)
  std::int64_t last_in_order_ = std::numeric_limits<std::int64_t>::min();
  std::size_t growths_ = 0;
};

}  // namespace dcalnet::linkemu
