#include "io/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "hmpc/common.hpp"
#include "hmpc/io/output.hpp"

namespace hmpc::io {

namespace {
const char* kind_of(mode_t m) {
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}
}  // namespace

InputFile read_input_file(const std::filesystem::path& file, std::size_t max_bytes) {
  InputFile r;
  // O_NONBLOCK: opening a FIFO without a writer must not wait for one.
  const int fd = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    const int e = errno;
    r.status =
        (e == ENOENT || e == ENOTDIR) ? InputFile::Status::Missing : InputFile::Status::Unreadable;
    r.error = std::strerror(e);
    return r;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    r.error = std::strerror(errno);
  } else if (S_ISDIR(st.st_mode)) {
    r.status = InputFile::Status::Directory;
    r.error = "a directory";
  } else if (!S_ISREG(st.st_mode)) {
    r.status = InputFile::Status::NotRegular;
    r.error = kind_of(st.st_mode);
  } else if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    r.status = InputFile::Status::TooLarge;
  } else {
    note_input(file, static_cast<unsigned long long>(st.st_dev),
               static_cast<unsigned long long>(st.st_ino));
    // The file may grow while it is read: stop once past the limit.
    r.text.reserve(static_cast<std::size_t>(st.st_size));
    r.status = InputFile::Status::Ok;
    char chunk[1 << 16];
    for (;;) {
      const ssize_t n = ::read(fd, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        r.status = InputFile::Status::Unreadable;
        r.error = std::strerror(errno);
        break;
      }
      if (n == 0) break;
      r.text.append(chunk, static_cast<std::size_t>(n));
      if (r.text.size() > max_bytes) {
        r.status = InputFile::Status::TooLarge;
        break;
      }
    }
  }
  ::close(fd);
  if (r.status != InputFile::Status::Ok) r.text.clear();
  return r;
}

std::string read_input_text(const std::filesystem::path& file, std::size_t max_bytes,
                            const std::string& kind) {
  const std::string f = file.string();
  InputFile in = read_input_file(file, max_bytes);
  switch (in.status) {
    case InputFile::Status::Ok:
      return std::move(in.text);
    case InputFile::Status::Missing:
      throw InputError(f, "file", "does not exist");
    case InputFile::Status::Directory:
      throw InputError(f, "file", "is a directory, not a " + kind + " file");
    case InputFile::Status::NotRegular:
      throw InputError(f, "file", "is " + in.error + ", not a regular file");
    case InputFile::Status::TooLarge:
      throw InputError(
          f, "file",
          "is larger than " + byte_size(max_bytes) + ", the limit of a " + kind + " file");
    case InputFile::Status::Unreadable:
      break;
  }
  throw InputError(f, "file", "cannot be read: " + in.error);
}

std::string byte_size(std::size_t bytes) {
  if (bytes % (1u << 20) == 0) return std::to_string(bytes >> 20) + " MiB";
  if (bytes % (1u << 10) == 0) return std::to_string(bytes >> 10) + " KiB";
  return std::to_string(bytes) + " bytes";
}

}  // namespace hmpc::io
