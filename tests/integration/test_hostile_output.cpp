// Hostile output paths and faults, through the hmpc binary started with an
// argument vector (no shell between the test and hmpc): no shell in hmpc
// either (an apostrophe and a command in --out run nothing), nothing written
// outside --out whatever a robot is named, duplicates refused, one writer
// per output directory, an interrupted run (SIGINT, SIGTERM) leaves no
// partial file and no summary.json, a full disk is exit 1 with a message
// and no partial file. docs/errors.md lists the messages.
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hmpc/io/output.hpp"
#include "support/run_cli.hpp"

namespace fs = std::filesystem;
using hmpc::testing::run_cli_argv;
using hmpc::testing::spawn_cli;
using hmpc::testing::wait_cli;

namespace {

fs::path fresh(const std::string& name) { return hmpc::testing::fresh_temp_dir("hostile", name); }

/// A 64 KiB tmpfs mounted on `dir` (created) for the object's lifetime: a
/// disk that fills up. mounted is false, with strerror in error, where
/// mounting is not allowed (not root, no CAP_SYS_ADMIN).
struct SmallTmpfs {
  explicit SmallTmpfs(const fs::path& dir) : path(dir) {
    fs::create_directories(dir);
    mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=64k") == 0;
    if (!mounted) error = std::strerror(errno);
  }
  ~SmallTmpfs() {
    if (mounted) ::umount2(path.c_str(), MNT_DETACH);
  }
  SmallTmpfs(const SmallTmpfs&) = delete;
  SmallTmpfs& operator=(const SmallTmpfs&) = delete;
  fs::path path;
  bool mounted = false;
  std::string error;
};

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// Every regular file under `dir`, relative to it.
std::vector<std::string> files_under(const fs::path& dir) {
  std::vector<std::string> v;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return v;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) v.push_back(fs::relative(e.path(), dir).string());
  std::sort(v.begin(), v.end());
  return v;
}

/// Temporary files left by a writer (AtomicFile's ".NAME.tmp.PID").
std::vector<std::string> temp_files_under(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& f : files_under(dir))
    if (f.find(".tmp.") != std::string::npos) v.push_back(f);
  return v;
}

/// A spiral long enough that a run is surely still going when signalled
/// (1000 s: 100001 steps; a step takes tens of microseconds at least).
fs::path long_task() {
  const fs::path t = hmpc::testing::temp_path("hostile_long_task.yaml");
  write(t, "spiral: {radius: 0.05, pitch: 0.02, turns: 20, duration: 1000}\n");
  return t;
}

/// Wait until the hmpc process `pid` holds the lock of `dir` (it writes its
/// pid into DIR/.hmpc.lock once it has it): it is then past every input
/// check and running. Polls without touching the lock.
bool wait_for_lock(const fs::path& dir, pid_t pid, double timeout_s = 60) {
  const std::string want = std::to_string(pid) + "\n";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (read(dir / ".hmpc.lock") == want) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

}  // namespace

// Issue class 1: shell injection. The report step runs python with an
// argument vector: the quote and the command in --out are just characters
// of a directory name.
TEST(HostileOutput, ApostropheAndShellCommandInOutRunNothingAndTheReportIsWritten) {
  const fs::path base = fresh("shell");
  const fs::path marker = base / "INJECTED";
  const fs::path out = base / ("it's here'; touch " + marker.string() + "; echo '");
  std::string o, e;
  const int rc = run_cli_argv(
      {"compare", "--robots", "robots/A.yaml", "--controllers", "hqp", "--out", out.string()}, &o,
      &e, "hostile");
  EXPECT_EQ(rc, 0) << o << e;
  EXPECT_FALSE(fs::exists(marker)) << "the command in --out ran";
  EXPECT_TRUE(fs::exists(out / "summary.json")) << e;
  if (fs::exists(".venv/bin/python")) {
    EXPECT_TRUE(fs::exists(out / "report.md")) << e;
    EXPECT_EQ(e.find("report script failed"), std::string::npos) << e;
  }
}

// Issue class 2: writes outside --out. Robot names that are paths become
// one safe path component inside --out.
TEST(HostileOutput, RobotNamesThatArePathsStayInsideOut) {
  const fs::path base = fresh("names");
  const fs::path victim = base / "victim";
  fs::create_directories(victim);
  const fs::path r1 = base / "r1.yaml", r2 = base / "r2.yaml";
  write(r1,
        "name: \"" + (victim / "notes").string() +
            "\"\nmodules: [yaw, elbow, {link: 0.3}, elbow, {link: 0.3}]\nhome: [0, 0.3, 0.3]\n");
  write(r2,
        "name: \"../../escape\"\nmodules: [yaw, elbow, {link: 0.3}, elbow, {link: 0.3}]\n"
        "home: [0, 0.3, 0.3]\n");
  const fs::path out = base / "out" / "robots", cmp = base / "out" / "compare";
  std::string o, e;
  EXPECT_EQ(
      run_cli_argv({"robots", r1.string(), r2.string(), "--out", out.string()}, &o, &e, "hostile"),
      0)
      << e;
  EXPECT_EQ(run_cli_argv({"compare", "--robots", r1.string(), r2.string(), "--controllers", "hqp",
                          "--no-report", "--out", cmp.string()},
                         &o, &e, "hostile"),
            0)
      << e;
  EXPECT_TRUE(files_under(victim).empty()) << "wrote into " << victim;
  // Nothing beside --out: base holds only the inputs, the victim and out/.
  std::vector<std::string> top;
  for (const auto& p : fs::directory_iterator(base)) top.push_back(p.path().filename().string());
  std::sort(top.begin(), top.end());
  EXPECT_EQ(top, (std::vector<std::string>{"out", "r1.yaml", "r2.yaml", "victim"}));
  const std::string safe1 = hmpc::safe_file_name((victim / "notes").string());
  EXPECT_TRUE(fs::exists(out / (safe1 + ".urdf")));
  EXPECT_TRUE(fs::exists(out / "_._.._escape.json"));
  EXPECT_TRUE(fs::exists(cmp / safe1 / "hqp" / "summary.json"));
  EXPECT_TRUE(fs::exists(cmp / "_._.._escape" / "hqp" / "log.csv"));
  // The summary names the robots as they are and their directories as written.
  const auto j = nlohmann::json::parse(read(cmp / "summary.json"));
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][0]["robot"], (victim / "notes").string());
  EXPECT_EQ(j["runs"][0]["dir"], safe1 + "/hqp");
}

// Issue class 5: silent overwrites. Repeated entries and two robots of one
// name are refused before anything is written.
TEST(HostileOutput, DuplicatesInCompareAreRefused) {
  const fs::path base = fresh("dups");
  write(base / "a" / "B.yaml", read("robots/B.yaml"));  // another file, the same name
  struct Case {
    std::vector<std::string> args;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {{"--robots", "robots/A.yaml", "robots/A.yaml"},
       "hmpc compare: --robots: 'robots/A.yaml' is given twice"},
      {{"--robots", "robots/A.yaml", "--controllers", "hqp", "mpc", "hqp"},
       "hmpc compare: --controllers: 'hqp' is given twice"},
      {{"--robots", "robots/B.yaml", (base / "a" / "B.yaml").string()},
       "name: 'morphology_B' gives the run directory 'morphology_B', as 'morphology_B' of "},
  };
  for (const Case& c : cases) {
    const fs::path out = base / "out";
    std::vector<std::string> args = {"compare"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    args.insert(args.end(), {"--no-report", "--out", out.string()});
    std::string o, e;
    EXPECT_EQ(run_cli_argv(args, &o, &e, "hostile"), 2) << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << e;
    EXPECT_FALSE(fs::exists(out));
  }
}

// Issue class 4: concurrent writers. The second gets exit 2 and a clear
// message while the first runs; the first is then stopped (SIGTERM: 143,
// nothing written).
TEST(HostileOutput, SecondWriterOfAnOutputDirectoryIsRefused) {
  const fs::path out = fresh("lock");
  const auto first = spawn_cli(
      {"run", "--robot", "robots/A.yaml", "--task", long_task().string(), "--out", out.string()},
      "hostile_first");
  ASSERT_TRUE(wait_for_lock(out, first.pid)) << read(first.err);
  std::string o, e;
  EXPECT_EQ(run_cli_argv(
                {"run", "--robot", "robots/A.yaml", "--controller", "hqp", "--out", out.string()},
                &o, &e, "hostile"),
            2);
  EXPECT_NE(e.find(out.string() + ": --out: another hmpc process (pid " +
                   std::to_string(first.pid) + ") is writing to this directory"),
            std::string::npos)
      << e;
  kill(first.pid, SIGTERM);
  EXPECT_EQ(wait_cli(first, 60), 143);
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "log.csv"));
}

// Issue class 3: an interrupted run. Stopped mid-run by SIGINT or SIGTERM,
// hmpc exits with 130 / 143 and leaves neither summary.json nor log.csv
// (nor a temporary file).
TEST(HostileOutput, InterruptedRunExits130Or143AndLeavesNoPartialFile) {
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
    const fs::path out = fresh("interrupted_" + std::to_string(sig));
    const auto p = spawn_cli(
        {"run", "--robot", "robots/B.yaml", "--task", long_task().string(), "--out", out.string()},
        "hostile_int");
    ASSERT_TRUE(wait_for_lock(out, p.pid)) << read(p.err);
    kill(p.pid, sig);
    std::string o, e;
    EXPECT_EQ(wait_cli(p, 60, &o, &e), 128 + sig);
    EXPECT_NE(e.find("interrupted by"), std::string::npos) << e;
    EXPECT_EQ(files_under(out), std::vector<std::string>{".hmpc.lock"});
  }
}

// An interrupted compare: the previous top-level summary.json goes before
// the first run, so no summary describes runs that were not all written.
TEST(HostileOutput, InterruptedCompareLeavesNoTopLevelSummary) {
  const fs::path out = fresh("interrupted_compare");
  write(out / "summary.json", "{\"runs\": [\"from an earlier compare\"]}\n");
  const auto p = spawn_cli({"compare", "--robots", "robots/A.yaml", "robots/B.yaml", "--task",
                            long_task().string(), "--no-report", "--out", out.string()},
                           "hostile_cmp");
  ASSERT_TRUE(wait_for_lock(out, p.pid)) << read(p.err);
  kill(p.pid, SIGINT);
  EXPECT_EQ(wait_cli(p, 60), 130);
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(temp_files_under(out).empty());
}

// Issue class 3: a full disk. A 64 KiB tmpfs cannot hold a run's log: exit
// status 1 with a message naming the file, no summary.json, no partial log.
TEST(HostileOutput, FullDiskIsExitOneWithAMessageAndNoPartialFile) {
  const fs::path mnt = fresh("tmpfs");
  const SmallTmpfs disk(mnt);
  if (!disk.mounted)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << disk.error
                 << "); the full-disk case is not exercised";
  const fs::path out = mnt / "run";
  std::string o, e;
  EXPECT_EQ(run_cli_argv(
                {"run", "--robot", "robots/A.yaml", "--controller", "hqp", "--out", out.string()},
                &o, &e, "hostile"),
            1)
      << e;
  EXPECT_NE(e.find("hmpc: error: cannot write " + (out / "log.csv").string() +
                   ": No space left on device"),
            std::string::npos)
      << e;
  EXPECT_EQ(files_under(out), std::vector<std::string>{".hmpc.lock"});
  // bench --json on the full disk: the target is checked before the runs
  // (an empty file fits), the write fails after them.
  write(mnt / "filler", std::string(60 * 1024, 'x'));
  const fs::path task = hmpc::testing::temp_path("hostile_short_task.yaml");
  write(task, "spiral: {radius: 0.02, pitch: 0.01, turns: 1, duration: 0.5}\n");
  EXPECT_EQ(run_cli_argv({"bench", "--robot", "robots/A.yaml", "--task", task.string(), "--json",
                          (mnt / "bench.json").string()},
                         &o, &e, "hostile"),
            1)
      << e;
  EXPECT_NE(e.find("cannot write " + (mnt / "bench.json").string()), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(mnt / "bench.json"));
  EXPECT_TRUE(temp_files_under(mnt).empty());
}

// WriteError carries the system error: a full disk is
// std::errc::no_space_on_device through write_file_atomic (library, no CLI),
// a missing directory no_such_file_or_directory, and a failure no system
// call reported (a file in the way of a subdirectory) has an empty code.
TEST(HostileOutput, WriteErrorCarriesTheSystemErrorCode) {
  const fs::path missing = fresh("missing_parent") / "no" / "such" / "file.json";
  try {
    hmpc::write_file_atomic(missing, "{}\n");
    ADD_FAILURE() << "wrote into a missing directory";
  } catch (const hmpc::WriteError& e) {
    EXPECT_EQ(e.code(), std::errc::no_such_file_or_directory) << e.what();
    EXPECT_EQ(e.file(), missing);
    EXPECT_NE(std::string(e.what()).find(std::generic_category().message(ENOENT)),
              std::string::npos)
        << e.what();
  }

  const fs::path base = fresh("in_the_way");
  write(base / "sub", "a file where a directory should be\n");
  try {
    hmpc::OutputDir dir(base);
    (void)dir.subdir("sub/deeper");
    ADD_FAILURE() << "made a directory through a file";
  } catch (const hmpc::WriteError& e) {
    EXPECT_FALSE(e.code()) << e.code().message();
    EXPECT_NE(std::string(e.what()).find("a file is in the way"), std::string::npos) << e.what();
  }

  const fs::path mnt = fresh("tmpfs_code");
  const SmallTmpfs disk(mnt);
  if (!disk.mounted)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << disk.error
                 << "); the full-disk code is not exercised";
  try {
    hmpc::write_file_atomic(mnt / "big.bin", std::string(256 * 1024, 'x'));
    ADD_FAILURE() << "256 KiB fit in a 64 KiB tmpfs";
  } catch (const hmpc::WriteError& e) {
    EXPECT_EQ(e.code(), std::errc::no_space_on_device) << e.what();
  }
  EXPECT_TRUE(temp_files_under(mnt).empty());
  EXPECT_FALSE(fs::exists(mnt / "big.bin"));
}

// bench --json to a target that cannot be written is refused before the runs.
TEST(HostileOutput, BenchJsonToAnUnwritableTargetIsBadInput) {
  const fs::path dir = fresh("bench_dir");
  fs::create_directories(dir);
  for (const std::string& target : {std::string("/proc/hmpc_bench.json"), dir.string()}) {
    std::string o, e;
    EXPECT_EQ(
        run_cli_argv({"bench", "--robot", "robots/A.yaml", "--json", target}, &o, &e, "hostile"), 2)
        << target << "\n"
        << e;
    EXPECT_NE(e.find(target + ": --json: "), std::string::npos) << e;
    EXPECT_EQ(o, "") << "ran before refusing";
  }
}

namespace {

/// What is at `p` without following a symlink: 'l', 'p' (FIFO), 'c'
/// (character device), 'f' (regular file), '-' (nothing).
char kind_at(const fs::path& p) {
  struct stat st {};
  if (::lstat(p.c_str(), &st) != 0) return '-';
  if (S_ISLNK(st.st_mode)) return 'l';
  if (S_ISFIFO(st.st_mode)) return 'p';
  if (S_ISCHR(st.st_mode)) return 'c';
  return S_ISREG(st.st_mode) ? 'f' : '?';
}

/// A symlink (to a file that must stay as it is), a FIFO and, as root, a
/// private character device node (the null device's numbers, made in the
/// test's own folder, never under /dev) at dir/name.<kind>. Returns the
/// paths made.
std::vector<fs::path> special_files(const fs::path& dir, const std::string& name) {
  fs::create_directories(dir);
  std::vector<fs::path> v;
  write(dir / "kept.txt", "kept\n");
  fs::create_symlink(dir / "kept.txt", dir / (name + ".symlink"));
  v.push_back(dir / (name + ".symlink"));
  if (::mkfifo((dir / (name + ".fifo")).c_str(), 0644) == 0) v.push_back(dir / (name + ".fifo"));
  if (::mknod((dir / (name + ".device")).c_str(), S_IFCHR | 0600, makedev(1, 3)) == 0)
    v.push_back(dir / (name + ".device"));
  return v;
}

}  // namespace

// An output path that exists and is not a regular file (a symlink, a FIFO,
// a device node) is refused with exit 2 before the runs and left as it is:
// never renamed over (bench --json replaced /dev/full with a regular file).
TEST(HostileOutput, BenchJsonNeverReplacesASpecialFile) {
  const fs::path dir = fresh("bench_special");
  for (const fs::path& target : special_files(dir, "bench.json")) {
    SCOPED_TRACE(target.string());
    const char before = kind_at(target);
    std::string o, e;
    EXPECT_EQ(run_cli_argv({"bench", "--robot", "robots/A.yaml", "--json", target.string()}, &o, &e,
                           "hostile"),
              2)
        << e;
    EXPECT_NE(e.find(target.string() + ": --json: is a"), std::string::npos) << e;
    EXPECT_EQ(o, "") << "ran before refusing";
    EXPECT_EQ(kind_at(target), before);
  }
  EXPECT_EQ(read(dir / "kept.txt"), "kept\n");
}

// The same for the files a run writes inside --out: summary.json and
// log.csv as a symlink, a FIFO or a device are refused before the run.
TEST(HostileOutput, RunNeverReplacesASpecialFileInsideOut) {
  for (const char* name : {"summary.json", "log.csv"}) {
    const fs::path dir = fresh(std::string("run_special_") + name);
    for (const fs::path& special : special_files(dir / "aside", name)) {
      SCOPED_TRACE(special.string());
      const fs::path out = dir / ("out_" + special.extension().string().substr(1));
      fs::create_directories(out);
      fs::rename(special, out / name);
      const char before = kind_at(out / name);
      std::string o, e;
      EXPECT_EQ(run_cli_argv({"run", "--robot", "robots/A.yaml", "--out", out.string()}, &o, &e,
                             "hostile"),
                2)
          << e;
      EXPECT_NE(e.find((out / name).string() + ": --out: is a"), std::string::npos) << e;
      EXPECT_EQ(kind_at(out / name), before);
    }
    EXPECT_EQ(read(dir / "aside" / "kept.txt"), "kept\n");
  }
}

// An output that is the same file as an input is refused with exit 2 and
// the input is left as it was: a robot file and a task file inside --out
// under the names a run writes.
TEST(HostileOutput, AnOutputNeverOverwritesAnInput) {
  const fs::path out = fresh("input_in_out");
  fs::create_directories(out);
  const std::string robot = read("robots/A.yaml"), task = read("tasks/spiral.yaml");
  write(out / "log.csv", robot);
  write(out / "summary.json", task);
  std::string o, e;
  EXPECT_EQ(run_cli_argv({"run", "--robot", (out / "log.csv").string(), "--task",
                          (out / "summary.json").string(), "--out", out.string()},
                         &o, &e, "hostile"),
            2)
      << e;
  EXPECT_NE(e.find("is the input file"), std::string::npos) << e;
  EXPECT_EQ(read(out / "log.csv"), robot);
  EXPECT_EQ(read(out / "summary.json"), task);
  // A hard link to an input is the same file too.
  fs::create_directories(out / "linked");
  fs::create_hard_link(out / "log.csv", out / "linked" / "summary.json");
  EXPECT_EQ(run_cli_argv(
                {"run", "--robot", (out / "log.csv").string(), "--out", (out / "linked").string()},
                &o, &e, "hostile"),
            2)
      << e;
  EXPECT_EQ(read(out / "log.csv"), robot);
}

// hmpc robots --out DIR never replaces a URDF in DIR that one of the robots
// was loaded from (a 4-joint arm silently became 5 joints): exit 2, every
// file as it was, nothing written.
TEST(HostileOutput, RobotsNeverReplacesTheUrdfOfAnotherRobot) {
  const fs::path dir = fresh("robots_urdf");
  fs::create_directories(dir / "out");
  std::string o, e;
  // A 4-joint arm's URDF, written by `hmpc urdf`, used by a URDF robot file.
  ASSERT_EQ(run_cli_argv({"urdf", "robots/A.yaml"}, &o, &e, "hostile"), 0) << e;
  write(dir / "out" / "five.urdf", o);
  write(dir / "four.yaml",
        "name: four\nurdf: out/five.urdf\nee_frame: ee_link\nhome: [0, 1.0, -1.25, 1.5]\n");
  write(dir / "five.yaml",
        "name: five\nmodules: [yaw, elbow, yaw, elbow, yaw, {end_effector: 0.1}]\n");
  const std::string urdf = read(dir / "out" / "five.urdf");
  EXPECT_EQ(run_cli_argv({"robots", (dir / "four.yaml").string(), (dir / "five.yaml").string(),
                          "--out", (dir / "out").string()},
                         &o, &e, "hostile"),
            2)
      << e;
  EXPECT_NE(e.find("five.urdf: --out: is the input file"), std::string::npos) << e;
  EXPECT_EQ(read(dir / "out" / "five.urdf"), urdf);
  EXPECT_FALSE(fs::exists(dir / "out" / "four.urdf")) << "wrote before refusing";
}

// --out "" (and bench --json "") is refused at parsing with the command's
// name, not read as "no output".
TEST(HostileOutput, EmptyOutIsRefusedWithTheCommandsName) {
  const std::vector<std::vector<std::string>> commands = {
      {"run", "--robot", "robots/A.yaml", "--out", ""},
      {"robots", "robots/A.yaml", "--out", ""},
      {"bench", "--robot", "robots/A.yaml", "--json", ""},
      {"compare", "--robots", "robots/A.yaml", "--out", ""},
      {"sweep", "--count", "1", "--out", ""},
      {"tune", "--controller", "hqp", "--out", ""}};
  for (const auto& args : commands) {
    SCOPED_TRACE(args[0]);
    std::string o, e;
    EXPECT_EQ(run_cli_argv(args, &o, &e, "hostile"), 2) << e;
    EXPECT_EQ(e.rfind("hmpc " + args[0] + ": error: ", 0), 0u) << e;
    EXPECT_NE(e.find("must name a path, got ''"), std::string::npos) << e;
    EXPECT_EQ(o, "");
  }
}
