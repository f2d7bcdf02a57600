#pragma once
// Little-endian encoding of MCAP's primitive types (spec "Serialization"): fixed-width integers,
// strings and byte arrays prefixed by their u32 (or u64) length, maps/arrays by their byte length.
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

namespace dcalnet::mcap::bin {

template <class T>
void put(std::string& o, T v) {
  unsigned char b[sizeof(T)];
  for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = static_cast<unsigned char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xffu);
  o.append(reinterpret_cast<const char*>(b), sizeof(T));
}
inline void put_str(std::string& o, std::string_view s) {
  put<std::uint32_t>(o, static_cast<std::uint32_t>(s.size()));
  o.append(s);
}
inline void put_bytes64(std::string& o, std::string_view s) {
  put<std::uint64_t>(o, s.size());
  o.append(s);
}

/// A bounds-checked cursor over one record's content; any overrun throws Short (the reader turns
/// it into "record too short for field X").
struct Short : std::runtime_error {
  using std::runtime_error::runtime_error;
};
class Cursor {
 public:
  explicit Cursor(std::string_view d) : d_(d) {}
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(d_[p_ + i])) << (8 * i);
    p_ += sizeof(T);
    return static_cast<T>(v);
  }
  std::string_view take(std::uint64_t n, const char* what) {
    need(n, what);
    std::string_view s = d_.substr(p_, static_cast<std::size_t>(n));
    p_ += static_cast<std::size_t>(n);
    return s;
  }
  std::string str(const char* what) { return std::string(take(get<std::uint32_t>(what), what)); }
  std::string_view rest() { return take(d_.size() - p_, "data"); }
  bool done() const { return p_ == d_.size(); }
  std::size_t pos() const { return p_; }

 private:
  void need(std::uint64_t n, const char* what) const {
    if (n > d_.size() - p_) throw Short(std::string("record too short for field '") + what + "'");
  }
  std::string_view d_;
  std::size_t p_ = 0;
};

}  // namespace dcalnet::mcap::bin
