// File names and file content in the tool's messages: a name is any bytes but '/'
// and NUL, so before it reaches a terminal or JSON its control characters and the
// bytes that are not UTF-8 are escaped.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace ptz::cli {

// The length of the well-formed UTF-8 sequence at s[0, n) (1 to 4), or 0 when s[0]
// starts none (overlong forms, surrogates and code points past U+10FFFF included).
inline size_t utf8_sequence(const unsigned char* s, size_t n) {
  const unsigned char c = s[0];
  if (c < 0x80) return 1;
  size_t len;
  uint32_t cp;
  if (c >= 0xC2 && c <= 0xDF)
    len = 2, cp = c & 0x1F;
  else if (c >= 0xE0 && c <= 0xEF)
    len = 3, cp = c & 0x0F;
  else if (c >= 0xF0 && c <= 0xF4)
    len = 4, cp = c & 0x07;
  else
    return 0;
  if (n < len) return 0;
  for (size_t i = 1; i < len; ++i) {
    if ((s[i] & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (s[i] & 0x3F);
  }
  if ((len == 3 && (cp < 0x800 || (cp >= 0xD800 && cp <= 0xDFFF))) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)))
    return 0;
  return len;
}

// A control character, C0, DEL or C1 (U+0080 to U+009F, which terminals also obey).
inline bool is_control(uint32_t cp) { return cp < 0x20 || (cp >= 0x7F && cp <= 0x9F); }

// `s` safe to print on a terminal: control characters and bytes that are not UTF-8
// become \xNN, a backslash \\, so that no name can move the cursor or change colours.
inline std::string printable(const std::string& s) {
  std::string out;
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  for (size_t i = 0; i < s.size();) {
    const size_t len = utf8_sequence(p + i, s.size() - i);
    const uint32_t cp = len == 2 ? ((p[i] & 0x1Fu) << 6) | (p[i + 1] & 0x3Fu) : p[i];
    if (len == 0 || (len <= 2 && is_control(cp))) {
      for (size_t k = 0; k < (len ? len : 1); ++k) {
        char b[8];
        std::snprintf(b, sizeof b, "\\x%02x", p[i + k]);
        out += b;
      }
      i += len ? len : 1;
      continue;
    }
    if (p[i] == '\\') out += '\\';
    out.append(s, i, len);
    i += len;
  }
  return out;
}

}  // namespace ptz::cli
