#include "hmpc/common.hpp"

#include <cstdio>

namespace hmpc {

std::string one_line(std::string_view text) {
  std::string s;
  s.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') {
      s += "\\n";
    } else if (c == '\t') {
      s += "\\t";
    } else if (c == '\r') {
      s += "\\r";
    } else if (u < 0x20 || u == 0x7f) {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", u);
      s += b;
    } else {
      s += c;
    }
  }
  return s;
}

std::string number_text(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

namespace {
std::string format_input_error(const std::string& file, const std::string& field,
                               const std::string& message, int line) {
  // Appended piecewise: GCC 12 warns (-Wrestrict, a false positive) on
  // chains of operator+ here.
  std::string s = file.empty() ? std::string("<input>") : one_line(file);
  if (line > 0) s.append(":").append(std::to_string(line));
  s.append(": ");
  if (!field.empty()) s.append(one_line(field)).append(": ");
  s.append(one_line(message));
  return s;
}
}  // namespace

InputError::InputError(std::string file, std::string field, std::string message, int line)
    : std::runtime_error(format_input_error(file, field, message, line)),
      file_(std::move(file)),
      field_(std::move(field)),
      message_(std::move(message)),
      line_(line) {}
}  // namespace hmpc
