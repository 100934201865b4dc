// A minimal JSON writer for --json output (objects, arrays, strings, numbers).
#pragma once
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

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
  void quote(const std::string& v) {
    s_ += '"';
    for (unsigned char c : v) {
      if (c == '"' || c == '\\') {
        s_ += '\\';
        s_ += char(c);
      } else if (c < 0x20) {
        char b[8];
        std::snprintf(b, sizeof b, "\\u%04x", c);
        s_ += b;
      } else
        s_ += char(c);
    }
    s_ += '"';
  }
  std::string s_;
  bool first_ = true;
};

}  // namespace ptz::cli
