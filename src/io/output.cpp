#include "hmpc/io/output.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdarg>
#include <cstring>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

#include "hmpc/common.hpp"

namespace fs = std::filesystem;

namespace hmpc {

namespace {
std::string signal_name(int sig) {
  if (sig == SIGINT) return "SIGINT";
  if (sig == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(sig);
}

/// A failed system call's errno as an error code; a call that failed
/// without setting errno still has one: EIO.
std::error_code errno_code(int e) { return {e != 0 ? e : EIO, std::generic_category()}; }
}  // namespace

WriteError::WriteError(const fs::path& file, const std::string& reason)
    : std::runtime_error("cannot write " + one_line(file.string()) + ": " + one_line(reason)),
      file_(file) {}

WriteError::WriteError(const fs::path& file, std::error_code code)
    : std::runtime_error("cannot write " + one_line(file.string()) + ": " + code.message()),
      file_(file),
      code_(code) {}

Interrupted::Interrupted(int sig)
    : std::runtime_error("interrupted by " + signal_name(sig) + "; no partial output was left"),
      signal_(sig) {}

void throw_if_stopped(const StopFlag* stop) {
  if (stop == nullptr) return;
  if (const int sig = stop->load(std::memory_order_relaxed)) throw Interrupted(sig);
}

namespace {
struct NotedInputs {
  std::mutex mutex;
  int guards = 0;
  struct Entry {
    unsigned long long device, inode;
    fs::path path;
  };
  std::vector<Entry> files;
};
NotedInputs& noted_inputs() {
  static NotedInputs n;
  return n;
}

/// What is at `p` when it is not a regular file, for the message; "" for a
/// regular file.
const char* special_kind(mode_t m) {
  if (S_ISREG(m)) return "";
  if (S_ISLNK(m)) return "a symbolic link";
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}
}  // namespace

InputGuard::InputGuard() {
  NotedInputs& n = noted_inputs();
  const std::lock_guard<std::mutex> lock(n.mutex);
  ++n.guards;
}

InputGuard::~InputGuard() {
  NotedInputs& n = noted_inputs();
  const std::lock_guard<std::mutex> lock(n.mutex);
  if (--n.guards == 0) n.files.clear();
}

void note_input(const fs::path& file, unsigned long long device, unsigned long long inode) {
  NotedInputs& n = noted_inputs();
  const std::lock_guard<std::mutex> lock(n.mutex);
  if (n.guards == 0) return;
  for (const auto& e : n.files)
    if (e.device == device && e.inode == inode) return;
  n.files.push_back({device, inode, file});
}

void check_output_file(const fs::path& target, const std::string& field) {
  struct stat st {};
  if (::lstat(target.c_str(), &st) != 0) return;  // absent (or unreachable: the open says why)
  if (const char* kind = special_kind(st.st_mode); *kind != '\0')
    throw InputError(target.string(), field,
                     std::string("is ") + kind +
                         ", not a regular file: an output never replaces one; remove it or "
                         "choose another path");
  NotedInputs& n = noted_inputs();
  const std::lock_guard<std::mutex> lock(n.mutex);
  for (const auto& e : n.files)
    if (e.device == static_cast<unsigned long long>(st.st_dev) &&
        e.inode == static_cast<unsigned long long>(st.st_ino))
      throw InputError(target.string(), field,
                       "is the input file " + e.path.string() +
                           " of this command: an output never overwrites an input; choose "
                           "another output path");
}

AtomicFile::AtomicFile(fs::path target, const StopFlag* stop)
    : target_(std::move(target)), stop_(stop) {
  throw_if_stopped(stop_);
  check_output_file(target_);
  // Appended piecewise: GCC 12 warns (-Wrestrict, a false positive) on
  // chains of operator+ here.
  std::string name(".");
  name.append(target_.filename().string()).append(".tmp.").append(std::to_string(::getpid()));
  tmp_ = target_.parent_path() / name;
  // O_EXCL: a leftover of this pid is removed first; a symlink is never followed.
  ::unlink(tmp_.c_str());
  const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) {
    const int e = errno;
    tmp_.clear();
    throw WriteError(target_, errno_code(e));
  }
  f_ = ::fdopen(fd, "w");
  if (f_ == nullptr) {
    const int e = errno;
    ::close(fd);
    ::unlink(tmp_.c_str());
    tmp_.clear();
    throw WriteError(target_, errno_code(e));
  }
}

AtomicFile::~AtomicFile() {
  if (f_ != nullptr) std::fclose(f_);
  if (!committed_ && !tmp_.empty()) ::unlink(tmp_.c_str());
}

void AtomicFile::discard() noexcept {
  if (f_ != nullptr) std::fclose(f_);
  f_ = nullptr;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  tmp_.clear();
}

void AtomicFile::fail(const std::string& reason) {
  discard();
  throw WriteError(target_, reason);
}

void AtomicFile::fail(int errnum) {
  const std::error_code code = errno_code(errnum);  // before discard() sets errno again
  discard();
  throw WriteError(target_, code);
}

void AtomicFile::write(std::string_view text) {
  if (f_ == nullptr) fail("the file is closed");
  if (!text.empty() && std::fwrite(text.data(), 1, text.size(), f_) != text.size()) fail(errno);
}

void AtomicFile::print(const char* format, ...) {
  if (f_ == nullptr) fail("the file is closed");
  va_list args;
  va_start(args, format);
  const int n = std::vfprintf(f_, format, args);
  va_end(args);
  if (n < 0) fail(errno);
}

void AtomicFile::commit() {
  if (f_ == nullptr) fail("the file is closed");
  if (std::fflush(f_) != 0) fail(errno);
  if (::fsync(::fileno(f_)) != 0) fail(errno);
  std::FILE* f = f_;
  f_ = nullptr;
  if (std::fclose(f) != 0) fail(errno);
  // The last moment to stop with nothing in place.
  if (stop_ != nullptr && stop_->load(std::memory_order_relaxed) != 0) {
    const int sig = stop_->load(std::memory_order_relaxed);
    ::unlink(tmp_.c_str());
    tmp_.clear();
    throw Interrupted(sig);
  }
  // Again just before the rename: what appeared at NAME since the
  // constructor is not replaced either.
  try {
    check_output_file(target_);
  } catch (...) {
    discard();
    throw;
  }
  if (std::rename(tmp_.c_str(), target_.c_str()) != 0) fail(errno);
  committed_ = true;
}

void write_file_atomic(const fs::path& target, std::string_view text, const StopFlag* stop) {
  AtomicFile f(target, stop);
  f.write(text);
  f.commit();
}

void remove_file(const fs::path& file) {
  if (::unlink(file.c_str()) != 0 && errno != ENOENT) throw WriteError(file, errno_code(errno));
}

std::string safe_file_name(std::string_view name) {
  std::string s;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    s += ok ? c : '_';
    if (s.size() == 64) break;
  }
  if (s.empty()) s.push_back('_');
  if (s[0] == '.') s[0] = '_';
  return s;
}

OutputDir::OutputDir(fs::path dir) : dir_(std::move(dir)) {
  const auto refuse = [this](const std::string& why) {
    throw InputError(dir_.string(), "--out", why);
  };
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_, ec)) refuse("output directory cannot be written");
  const fs::path lock = dir_ / ".hmpc.lock";
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd_ < 0) refuse("output directory cannot be written");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    char buf[32] = {};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    ::close(fd_);
    fd_ = -1;
    refuse("another hmpc process" + (pid.empty() ? std::string() : " (pid " + pid + ")") +
           " is writing to this directory; wait for it or choose another --out");
  }
  // The holder's pid, for the message above; a failed write is a directory
  // that cannot be written.
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 ||
      ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    ::close(fd_);
    fd_ = -1;
    refuse("output directory cannot be written");
  }
}

OutputDir::~OutputDir() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

fs::path OutputDir::subdir(const fs::path& relative) const {
  fs::path p = dir_;
  for (const fs::path& part : relative) {
    p /= part;
    struct stat st {};
    if (::lstat(p.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode))
        throw WriteError(p, S_ISLNK(st.st_mode) ? "a symlink is in the way (not followed)"
                                                : "a file is in the way");
      continue;
    }
    if (::mkdir(p.c_str(), 0755) != 0 && errno != EEXIST) throw WriteError(p, errno_code(errno));
  }
  return p;
}

}  // namespace hmpc
