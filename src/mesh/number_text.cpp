// Reading numbers from mesh text, and quoting a token for a message: shared
// by the PLY, OFF and OBJ readers, so that each file format names the same
// fault the same way.
#include <cmath>
#include <limits>

#include "mesh/mesh_internal.hpp"

namespace normpack::mesh_detail {
namespace {

// Whether syntactically valid decimal text (sign, digits, point, exponent)
// has a magnitude below one. Called only for text std::from_chars found out
// of range, so the value is far from one and the position of its leading
// digit against its exponent decides.
bool magnitude_below_one(std::string_view s) {
  constexpr long long kFar = 1'000'000'000'000'000;
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) s.remove_prefix(1);
  std::size_t e = s.find_first_of("eE");
  const std::string_view mantissa = s.substr(0, e);
  long long exponent = 0;
  if (e != std::string_view::npos) {
    std::string_view x = s.substr(e + 1);
    const bool negative = !x.empty() && x[0] == '-';
    if (!x.empty() && (x[0] == '-' || x[0] == '+')) x.remove_prefix(1);
    const auto r = std::from_chars(x.data(), x.data() + x.size(), exponent);
    // An exponent beyond 64 bits decides by its sign alone; one beyond
    // 10^15 as well, so that adding the lead cannot overflow.
    if (r.ec == std::errc::result_out_of_range || exponent > kFar) return negative;
    if (negative) exponent = -exponent;
  }
  // Decimal position of the leading non-zero digit: 0 for "1.5", -3 for "0.0012".
  long long lead = 0;
  bool seen_point = false, seen_digit = false;
  long long integer_digits = 0, leading_fraction_zeros = 0;
  for (const char c : mantissa) {
    if (c == '.') {
      seen_point = true;
    } else if (!seen_point) {
      if (seen_digit || c != '0') {
        seen_digit = true;
        ++integer_digits;
      }
    } else if (!seen_digit) {
      if (c != '0') {
        seen_digit = true;
        lead = -(leading_fraction_zeros + 1);
        break;
      }
      ++leading_fraction_zeros;
    }
  }
  if (integer_digits > 0) lead = integer_digits - 1;
  if (lead > kFar) return false;  // more digits than memory holds; for form's sake
  return lead + exponent < 0;
}

}  // namespace

template <class T>
RealText parse_real(std::string_view text, T& v) {
  std::string_view s = text;
  if (s.size() > 1 && s[0] == '+') s.remove_prefix(1);
  if (s.size() != text.size() && (s[0] == '-' || s[0] == '+')) return RealText::not_a_number;  // "+-1"
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, v);
  if (r.ptr != end || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) return RealText::not_a_number;
  if (r.ec == std::errc()) return RealText::ok;
  if (!magnitude_below_one(s)) return RealText::out_of_range;
  // Nearer zero than T's least subnormal: IEEE conversion gives zero of the
  // text's sign (std::from_chars only reports it out of range).
  v = std::copysign(T(0), s[0] == '-' ? T(-1) : T(1));
  return RealText::ok;
}

template RealText parse_real<float>(std::string_view, float&);
template RealText parse_real<double>(std::string_view, double&);

}  // namespace normpack::mesh_detail
