#include "io/parse_util.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace ptz::io::detail {

void fail(const std::string& message) { throw ParseError(message); }

void fail_at(size_t line, const std::string& message) {
  throw ParseError("line " + std::to_string(line) + ": " + message);
}

std::string quote(std::string_view token) {
  constexpr size_t kMax = 40;
  std::string q = "'";
  for (char c : token.substr(0, kMax)) q += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  if (token.size() > kMax) q += "...";
  return q + "'";
}

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

void reserve_points(PointSet& out, uint64_t declared, uint64_t available_bytes, uint64_t min_bytes_per_point) {
  uint64_t fit = min_bytes_per_point ? available_bytes / min_bytes_per_point + 1 : available_bytes;
  out.xyz.reserve(static_cast<size_t>(std::min(declared, fit)) * 3);
}

// from_chars rejects '+' and reports overflow instead of returning inf, so those
// two cases are handled here; strtod is used only for the rare out-of-range text.
bool parse_double(std::string_view token, double& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ptr != end) return false;
  if (ec == std::errc()) return true;
  if (ec != std::errc::result_out_of_range) return false;
  std::string copy(token);
  value = std::strtod(copy.c_str(), nullptr);  // gives +-HUGE_VAL or a tiny/zero value
  return true;
}

bool parse_u64(std::string_view token, uint64_t& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, value);
  return ec == std::errc() && ptr == end && !token.empty();
}

bool parse_i64(std::string_view token, int64_t& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, value);
  return ec == std::errc() && ptr == end && !token.empty();
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  return r;
}

bool LineReader::next(std::string_view& line) {
  if (pos_ >= end_) return false;
  const char* nl = static_cast<const char*>(std::memchr(pos_, '\n', static_cast<size_t>(end_ - pos_)));
  const char* stop = nl ? nl : end_;
  line = std::string_view(pos_, static_cast<size_t>(stop - pos_));
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = nl ? nl + 1 : end_;
  ++next_number_;
  return true;
}

bool Tokens::next(std::string_view& token) {
  size_t i = 0;
  while (i < rest_.size() && separator(rest_[i])) ++i;
  if (i == rest_.size()) {
    rest_ = {};
    return false;
  }
  size_t j = i;
  while (j < rest_.size() && !separator(rest_[j])) ++j;
  token = rest_.substr(i, j - i);
  rest_.remove_prefix(j);
  return true;
}

bool Tokens::empty() {
  while (!rest_.empty() && separator(rest_.front())) rest_.remove_prefix(1);
  return rest_.empty();
}

void parse_xyz_columns(Tokens& tokens, size_t line, double xyz[3]) {
  for (int i = 0; i < 3; ++i) {
    std::string_view tok;
    if (!tokens.next(tok)) fail_at(line, "expected 3 numbers (x y z) but found " + std::to_string(i));
    if (!parse_double(tok, xyz[i])) fail_at(line, quote(tok) + " is not a number");
  }
}

size_t scalar_size(Scalar type) {
  switch (type) {
    case Scalar::I8:
    case Scalar::U8: return 1;
    case Scalar::I16:
    case Scalar::U16: return 2;
    case Scalar::I32:
    case Scalar::U32:
    case Scalar::F32: return 4;
    case Scalar::I64:
    case Scalar::U64:
    case Scalar::F64: return 8;
  }
  return 0;
}

bool scalar_is_integer(Scalar type) { return type != Scalar::F32 && type != Scalar::F64; }

namespace {
template <size_t N>
uint64_t load_bits(const uint8_t* p, bool big_endian) {
  uint64_t v = 0;
  for (size_t i = 0; i < N; ++i) {
    size_t byte = big_endian ? i : N - 1 - i;
    v = (v << 8) | p[byte];
  }
  return v;
}
}  // namespace

uint32_t load_u32_le(const uint8_t* p) { return static_cast<uint32_t>(load_bits<4>(p, false)); }

double load_scalar(const uint8_t* p, Scalar type, bool big_endian) {
  switch (type) {
    case Scalar::I8: return static_cast<int8_t>(p[0]);
    case Scalar::U8: return p[0];
    case Scalar::I16: return static_cast<int16_t>(load_bits<2>(p, big_endian));
    case Scalar::U16: return static_cast<uint16_t>(load_bits<2>(p, big_endian));
    case Scalar::I32: return static_cast<int32_t>(load_bits<4>(p, big_endian));
    case Scalar::U32: return static_cast<uint32_t>(load_bits<4>(p, big_endian));
    case Scalar::I64: return static_cast<double>(static_cast<int64_t>(load_bits<8>(p, big_endian)));
    case Scalar::U64: return static_cast<double>(load_bits<8>(p, big_endian));
    case Scalar::F32: {
      uint32_t bits = static_cast<uint32_t>(load_bits<4>(p, big_endian));
      float f;
      std::memcpy(&f, &bits, sizeof f);
      return f;
    }
    case Scalar::F64: {
      uint64_t bits = load_bits<8>(p, big_endian);
      double d;
      std::memcpy(&d, &bits, sizeof d);
      return d;
    }
  }
  return 0;
}

bool load_count(const uint8_t* p, Scalar type, bool big_endian, uint64_t& count) {
  if (!scalar_is_integer(type)) return false;
  double v = load_scalar(p, type, big_endian);  // exact: counts are at most 32-bit in PLY
  if (v < 0) return false;
  count = static_cast<uint64_t>(v);
  return true;
}

}  // namespace ptz::io::detail
