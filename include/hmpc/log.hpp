#pragma once
/// \file log.hpp
/// Diagnostics of the library. No library function writes to a stream: what
/// is worth telling a user (a joint locked at load, ...) goes to the handler
/// installed here, and the application decides where it goes (the hmpc CLI
/// prints each message on stderr as "hmpc: MESSAGE"). Without a handler,
/// messages are dropped. The same facts are also available as return values
/// where there is one (RobotModel::locked_joints()).
#include <functional>
#include <string_view>

namespace hmpc {

enum class LogLevel {
  Info,     ///< a fact about what was loaded or done, e.g. joints locked off the chain
  Warning,  ///< something the user probably did not mean, the call still succeeded
};
const char* to_string(LogLevel level);

/// Receives each message (one line, no trailing newline). Called on the
/// thread that logs, under a lock: it must not log itself.
using LogHandler = std::function<void(LogLevel, std::string_view)>;

/// Install `handler` for every later message (an empty function: drop them).
/// Returns the handler it replaces. Thread-safe.
LogHandler set_log_handler(LogHandler handler);

/// Send one message to the installed handler, if any (the library's side).
void log_message(LogLevel level, std::string_view message);

}  // namespace hmpc
