#pragma once
// The rules that turn the colour and intensity values a reader found into the
// 8- or 16-bit arrays of PointSet, shared by every format so that one value
// means the same whatever file it came from.  docs/cli.md lists them for users.
#include <cstdint>
#include <string>
#include <vector>

#include "io/io.h"

namespace ptz::io::detail {

// Adds a warning unless the same text is there already.
void warn(PointSet& out, const std::string& message);

// 8 when every value is below 256, else 16.
int bits_for(const std::vector<uint16_t>& values);

// Colour given as plain numbers (text columns, OBJ, OFF), 3 per kept point:
//   every value within 0..1: fractions, round(v * 255), 8 bits;
//   integers 0..255: 8 bits; integers 0..65535, some above 255: 16 bits.
// Fills out.colour and out.colour_bits and returns "", or returns why the
// values are not colour (out is then unchanged).
std::string colour_from_numbers(const std::vector<double>& values, PointSet& out);

// Intensity given as numbers of any type, one per kept point:
//   integers 0..65535 as they are: 8 bits when all are below 256, else 16;
//   fractions within 0..1 (some non-integral): round(v * 65535), 16 bits, with a warning;
//   other values within 0..65535: rounded to the nearest integer, with a warning.
// Fills out.intensity and out.intensity_bits and returns "", or returns why the
// values are not intensities (outside 0..65535, NaN); out is then unchanged.
std::string intensity_from_numbers(const std::vector<double>& values, PointSet& out);

// Alpha is not kept; a warning says so when it held anything but "opaque"
// (and, where the format uses 0 for "not set", anything but all zeros).
class AlphaCheck {
 public:
  explicit AlphaCheck(double opaque, bool zero_is_unset = false) : opaque_(opaque), zero_is_unset_(zero_is_unset) {}
  void see(double alpha) {
    translucent_ += alpha != opaque_;
    nonzero_ += alpha != 0;
  }
  void finish(PointSet& out) const;

 private:
  double opaque_;
  bool zero_is_unset_;
  uint64_t translucent_ = 0, nonzero_ = 0;
};

}  // namespace ptz::io::detail
