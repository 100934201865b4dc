#pragma once
// Helpers shared by the format readers: errors, number parsing, line/token
// scanning, and endian-independent loading of binary scalars.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "io/io.h"

namespace ptz::io::detail {

// The readers throw this; the public API catches it and prefixes the input name.
struct ParseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void fail(const std::string& message);
[[noreturn]] void fail_at(size_t line, const std::string& message);  // "line N: message"

// Quotes a token for an error message, shortened so a binary blob cannot
// produce a megabyte-long "one line" reason.
std::string quote(std::string_view token);

// A number for a message: up to 9 significant digits ("300", "0.25", "nan").
std::string format_number(double v);

// Appends a point, or counts it as dropped when any coordinate is NaN/inf;
// true when kept (its attributes are then to be appended too).
inline bool add_point(PointSet& out, double x, double y, double z) {
  if (std::isfinite(x) && std::isfinite(y) && std::isfinite(z)) {
    out.xyz.push_back(x);
    out.xyz.push_back(y);
    out.xyz.push_back(z);
    return true;
  }
  ++out.dropped;
  return false;
}

// Reserves room for `declared` points, but never more than `available_bytes`
// could hold at `min_bytes_per_point`: a lying header must not cause a huge
// allocation.
void reserve_points(PointSet& out, uint64_t declared, uint64_t available_bytes, uint64_t min_bytes_per_point);

// Whole-token number parsing (no surrounding spaces).  Accepts a leading '+',
// "nan" and "inf".  Overflow gives +-inf (then dropped as non-finite).
bool parse_double(std::string_view token, double& value);
bool parse_u64(std::string_view token, uint64_t& value);
bool parse_i64(std::string_view token, int64_t& value);

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }
std::string_view trim(std::string_view s);
bool starts_with(std::string_view s, std::string_view prefix);
std::string lower(std::string_view s);

// Iterates over the lines of a text, without their "\n" or "\r\n".
class LineReader {
 public:
  LineReader(const char* begin, const char* end, size_t first_line_number = 1)
      : pos_(begin), end_(end), next_number_(first_line_number) {}
  bool next(std::string_view& line);
  size_t line_number() const { return next_number_ - 1; }  // of the line last returned
  const char* position() const { return pos_; }            // start of the next line
  size_t remaining() const { return static_cast<size_t>(end_ - pos_); }

 private:
  const char* pos_;
  const char* end_;
  size_t next_number_;
};

// Splits one line into tokens.  With `commas`, ',' is a separator like white
// space (XYZ/CSV exports), and runs of separators count as one.
class Tokens {
 public:
  explicit Tokens(std::string_view line, bool commas = false) : rest_(line), commas_(commas) {}
  bool next(std::string_view& token);
  bool empty();  // true when no token is left

 private:
  bool separator(char c) const { return is_space(c) || (commas_ && c == ','); }
  std::string_view rest_;
  bool commas_;
};

// Reads the first three tokens of a line as x, y, z (further tokens are
// ignored) and throws "line N: ..." when there are fewer or one is not a number.
void parse_xyz_columns(Tokens& tokens, size_t line, double xyz[3]);

// Binary scalar types shared by PLY and PCD.
enum class Scalar : uint8_t { I8, U8, I16, U16, I32, U32, I64, U64, F32, F64 };
size_t scalar_size(Scalar type);
bool scalar_is_integer(Scalar type);
// Loads a scalar stored little- or big-endian at p (assembled from bytes, so
// the host byte order and alignment do not matter).
double load_scalar(const uint8_t* p, Scalar type, bool big_endian);
// Loads an integer list count; false when it is negative or not an integer type.
bool load_count(const uint8_t* p, Scalar type, bool big_endian, uint64_t& count);
uint32_t load_u32_le(const uint8_t* p);

}  // namespace ptz::io::detail
