#include "hmpc/common.hpp"

namespace hmpc {
namespace {
std::string format_input_error(const std::string& file, const std::string& field,
                               const std::string& message, int line) {
  // Appended piecewise: GCC 12 warns (-Wrestrict, a false positive) on
  // chains of operator+ here.
  std::string s = file.empty() ? std::string("<input>") : file;
  if (line > 0) s.append(":").append(std::to_string(line));
  s.append(": ");
  if (!field.empty()) s.append(field).append(": ");
  s.append(message);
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
