// An interval of allowed values with open or closed ends, printed in the usual notation:
// "(0, 1]". The spec's ranges are written with it, both those of scene_validation.cpp and those
// the contact sub-models declare for their parameters (contact/sub_model_registry.hpp).
#pragma once

#include <charconv>
#include <cmath>
#include <string>

namespace crater {

struct Interval {
  double lo;
  double hi;
  bool lo_closed;
  bool hi_closed;

  static constexpr Interval open(double lo, double hi) { return {lo, hi, false, false}; }
  static constexpr Interval closed(double lo, double hi) { return {lo, hi, true, true}; }
  static constexpr Interval left_open(double lo, double hi) { return {lo, hi, false, true}; }
  static constexpr Interval right_open(double lo, double hi) { return {lo, hi, true, false}; }

  // NaN fails every comparison; infinities are refused even when a bound is derived and huge.
  bool contains(double x) const {
    const bool lo_ok = lo_closed ? x >= lo : x > lo;
    const bool hi_ok = hi_closed ? x <= hi : x < hi;
    return lo_ok && hi_ok && std::isfinite(x);
  }
};

// Bounds are often derived (a needed height, a Rayleigh time): six digits read better there.
inline std::string format_bound(double value) {
  char buffer[32];
  const auto result =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 6);
  return std::string(buffer, result.ptr);
}

// "(0, 1]". Appends rather than `"literal" + std::string`, which trips GCC 12's false -Wrestrict.
inline std::string interval_text(const Interval& range) {
  std::string text(range.lo_closed ? "[" : "(");
  text.append(format_bound(range.lo)).append(", ").append(format_bound(range.hi));
  text.append(range.hi_closed ? "]" : ")");
  return text;
}

}  // namespace crater
