// Hostile input files and flags, through the hmpc binary (argument vector,
// no shell): files that are not regular files (a FIFO must not hang,
// /dev/zero must not grow memory), symlink loops and names too long, files
// over their size limit, several YAML documents, more modules, joints,
// links, tree depth, waypoints or steps than the documented limits, a URDF
// with a closed loop or a joint named like a link, a robot name with a NUL,
// absurd geometry and noise, `hmpc urdf` on a URDF robot whose ee frame
// does not exist, and `sweep --dof-min 1`. Each must exit with status 2 and
// one message naming the file, the field and (where there is one) the
// line, without writing anything. docs/errors.md lists them by id (H*).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/run_cli.hpp"

namespace fs = std::filesystem;

namespace {

fs::path dir() {
  static const fs::path d = [] {
    const fs::path p = hmpc::testing::fresh_temp_dir("hostile_input", "files");
    fs::create_directories(p);
    return p;
  }();
  return d;
}

fs::path make(const std::string& name, const std::string& text) {
  const fs::path p = dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string urdf_chain(int links, int revolute, const std::string& origin = "0 0 0.01") {
  std::ostringstream s;
  s << "<robot name=\"chain\">\n  <link name=\"l0\"/>\n";
  for (int i = 1; i < links; ++i) {
    s << "  <link name=\"l" << i << "\"/>\n  <joint name=\"j" << i << "\" type=\""
      << (i <= revolute ? "revolute" : "fixed") << "\"><parent link=\"l" << i - 1
      << "\"/><child link=\"l" << i << "\"/><origin xyz=\"" << origin << "\"/>";
    if (i <= revolute)
      s << "<axis xyz=\"0 " << (i % 2) << " " << 1 - i % 2
        << "\"/><limit lower=\"-2\" upper=\"2\" velocity=\"1\" effort=\"1\"/>";
    s << "</joint>\n";
  }
  s << "</robot>\n";
  return s.str();
}

fs::path urdf_robot(const std::string& name, const std::string& urdf, const std::string& ee,
                    int dof) {
  make(name + ".urdf", urdf);
  std::string home = "[";
  for (int i = 0; i < dof; ++i) home += (i ? ", 0" : "0");
  return make(name + ".yaml", "name: " + name + "\nurdf: " + name + ".urdf\nee_frame: " + ee +
                                  "\nhome: " + home + "]\n");
}

std::string modules(int n_yaw, int n_link) {
  std::string m = "modules: [";
  for (int i = 0; i < n_yaw; ++i) m += std::string(i ? ", " : "") + "yaw";
  for (int i = 0; i < n_link; ++i) m += ", {link: 0.01}";
  return m + "]\n";
}

struct Case {
  std::string id;
  std::vector<std::string> args;  ///< after `hmpc`; `--out DIR` is appended when `out`
  std::string expect;             ///< substring of stderr
  bool out = true;
};

const std::string kRobot = "robots/B.yaml";

std::vector<Case> cases() {
  const fs::path fifo = dir() / "fifo.yaml";
  ::mkfifo(fifo.c_str(), 0644);
  const fs::path loop = dir() / "loop_a.yaml";
  fs::create_symlink("loop_b.yaml", loop);
  fs::create_symlink("loop_a.yaml", dir() / "loop_b.yaml");
  const std::string long_name = (dir() / (std::string(300, 'n') + ".yaml")).string();
  const std::string d = dir().string() + "/";

  const fs::path big_settings = make("big_settings.yaml", std::string(65 * 1024, '#') + "\n");
  const fs::path big_task = make("big_task.yaml", std::string(4 * 1024 * 1024 + 1, '#'));
  const fs::path big_robot = make("big_robot.yaml", std::string(1024 * 1024 + 1, '#'));
  const fs::path two_docs_robot =
      make("two_docs_robot.yaml",
           "name: a\nmodules: [yaw, elbow, {link: 0.3}, elbow]\nhome: [0, 0, 0]\n---\nname: b\n");
  const fs::path two_docs_task = make(
      "two_docs_task.yaml", "spiral: {radius: 0.05, pitch: 0, turns: 1, duration: 5}\n---\n{}\n");
  const fs::path two_docs_settings = make("two_docs_settings.yaml", "dt: 0.01\n---\nN_h: 5\n");

  std::string many = "name: many\n" + modules(1, 999) + "home: [0]\n";
  const fs::path many_modules = make("many_modules.yaml", many);
  std::string active = "name: active\n" + modules(70, 0) + "home: [0";
  for (int i = 1; i < 70; ++i) active += ", 0";
  const fs::path many_active = make("many_active.yaml", active + "]\n");

  const fs::path deep = urdf_robot("deep", urdf_chain(5001, 3), "l5000", 3);
  const fs::path deep600 = urdf_robot("deep600", urdf_chain(601, 3), "l600", 3);
  const fs::path huge_origin = urdf_robot("huge", urdf_chain(4, 3, "0 0 1e300"), "l3", 3);
  std::string loop_urdf = urdf_chain(4, 3);
  loop_urdf.insert(loop_urdf.rfind("</robot>"),
                   "  <joint name=\"j9\" type=\"fixed\"><parent link=\"l0\"/>"
                   "<child link=\"l3\"/></joint>\n");
  const fs::path closed = urdf_robot("closed", loop_urdf, "l3", 3);
  std::string mimic_urdf = urdf_chain(4, 3);
  // j2, on the chain, mimics j1.
  const auto j2_end = mimic_urdf.find("</joint>", mimic_urdf.find("<joint name=\"j2\""));
  mimic_urdf.insert(j2_end, "<mimic joint=\"j1\" multiplier=\"1\"/>");
  const fs::path mimic = urdf_robot("mimic", mimic_urdf, "l3", 3);
  const fs::path no_ee = urdf_robot("no_ee", urdf_chain(4, 3), "tool9", 3);

  // Absurd magnitudes that used to pass validation (every QP then failed).
  const fs::path huge_position =
      make("huge_position.yaml",
           "name: hp\nmodules: [yaw, elbow, elbow, {end_effector: 0.1}]\nhome: auto\n"
           "limits: {position: 1e308}\n");
  const fs::path huge_velocity =
      make("huge_velocity.yaml",
           "name: hv\nmodules: [yaw, elbow, elbow, {end_effector: 0.1}]\nhome: [0, 0.5, 0.5]\n"
           "limits:\n  velocity: 1e308\n");
  const fs::path huge_pitch =
      make("huge_pitch.yaml", "spiral: {radius: 0.05, pitch: 1e300, turns: 1, duration: 5}\n");
  const fs::path huge_speed = make("huge_speed.yaml",
                                   "max_velocity: 1e308\nmax_acceleration: 0.1\nwaypoints:\n"
                                   "  - {position: [0, 0, 0]}\n  - {position: [0.1, 0, 0]}\n");
  std::string fast_urdf = urdf_chain(4, 3);
  for (std::size_t at = 0; (at = fast_urdf.find("velocity=\"1\"", at)) != std::string::npos;)
    fast_urdf.replace(at, 12, "velocity=\"1e9\"");
  const fs::path fast = urdf_robot("fast", fast_urdf, "l3", 3);

  const auto settings = [](const std::string& name, const std::string& text) {
    return make(name + ".yaml", text + "\n");
  };
  const fs::path huge_velocity_weight = settings("huge_vw", "velocity_weight: 1e308");
  const fs::path huge_terminal = settings("huge_tw", "terminal_weight: 1e308");
  const fs::path huge_planner_weight = settings("huge_pw", "planner_weight: 1e308");
  const fs::path tiny_accel = settings("tiny_accel", "regularisation_accel_fraction: 1e-300");
  const fs::path tiny_tolerance = settings("tiny_tol", "position_tolerance: 1e-300");
  const fs::path huge_servo = settings("huge_servo", "servo_position_error: 1e308");

  const fs::path nul_name = make("nul_name.yaml",
                                 "name: \"ab\\0c\"\nmodules: [yaw, elbow, {link: 0.3}, elbow]\n"
                                 "home: [0, 0, 0]\n");
  const fs::path huge_link =
      make("huge_link.yaml", "modules: [yaw, elbow, {link: 1e300}, elbow]\nhome: [0, 0, 0]\n");
  const fs::path long_task =
      make("long_task.yaml", "spiral: {radius: 0.05, pitch: 0, turns: 1, duration: 20000}\n");
  const fs::path long_hold = make("long_hold.yaml",
                                  "max_velocity: 0.05\nmax_acceleration: 0.1\nphases:\n"
                                  "  - {name: wait, hold: 1e5}\n");
  std::string wps = "max_velocity: 0.05\nmax_acceleration: 0.1\nwaypoints:\n";
  for (int i = 0; i < 10001; ++i)
    wps += "  - {position: [" + std::to_string(i * 1e-4) + ", 0, 0]}\n";
  const fs::path many_waypoints = make("many_waypoints.yaml", wps);

  return {
      // --- files that are not regular files, or cannot be opened -----------------
      {"H1",
       {"run", "--robot", kRobot, "--task", fifo.string()},
       fifo.string() + ": file: is a FIFO, not a regular file"},
      {"H2",
       {"run", "--robot", kRobot, "--settings", fifo.string()},
       fifo.string() + ": is a FIFO, not a regular file"},
      {"H3",
       {"run", "--robot", fifo.string()},
       fifo.string() + ": cannot read robot file: it is a FIFO, not a regular file"},
      {"H4",
       {"run", "--robot", kRobot, "--task", "/dev/zero"},
       "/dev/zero: file: is a character device, not a regular file"},
      {"H5",
       {"run", "--robot", kRobot, "--settings", "/dev/zero"},
       "/dev/zero: is a character device, not a regular file"},
      {"H6",
       {"run", "--robot", "/dev/zero"},
       "/dev/zero: cannot read robot file: it is a character device, not a regular file"},
      {"H7",
       {"run", "--robot", kRobot, "--task", loop.string()},
       loop.string() + ": file: cannot be read: Too many levels of symbolic links"},
      {"H8",
       {"run", "--robot", kRobot, "--settings", loop.string()},
       loop.string() + ": cannot open file for reading: Too many levels of symbolic links"},
      {"H9",
       {"run", "--robot", loop.string()},
       loop.string() + ": cannot read robot file: Too many levels of symbolic links"},
      {"H10",
       {"run", "--robot", kRobot, "--task", long_name},
       long_name + ": file: cannot be read: File name too long"},
      {"H11",
       {"run", "--robot", kRobot, "--settings", long_name},
       long_name + ": cannot open file for reading: File name too long"},
      {"H12",
       {"run", "--robot", long_name},
       long_name + ": cannot read robot file: File name too long"},
      {"H13", {"run", "--robot", kRobot, "--settings", d}, ": is a directory, not a settings file"},
      // --- size limits ---------------------------------------------------------
      {"H14",
       {"run", "--robot", kRobot, "--settings", big_settings.string()},
       big_settings.string() + ": is larger than 64 KiB, the limit of a settings file"},
      {"H15",
       {"run", "--robot", kRobot, "--task", big_task.string()},
       big_task.string() + ": file: is larger than 4 MiB, the limit of a task file"},
      {"H16",
       {"run", "--robot", big_robot.string()},
       big_robot.string() +
           ": cannot read robot file: larger than 1 MiB, the limit of a robot file"},
      // --- one YAML document per file ---------------------------------------------
      {"H17",
       {"run", "--robot", two_docs_robot.string()},
       two_docs_robot.string() + ":5: a second YAML document ('---') follows the first"},
      {"H18",
       {"run", "--robot", kRobot, "--task", two_docs_task.string()},
       two_docs_task.string() + ":3: yaml: a second YAML document ('---') follows the first"},
      {"H19",
       {"run", "--robot", kRobot, "--settings", two_docs_settings.string()},
       two_docs_settings.string() + ":3: a second YAML document ('---') follows the first"},
      // --- DoF, links, depth --------------------------------------------------------
      {"H20",
       {"run", "--robot", many_modules.string()},
       many_modules.string() + ":2: modules: has 1000 modules, more than the limit of 256"},
      {"H21",
       {"run", "--robot", many_active.string()},
       many_active.string() + ":2: modules: has 70 active modules, more than the limit of 64"},
      {"H22",
       {"run", "--robot", deep.string()},
       deep.string() + ":2: urdf: " + d + "deep.urdf: has 5001 links, more than the limit of 1000"},
      {"H23",
       {"run", "--robot", deep600.string()},
       deep600.string() + ":2: urdf: " + d + "deep600.urdf:"},
      // --- URDFs Pinocchio would refuse or misread ---------------------------------------
      {"H24",
       {"run", "--robot", closed.string()},
       closed.string() + ":2: urdf: " + d + "closed.urdf:9: joint 'j9': link 'l3' is already " +
           "the child of joint 'j3'; a closed loop is not a serial arm"},
      {"H25",
       {"run", "--robot", mimic.string()},
       mimic.string() + ":2: urdf: " + d + "mimic.urdf:6: joint 'j2' on the chain mimics 'j1'"},
      {"H26", {"urdf", no_ee.string()}, no_ee.string() + ":3: ee_frame: no frame 'tool9'", false},
      // --- names, geometry, noise ------------------------------------------------------
      {"H27",
       {"run", "--robot", nul_name.string()},
       nul_name.string() + ":1: name: must not contain control characters; byte 2 is 0x00"},
      {"H28",
       {"run", "--robot", huge_link.string()},
       huge_link.string() + ":1: modules[2].link: must be <= 10 m"},
      {"H29",
       {"run", "--robot", huge_origin.string()},
       huge_origin.string() + ":2: urdf: " + d + "huge.urdf: joint 'j1' is more than 10 m"},
      {"H30",
       {"run", "--robot", kRobot, "--noise-q", "1e308"},
       "hmpc run: --noise-q: must be in [0, 1] rad, got 1e+308"},
      {"H31",
       {"run", "--robot", kRobot, "--noise-v", "1e308"},
       "hmpc run: --noise-v: must be in [0, 10] rad/s, got 1e+308"},
      // --- steps and waypoints ---------------------------------------------------------
      {"H32",
       {"run", "--robot", kRobot, "--task", long_task.string()},
       long_task.string() + ": duration: the task lasts 20000 s: 2000001 control steps of 0.01 s"},
      {"H33",
       {"run", "--robot", kRobot, "--task", long_hold.string()},
       long_hold.string() + ": duration: the task lasts 100000 s"},
      {"H34",
       {"compare", "--robots", kRobot, "--task", long_task.string()},
       long_task.string() + ": duration: the task lasts 20000 s"},
      {"H35",
       {"sweep", "--count", "1", "--task", long_task.string()},
       long_task.string() + ": duration: the task lasts 20000 s"},
      {"H36",
       {"run", "--robot", kRobot, "--task", many_waypoints.string()},
       many_waypoints.string() +
           ":4: waypoints: has 10001 waypoints, more than the limit of 10000"},
      {"H37",
       {"sweep", "--count", "1", "--dof-min", "1", "--dof-max", "1"},
       "hmpc sweep: --dof-min: must be between 3 and 12 (the position task needs 3 joints), got 1"},
      // --- absurd magnitudes, refused by effect at load ------------------------------
      {"H38",
       {"run", "--robot", huge_position.string()},
       huge_position.string() +
           ":4: limits.position: joint 'joint_1': position limits [-1e+308, 1e+308] must lie "
           "within +-100 (rad, or m)"},
      {"H39",
       {"robots", huge_position.string()},
       huge_position.string() + ":4: limits.position: joint 'joint_1'",
       false},
      {"H40",
       {"run", "--robot", huge_velocity.string()},
       huge_velocity.string() +
           ":5: limits.velocity: joint 'joint_1': velocity limit 1e+308 must be in [0.001, 1000] "
           "rad/s"},
      {"H41",
       {"run", "--robot", kRobot, "--task", huge_pitch.string()},
       huge_pitch.string() + ":1: spiral.pitch: must be in [-10, 10] m, got 1e+300"},
      {"H42",
       {"run", "--robot", kRobot, "--task", huge_speed.string()},
       huge_speed.string() + ":1: max_velocity: must be in [0.0001, 10] m/s, got 1e+308"},
      {"H44",
       {"run", "--robot", kRobot, "--settings", huge_velocity_weight.string()},
       huge_velocity_weight.string() + ":1: velocity_weight: must be in [0, 1e+06], got 1e+308"},
      {"H45",
       {"run", "--robot", kRobot, "--settings", huge_terminal.string()},
       huge_terminal.string() + ":1: terminal_weight: must be in [1e-06, 1e+06], got 1e+308"},
      {"H46",
       {"run", "--robot", kRobot, "--settings", huge_planner_weight.string()},
       huge_planner_weight.string() + ":1: planner_weight: must be in [0, 1e+06], got 1e+308"},
      {"H47",
       {"run", "--robot", kRobot, "--settings", tiny_accel.string()},
       tiny_accel.string() +
           ":1: regularisation_accel_fraction: must be in [0.001, 1e+06], got 1e-300"},
      {"H48",
       {"run", "--robot", kRobot, "--settings", tiny_tolerance.string()},
       tiny_tolerance.string() + ":1: position_tolerance: must be in [1e-06, 1] m, got 1e-300"},
      {"H49",
       {"run", "--robot", kRobot, "--settings", huge_servo.string()},
       huge_servo.string() + ":1: servo_position_error: must be in [0, 1] rad, got 1e+308"},
      {"H43",
       {"run", "--robot", fast.string()},
       fast.string() + ":2: urdf: joint 'j1': velocity limit 1e+09 must be in [0.001, 1000] rad/s"},
  };
}

int lines_of(const std::string& s) {
  int n = 0;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) n += !l.empty();
  return n;
}

}  // namespace

TEST(HostileInput, EveryCaseExitsTwoWithOneMessageAndWritesNothingWithoutHanging) {
  for (const Case& c : cases()) {
    std::string shown;
    for (const auto& a : c.args) shown += " " + (a.size() > 120 ? a.substr(0, 60) + "..." : a);
    SCOPED_TRACE(c.id + ": hmpc" + shown);
    const fs::path out = hmpc::testing::temp_path("hostile_input_out_" + c.id);
    fs::remove_all(out);
    std::vector<std::string> args = c.args;
    if (c.out) args.insert(args.end(), {"--out", out.string()});
    std::string o, e;
    // A FIFO that blocks the loader, or /dev/zero read to the end, would
    // never return: the wait gives up after 120 s (status -2).
    const int rc = hmpc::testing::run_cli_argv(args, &o, &e, "hostile_input", 120);
    EXPECT_EQ(rc, 2) << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << "expected: " << c.expect << "\n" << e;
    EXPECT_EQ(lines_of(e), 1) << e;
    EXPECT_EQ(e.rfind("hmpc: error: ", 0), 0u) << e;
    EXPECT_FALSE(fs::exists(out)) << "left " << out;
  }
}

// A model within every bound still loads: the limits are not off by one.
TEST(HostileInput, ModelsAtTheLimitsLoad) {
  const fs::path r = urdf_robot("deep256", urdf_chain(257, 3), "l256", 3);
  std::string o, e;
  EXPECT_EQ(hmpc::testing::run_cli_argv({"urdf", r.string()}, &o, &e, "hostile_input"), 0) << e;
  std::string m = "name: wide\n" + modules(64, 0) + "home: [0";
  for (int i = 1; i < 64; ++i) m += ", 0";
  const fs::path wide = make("wide.yaml", m + "]\n");
  EXPECT_EQ(hmpc::testing::run_cli_argv({"urdf", wide.string()}, &o, &e, "hostile_input"), 0) << e;
}
