#include "probe_support.hpp"

#include <array>
#include <cmath>
#include <string_view>

namespace dcalnet::dds::probe_support {

double value(std::uint64_t i, std::uint64_t k) {
  using Lim = std::numeric_limits<double>;
  static const std::array<double, 9> kSpecial{Lim::quiet_NaN(), Lim::infinity(), -Lim::infinity(),
                                              -0.0, Lim::denorm_min(), Lim::max(), Lim::lowest(),
                                              Lim::min(), 1.0 / 3.0};
  if ((i + k) % 7 == 0) return kSpecial[(i + k) / 7 % kSpecial.size()];
  return std::sin(0.37 * static_cast<double>(i) + 1.3 * static_cast<double>(k)) *
         std::pow(10.0, static_cast<double>((i + 3 * k) % 9) - 4.0);
}

std::string text(std::uint64_t i, std::uint64_t step, std::size_t max_len, const std::string& prefix) {
  static const std::array<std::string_view, 12> kTokens{
      "abc", "XYZ", "0123456789", " ", ".,;:!?", "-_/\\", "\"'<>&", "{}[]()",
      "\u0398\u0302", "\u03c3\u2081", "\u00e9\u00e8", "\u2713"};  // Θ̂ σ₁ éè ✓
  std::string s(prefix);
  const std::size_t len = (i * step) % max_len;
  for (std::size_t k = 0; s.size() < len; ++k) s += kTokens[(i + k * 5) % kTokens.size()];
  return s;
}

}  // namespace dcalnet::dds::probe_support
