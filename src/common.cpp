#include "hmpc/common.hpp"

namespace hmpc {
namespace {
std::string format_input_error(const std::string& file, const std::string& field,
                               const std::string& message, int line) {
  std::string s = file.empty() ? std::string("<input>") : file;
  if (line > 0) s += ":" + std::to_string(line);
  s += ": ";
  if (!field.empty()) s += field + ": ";
  return s + message;
}
}  // namespace

InputError::InputError(std::string file, std::string field, std::string message, int line)
    : std::runtime_error(format_input_error(file, field, message, line)),
      file_(std::move(file)),
      field_(std::move(field)),
      message_(std::move(message)),
      line_(line) {}
}  // namespace hmpc
