// A minimal JSON writer for --json output (objects, arrays, strings, numbers).
#pragma once
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "text.h"

namespace ptz::cli {

class Json {
 public:
  void begin_object() {
    sep();
    s_ += '{';
    first_ = true;
  }
  void end_object() {
    s_ += '}';
    first_ = false;
  }
  void begin_array() {
    sep();
    s_ += '[';
    first_ = true;
  }
  void end_array() {
    s_ += ']';
    first_ = false;
  }
  void key(const std::string& k) {
    sep();
    quote(k);
    s_ += ':';
    first_ = true;
  }
  void value(const std::string& v) {
    sep();
    quote(v);
  }
  void value(const char* v) { value(std::string(v)); }
  void value(bool v) {
    sep();
    s_ += v ? "true" : "false";
  }
  void value(uint64_t v) {
    sep();
    s_ += std::to_string(v);
  }
  void value(int v) {
    sep();
    s_ += std::to_string(v);
  }
  void value(double v) {
    sep();
    if (!std::isfinite(v)) {
      s_ += "null";
      return;
    }
    // The shortest form that reads back as the same double: origins and steps must
    // survive exactly (with "%.6g" a UTM origin was off by metres).
    char b[32];
    for (int digits = 6; digits <= 17; ++digits) {
      std::snprintf(b, sizeof b, "%.*g", digits, v);
      if (std::strtod(b, nullptr) == v) break;
    }
    s_ += b;
  }
  template <class T>
  void field(const std::string& k, const T& v) {
    key(k);
    value(v);
  }
  // "k": [v0, v1, ...] from any range of values.
  template <class R>
  void array_field(const std::string& k, const R& values) {
    key(k);
    begin_array();
    for (const auto& v : values) value(v);
    end_array();
  }
  const std::string& str() const { return s_; }

 private:
  void sep() {
    if (!first_) s_ += ',';
    first_ = false;
  }
  // JSON strings are Unicode: control characters are written as \u escapes, and a
  // byte that is not UTF-8 (a file name in another encoding) as \udcNN, as
  // Python's surrogateescape does, so that the name can be told apart and recovered.
  void quote(const std::string& v) {
    s_ += '"';
    const auto* p = reinterpret_cast<const unsigned char*>(v.data());
    for (size_t i = 0; i < v.size();) {
      const size_t len = utf8_sequence(p + i, v.size() - i);
      const uint32_t cp = len == 2 ? ((p[i] & 0x1Fu) << 6) | (p[i + 1] & 0x3Fu) : p[i];
      char b[8];
      if (len == 0) {
        std::snprintf(b, sizeof b, "\\udc%02x", p[i]);
        s_ += b;
        ++i;
        continue;
      }
      if (len <= 2 && is_control(cp)) {
        std::snprintf(b, sizeof b, "\\u%04x", unsigned(cp));
        s_ += b;
      } else if (p[i] == '"' || p[i] == '\\') {
        s_ += '\\';
        s_ += char(p[i]);
      } else {
        s_.append(v, i, len);
      }
      i += len;
    }
    s_ += '"';
  }
  std::string s_;
  bool first_ = true;
};

}  // namespace ptz::cli
