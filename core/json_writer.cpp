#include "core/json_writer.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace bikestab {

void append_shortest(std::string& out, double x) {
  char buf[32];
  out.append(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
}

void append_json_number(std::string& out, double x) {
  if (!std::isfinite(x)) {
    out += "null";
    return;
  }
  // The shortest round-trip digits and the decimal exponent, from to_chars' scientific form
  // "[-]d[.ddd]e(+|-)XX"; then the layout of nlohmann's format_buffer.
  char sci[40];
  const char* end = std::to_chars(sci, sci + sizeof sci, x, std::chars_format::scientific).ptr;
  const char* p = sci;
  if (*p == '-') {
    out += '-';
    ++p;
  }
  char digits[24];
  int k = 0;
  for (; *p != 'e'; ++p)
    if (*p != '.') digits[k++] = *p;
  ++p;
  if (*p == '+') ++p;
  int exponent = 0;
  std::from_chars(p, end, exponent);
  const int n = exponent + 1;  // x = 0.digits * 10^n
  constexpr int kMinExp = -4, kMaxExp = 15;
  if (k <= n && n <= kMaxExp) {  // digits[000].0
    out.append(digits, static_cast<std::size_t>(k)).append(static_cast<std::size_t>(n - k), '0').append(".0");
  } else if (0 < n && n <= kMaxExp) {  // dig.its
    out.append(digits, static_cast<std::size_t>(n)).append(1, '.').append(digits + n, static_cast<std::size_t>(k - n));
  } else if (kMinExp < n && n <= 0) {  // 0.[000]digits
    out.append("0.").append(static_cast<std::size_t>(-n), '0').append(digits, static_cast<std::size_t>(k));
  } else {  // d[.igits]e+XX
    out += digits[0];
    if (k > 1) out.append(1, '.').append(digits + 1, static_cast<std::size_t>(k - 1));
    const int e = n - 1;
    out += e < 0 ? "e-" : "e+";
    if (std::abs(e) < 10) out += '0';
    char buf[8];
    out.append(buf, std::to_chars(buf, buf + sizeof buf, std::abs(e)).ptr);
  }
}

void append_json_string(std::string& out, std::string_view s) {
  out += '"';
  for (const char ch : s) {
    switch (ch) {  // the escapes nlohmann writes
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned char>(ch));
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  out += '"';
}

}  // namespace bikestab
