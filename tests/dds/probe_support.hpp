#pragma once
// Building blocks of the generated probe samples (probe_samples_gen.cpp, from the IDL) and of the
// hand-written table probe: deterministic values that exercise what a wire format or a JSON
// mapping can get wrong — NaN, ±inf, −0.0, denormals and extremes among the doubles, integer
// extremes, every vector length from 0 to its bound, strings from empty to 6 kB with multi-byte
// UTF-8 — and a field-by-field comparison (doubles bit for bit) naming the first difference.
#include <bit>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "core/types.hpp"

namespace dcalnet::dds::probe_support {

/// Value k of sample i: mostly smooth over 9 decades, every 7th a special value.
double value(std::uint64_t i, std::uint64_t k);
/// A string of about (i·step) mod max_len bytes of ASCII and multi-byte UTF-8, never a NUL.
std::string text(std::uint64_t i, std::uint64_t step, std::size_t max_len, const std::string& prefix);

inline void gen(double& v, std::uint64_t i, std::uint64_t salt) { v = value(i, salt); }
inline void gen(float& v, std::uint64_t i, std::uint64_t salt) { v = static_cast<float>(value(i, salt)); }
inline void gen(bool& v, std::uint64_t i, std::uint64_t salt) { v = (i + salt) % 2 == 1; }
inline void gen(std::string& v, std::uint64_t i, std::uint64_t salt) {
  v = text(i, 97 + salt, (i + salt) % 11 == 0 ? 6000 : 600, "");
}
template <class I>
  requires std::is_integral_v<I>
void gen(I& v, std::uint64_t i, std::uint64_t salt) {
  switch ((i + salt) % 6) {
    case 0: v = std::numeric_limits<I>::max(); break;
    case 1: v = std::numeric_limits<I>::min(); break;
    default: v = static_cast<I>(i * 2654435761ULL + salt * 40503ULL); break;
  }
}
/// Bounded Eigen vectors: every length from 0 to the bound.
template <class V>
  requires requires { V::MaxRowsAtCompileTime; }
void gen(V& v, std::uint64_t i, std::uint64_t salt) {
  const auto bound = static_cast<std::uint64_t>(V::MaxRowsAtCompileTime);
  v.resize(static_cast<Eigen::Index>((i * 7 + salt) % (bound + 1)));
  for (Eigen::Index k = 0; k < v.size(); ++k) v[k] = value(i * 31 + salt, static_cast<std::uint64_t>(k));
}
/// Sequences: lengths 0..bound (0..24 when unbounded).
template <class T>
void gen_vector(std::vector<T>& v, std::uint64_t i, std::uint64_t salt, std::uint64_t bound) {
  v.resize((i * 5 + salt) % ((bound == 0 ? 24 : bound) + 1));
  for (std::size_t k = 0; k < v.size(); ++k) {
    T e{};
    gen(e, i * 13 + k, salt);
    v[k] = e;
  }
}
/// Keys: a few values per topic (so per-key order is exercised), one of them the maximum.
template <class I>
  requires std::is_integral_v<I>
void gen_key(I& v, std::uint64_t i) {
  v = i % 4 == 3 ? std::numeric_limits<I>::max() : static_cast<I>(i % 4);
}
inline void gen_key(std::string& v, std::uint64_t i) { v = i % 4 == 3 ? "cl\u00e9-3" : "key-" + std::to_string(i % 4); }
template <class E>
void gen_enum(E& v, std::uint64_t i, std::uint64_t salt, std::uint64_t count) {
  v = static_cast<E>((i + salt) % count);
}
inline bool present(std::uint64_t i, std::uint64_t salt) { return (i + salt) % 3 != 0; }
inline std::size_t length(std::uint64_t i, std::uint64_t salt, std::uint64_t bound) {
  return static_cast<std::size_t>((i + salt) % (bound + 1));
}

template <class T>
struct is_vector : std::false_type {};
template <class T>
struct is_vector<std::vector<T>> : std::true_type {};
template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};

/// The first difference between two samples, by member path.
struct Cmp {
  std::optional<std::string> d;

  template <class T>
  void field(const std::string& path, const T& a, const T& b) {
    if (d) return;
    if constexpr (std::is_floating_point_v<T>) {
      if (std::bit_cast<std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>>(a) !=
          std::bit_cast<std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>>(b))
        d = path + " differs: " + std::to_string(a) + " vs " + std::to_string(b);
    } else if constexpr (requires { T::MaxRowsAtCompileTime; }) {
      if (a.size() != b.size()) {
        d = path + " length " + std::to_string(a.size()) + " vs " + std::to_string(b.size());
        return;
      }
      for (Eigen::Index k = 0; k < a.size(); ++k) field(path + "[" + std::to_string(k) + "]", a[k], b[k]);
    } else if constexpr (is_vector<T>::value) {
      if (a.size() != b.size()) {
        d = path + " length " + std::to_string(a.size()) + " vs " + std::to_string(b.size());
        return;
      }
      for (std::size_t k = 0; k < a.size(); ++k) field(path + "[" + std::to_string(k) + "]", a[k], b[k]);
    } else if constexpr (is_optional<T>::value) {
      if (a.has_value() != b.has_value()) d = path + (a ? " present vs absent" : " absent vs present");
      else if (a) field(path, *a, *b);
    } else if constexpr (std::is_integral_v<T> || std::is_enum_v<T> || std::is_same_v<T, std::string>) {
      if (!(a == b)) d = path + " differs";
    } else {
      cmp_elem(*this, path, a, b);  // a generated struct (probe_samples_gen.cpp)
    }
  }
};

}  // namespace dcalnet::dds::probe_support
