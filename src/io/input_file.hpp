#pragma once
// Reading an input file (robot, task, settings, case YAML, URDF) without ever
// blocking or growing without bound (private to the io layer). The file is
// opened non-blocking and checked on the open descriptor: a FIFO, a device
// (/dev/zero), a socket or a directory is refused before a byte is read,
// and at most `max_bytes` are read. read_input_file never throws.
#include <cstddef>
#include <filesystem>
#include <string>

namespace hmpc::io {

struct InputFile {
  enum class Status {
    Ok,          ///< `text` holds the whole file
    Missing,     ///< no such file (or a path component is not a directory)
    Directory,   ///< a directory
    NotRegular,  ///< a FIFO, a device, a socket: `error` says which
    TooLarge,    ///< more than max_bytes
    Unreadable,  ///< any other failure (symlink loop, name too long, EACCES, EIO): `error` says it
  };
  Status status = Status::Unreadable;
  std::string text;
  std::string error;  ///< what went wrong, for the message ("a FIFO", strerror(errno))
};

InputFile read_input_file(const std::filesystem::path& file, std::size_t max_bytes);

/// The whole text of `file`, or an InputError (field "file") in the task
/// and case files' words: "does not exist", "is a directory, not a KIND
/// file", "is a FIFO, not a regular file", "is larger than 4 MiB, the limit
/// of a KIND file", "cannot be read: ...". Unlike read_input_file, throws.
std::string read_input_text(const std::filesystem::path& file, std::size_t max_bytes,
                            const std::string& kind);

/// The byte count as the messages write it: "1 MiB", "64 KiB", else "N bytes".
std::string byte_size(std::size_t bytes);

}  // namespace hmpc::io
