// hmpc view: a run or compare directory replayed in 3-D, as one
// self-contained HTML file (python/view.py, docs/viewer.md). Thin: the
// robots are loaded here, as the runs loaded them (hmpc::RobotModel), and
// handed to the script as a manifest; everything about the run files, the
// poses and the page is the script's.
#include <stdlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/log.hpp"

namespace hmpc::cli {

namespace {

/// The robot files a view looks in for its runs' robots (matched by name):
/// `given`, else every shipped robots/*.yaml, sorted.
std::vector<fs::path> robot_files(const std::vector<std::string>& given) {
  std::vector<fs::path> files;
  for (const auto& g : given) files.push_back(shipped_path(g));
  if (!given.empty()) return files;
  const fs::path dir = shipped_path("robots");
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".yaml") files.push_back(it->path());
  std::sort(files.begin(), files.end());
  return files;
}

/// A private temporary directory, removed with everything in it at the end
/// of the scope.
class TempDir {
 public:
  TempDir() {
    std::error_code ec;
    fs::path base = fs::temp_directory_path(ec);
    if (ec) base = "/tmp";
    std::string tmpl = (base / "hmpc-view-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr)
      throw WriteError(tmpl, std::error_code(errno, std::generic_category()));
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

}  // namespace

std::string robot_manifest(const std::vector<RobotModel>& models) {
  nlohmann::json roots = nlohmann::json::array();
  for (const fs::path& r : package_roots()) roots.push_back(r.string());
  nlohmann::json robots = nlohmann::json::array();
  for (const RobotModel& m : models) {
    nlohmann::json locked = nlohmann::json::array();
    for (std::size_t i = 0; i < m.locked_joints().size(); ++i)
      locked.push_back({m.locked_joints()[i], m.locked_positions()[i]});
    robots.push_back({{"name", m.name()},
                      {"source", m.description().source.string()},
                      {"urdf_xml", m.description().urdf_xml},
                      {"urdf_path", m.description().urdf_path.string()},
                      {"ee_frame", m.ee_frame()},
                      {"joint_names", m.joint_names()},
                      {"locked", locked}});
  }
  return nlohmann::json{{"package_roots", roots}, {"robots", robots}}.dump(1) + "\n";
}

int write_views(const fs::path& dir, const std::vector<RobotModel>& models,
                const std::string& robot, const std::string& out) {
  const fs::path py = shipped_path(".venv/bin/python");
  const fs::path script = shipped_path("python/view.py");
  std::error_code ec;
  if (!fs::exists(py, ec) || !fs::exists(script, ec)) {
    std::fprintf(stderr, "hmpc view: no .venv or python/view.py (make setup): no view written\n");
    return 1;
  }
  const TempDir tmp;
  const fs::path manifest = tmp.path() / "robots.json";
  write_file_atomic(manifest, robot_manifest(models), &stop_flag());
  std::vector<std::string> argv = {py.string(), script.string(), dir.string(), "--robots",
                                   manifest.string()};
  if (!robot.empty()) argv.insert(argv.end(), {"--robot", robot});
  if (!out.empty()) argv.insert(argv.end(), {"--out", out});
  const int rc = run_program(argv, {});
  throw_if_stopped(&stop_flag());
  // The script's own status: 0 written, 2 a run it cannot replay (it said
  // which file); anything else is its failure.
  if (rc == 0 || rc == 2) return rc;
  std::fprintf(stderr, "hmpc view: the view script failed (exit status %d): %s %s\n", rc,
               py.c_str(), script.c_str());
  return 1;
}

Command add_view_command(CLI::App& app) {
  struct Args {
    std::string dir, out, robot;
    std::vector<std::string> robot_files;
  };
  auto a = std::make_shared<Args>();
  auto* v = app.add_subcommand(
      "view", "a 3-D replay of a run or compare directory as one self-contained HTML file");
  v->add_option("dir", a->dir, "run directory (hmpc run --out) or compare directory")->required();
  v->add_option("--out", a->out,
                "HTML file to write (default DIR/view.html; for a compare directory "
                "DIR/view_ROBOT.html for each robot)");
  v->add_option("--robot", a->robot, "the robot of a compare directory to show (its name)");
  v->add_option("--robot-file", a->robot_files,
                "robot YAML(s) of the runs (default: the shipped robots/*.yaml, matched by the "
                "runs' robot names)");
  return {v, [a] {
            std::vector<RobotModel> models;
            {
              // The shipped robots are only candidates: what loading them
              // notes (joints locked at load) is not the view's business.
              const bool quiet = a->robot_files.empty();
              LogHandler previous;
              if (quiet) previous = set_log_handler({});
              try {
                for (const fs::path& f : robot_files(a->robot_files))
                  models.push_back(load_robot(f));
              } catch (...) {
                if (quiet) set_log_handler(previous);
                throw;
              }
              if (quiet) set_log_handler(previous);
            }
            return write_views(a->dir, models, a->robot, a->out);
          }};
}

}  // namespace hmpc::cli
