#pragma once
// A bounded ring buffer: push() overwrites the oldest element once full, so memory is fixed at
// construction (capacity × sizeof(T)) whatever the run's length; what was overwritten is counted.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace dcalnet::live {

template <class T>
class RingBuffer {
 public:
  explicit RingBuffer(std::size_t capacity) : buf_(capacity) {
    if (capacity == 0) throw std::invalid_argument("RingBuffer capacity must be > 0");
  }
  void push(const T& v) {
    buf_[(head_ + size_) % buf_.size()] = v;
    if (size_ < buf_.size()) ++size_;
    else {
      head_ = (head_ + 1) % buf_.size();
      ++overwritten_;
    }
  }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return buf_.size(); }
  bool empty() const { return size_ == 0; }
  /// i = 0 is the oldest element kept.
  const T& operator[](std::size_t i) const { return buf_[(head_ + i) % buf_.size()]; }
  T& operator[](std::size_t i) { return buf_[(head_ + i) % buf_.size()]; }
  const T& back() const { return (*this)[size_ - 1]; }
  T& back() { return (*this)[size_ - 1]; }
  const T& front() const { return (*this)[0]; }
  std::uint64_t overwritten() const { return overwritten_; }
  void clear() { head_ = size_ = 0; }

 private:
  std::vector<T> buf_;
  std::size_t head_ = 0, size_ = 0;
  std::uint64_t overwritten_ = 0;
};

}  // namespace dcalnet::live
