#include "io/attributes.h"

#include <algorithm>
#include <cmath>

#include "io/parse_util.h"

namespace ptz::io::detail {
namespace {

bool integral(double v) { return v == std::floor(v); }

}  // namespace

void warn(PointSet& out, const std::string& message) {
  if (std::find(out.warnings.begin(), out.warnings.end(), message) == out.warnings.end())
    out.warnings.push_back(message);
}

int bits_for(const std::vector<uint16_t>& values) {
  for (uint16_t v : values)
    if (v > 255) return 16;
  return 8;
}

std::string colour_from_numbers(const std::vector<double>& values, PointSet& out) {
  bool all_integral = true;
  double lo = 0, hi = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    double v = values[i];
    if (!std::isfinite(v)) return "colour value " + format_number(v) + " (point " + std::to_string(i / 3 + 1) + ")";
    lo = std::min(lo, v), hi = std::max(hi, v);
    all_integral = all_integral && integral(v);
  }
  if (lo < 0 || hi > 65535 || (!all_integral && hi > 1))
    return "colour values range over " + format_number(lo) + ".." + format_number(hi) +
           ", neither integers 0..65535 nor fractions 0..1";
  out.colour.resize(values.size());
  if (hi <= 1) {  // the float convention; an all-0/1 file is black and white either way
    bool exact = true;
    for (size_t i = 0; i < values.size(); ++i) {
      double scaled = values[i] * 255;
      out.colour[i] = static_cast<uint16_t>(std::lround(scaled));
      exact = exact && std::fabs(scaled - out.colour[i]) < 1e-3;
    }
    if (!exact) warn(out, "colour: fractions 0..1 rounded to 8 bits");
    out.colour_bits = 8;
    return "";
  }
  for (size_t i = 0; i < values.size(); ++i) out.colour[i] = static_cast<uint16_t>(values[i]);
  out.colour_bits = hi <= 255 ? 8 : 16;
  return "";
}

std::string intensity_from_numbers(const std::vector<double>& values, PointSet& out) {
  bool all_integral = true;
  double lo = 0, hi = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    double v = values[i];
    if (!(v >= 0 && v <= 65535))
      return "intensity " + format_number(v) + " (point " + std::to_string(i + 1) + ") is outside 0..65535";
    lo = std::min(lo, v), hi = std::max(hi, v);
    all_integral = all_integral && integral(v);
  }
  out.intensity.resize(values.size());
  double scale = 1;
  if (!all_integral && hi <= 1) {
    scale = 65535;
    warn(out, "intensity: fractions 0..1 scaled to 0..65535");
  } else if (!all_integral) {
    warn(out, "intensity: non-integral values rounded to integers");
  }
  for (size_t i = 0; i < values.size(); ++i) out.intensity[i] = static_cast<uint16_t>(std::lround(values[i] * scale));
  out.intensity_bits = scale == 1 ? bits_for(out.intensity) : 16;
  return "";
}

void AlphaCheck::finish(PointSet& out) const {
  if (translucent_ == 0 || (zero_is_unset_ && nonzero_ == 0)) return;
  warn(out, "alpha ignored: " + std::to_string(translucent_) + " points are not opaque");
}

}  // namespace ptz::io::detail
