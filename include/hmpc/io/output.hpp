#pragma once
/// \file output.hpp
/// Output that is complete or absent. Every file goes to a temporary name
/// beside its target, every write and the close are checked, and only then
/// is it renamed into place (AtomicFile); an output directory has one writer
/// at a time (OutputDir); names derived from input become one safe path
/// component (safe_file_name). docs/errors.md lists the messages.
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

namespace hmpc {

/// A stop request, polled by the writers and by run loops (RunOptions::stop):
/// 0 = go on, else the number of the signal that asked to stop. Lock-free,
/// so a signal handler may store into it.
using StopFlag = std::atomic<int>;

/// A file could not be written (disk full, I/O error, no permission): the
/// CLI prints what() and exits with status 1. what() reads
/// "cannot write FILE: REASON".
class WriteError : public std::runtime_error {
 public:
  /// A failure that no system call reported (a file or symlink in the way):
  /// code() is empty.
  WriteError(const std::filesystem::path& file, const std::string& reason);
  /// A failed system call: REASON is the message of `code`, which code()
  /// returns (errno values are in std::generic_category()).
  WriteError(const std::filesystem::path& file, std::error_code code);
  const std::filesystem::path& file() const { return file_; }
  /// The system error behind the failure, e.g. std::errc::no_space_on_device
  /// for a full disk; empty (false) when there is none.
  const std::error_code& code() const { return code_; }

 private:
  std::filesystem::path file_;
  std::error_code code_;
};

/// A stop was requested (StopFlag set) before the output was complete;
/// nothing of it was renamed into place. The CLI exits with 128 + signal().
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal);
  int signal() const { return signal_; }

 private:
  int signal_;
};

/// Throw Interrupted if `stop` (may be null) is set.
void throw_if_stopped(const StopFlag* stop);

/// While one exists (the CLI holds one for the whole command), every file
/// the loaders read (robot, task and settings files, URDFs) is noted by its
/// device and inode, and check_output_file() refuses to write over any of
/// them. Without one, nothing is noted (a library user's process may well
/// read a file and later write it on purpose). Guards nest; thread-safe.
class InputGuard {
 public:
  InputGuard();
  ~InputGuard();
  InputGuard(const InputGuard&) = delete;
  InputGuard& operator=(const InputGuard&) = delete;
};

/// Note `file` (an input just opened, its fstat's device and inode) while
/// an InputGuard exists; a no-op otherwise.
void note_input(const std::filesystem::path& file, unsigned long long device,
                unsigned long long inode);

/// Whether `target` may be written by an AtomicFile: absent, or a regular
/// file that is not an input noted under an InputGuard. An existing
/// symlink, FIFO, device, socket or directory is never renamed over, and no
/// input is overwritten: each throws InputError(target, field, ...) (exit
/// status 2) saying what is there. Called by AtomicFile's constructor and
/// its commit, and by commands before their work starts.
void check_output_file(const std::filesystem::path& target, const std::string& field = "");

/// One output file, written atomically. The text goes to ".NAME.tmp.PID" in
/// the target's directory (created with O_EXCL: never through a symlink);
/// every write is checked; commit() flushes, fsyncs and closes it (each
/// checked) and renames it to NAME, replacing a regular file of that name.
/// NAME must pass check_output_file(), at construction and again just
/// before the rename. Destroyed without a commit (an exception, a stop),
/// the temporary file is removed and NAME is left as it was. Throws
/// WriteError on any failure, InputError when check_output_file() refuses
/// NAME, Interrupted when `stop` is set at a write or at the commit.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target, const StopFlag* stop = nullptr);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(std::string_view text);
  /// printf-style formatted write (the CSV rows).
  void print(const char* format, ...) __attribute__((format(printf, 2, 3)));
  void commit();
  const std::filesystem::path& target() const { return target_; }

 private:
  [[noreturn]] void fail(const std::string& reason);
  [[noreturn]] void fail(int errnum);  ///< fail() with std::generic_category()'s errnum
  void discard() noexcept;             ///< close and remove the temporary file
  std::filesystem::path target_, tmp_;
  std::FILE* f_ = nullptr;
  const StopFlag* stop_;
  bool committed_ = false;
};

/// `text` into `target` with an AtomicFile.
void write_file_atomic(const std::filesystem::path& target, std::string_view text,
                       const StopFlag* stop = nullptr);

/// Remove `file` if it exists (a missing file is fine; any other failure
/// is a WriteError). Never follows a symlink: the link itself goes.
void remove_file(const std::filesystem::path& file);

/// A name derived from input (a robot's `name`), as one path component that
/// stays inside its directory: every byte outside [A-Za-z0-9_.-] becomes
/// '_', a leading '.' becomes '_' (so "." and ".." cannot occur), empty
/// becomes "_", and the result is cut to 64 bytes.
std::string safe_file_name(std::string_view name);

/// The output directory of one command (--out), for the command's life:
/// created with its parents, checked writable, and locked against a second
/// writer with flock() on DIR/.hmpc.lock (the file stays; it holds the pid
/// of the last holder). The lock goes with the process, so a killed writer
/// never leaves a stale one.
class OutputDir {
 public:
  /// Throws InputError(DIR, "--out", ...) (exit status 2): "output directory
  /// cannot be written" when it cannot be created or written, "another hmpc
  /// process (pid N) is writing to this directory" when the lock is held.
  explicit OutputDir(std::filesystem::path dir);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  const std::filesystem::path& path() const { return dir_; }
  /// DIR/relative, created; every component must be a real directory inside
  /// DIR (a symlink or a file in the way: WriteError). `relative` is made of
  /// safe_file_name() components.
  std::filesystem::path subdir(const std::filesystem::path& relative) const;

 private:
  std::filesystem::path dir_;
  int fd_ = -1;
};

}  // namespace hmpc
