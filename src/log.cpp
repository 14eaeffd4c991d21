#include "hmpc/log.hpp"

#include <mutex>
#include <utility>

namespace hmpc {
namespace {
std::mutex& log_mutex() {
  static std::mutex m;
  return m;
}
LogHandler& handler() {
  static LogHandler h;
  return h;
}
}  // namespace

const char* to_string(LogLevel level) {
  switch (level) {
    case LogLevel::Info:
      return "info";
    case LogLevel::Warning:
      return "warning";
  }
  return "?";
}

LogHandler set_log_handler(LogHandler h) {
  const std::lock_guard<std::mutex> lock(log_mutex());
  return std::exchange(handler(), std::move(h));
}

void log_message(LogLevel level, std::string_view message) {
  const std::lock_guard<std::mutex> lock(log_mutex());
  if (handler()) handler()(level, message);
}

}  // namespace hmpc
