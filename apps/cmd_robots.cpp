// hmpc robots / hmpc urdf: what the robot files describe.
#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "hmpc/eval/reach_out.hpp"
#include "hmpc/io/results.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/robot/kinematics.hpp"

namespace hmpc::cli {

Command add_urdf_command(CLI::App& app) {
  auto robot = std::make_shared<std::string>();
  auto* u = app.add_subcommand("urdf", "print the URDF of a robot file (after loading its model)");
  u->add_option("robot", *robot, "robot YAML")->required();
  return {u, [robot] {
            // The model is built, so what is printed is a robot hmpc accepts
            // (an ee_frame missing from a URDF is refused here too).
            const RobotModel model(load_robot_description(shipped_path(*robot)));
            std::cout << model.description().urdf_xml << std::flush;
            return 0;
          }};
}

Command add_robots_command(CLI::App& app) {
  struct Args {
    std::vector<std::string> robots;
    std::string out, reach_out;
  };
  auto a = std::make_shared<Args>();
  auto* t = app.add_subcommand("robots", "table of robots (DoF, home pose, reach, conditioning)");
  t->add_option("robots", a->robots, "robot YAMLs (default: the shipped ones)");
  add_out_option(t, a->out,
                 "write each robot's URDF, and its home, limits, conditioning and chain at home "
                 "(JSON; python/skeleton.py, hmpc benchmark)");
  add_out_option(t, a->reach_out,
                 "write each robot's task near a singular configuration, NAME.reach_out.yaml: a "
                 "line out of home to where smin(pos) falls to a quarter, and back (hmpc "
                 "benchmark; docs/benchmark.md)",
                 "--reach-out");
  return {t, [a] {
            std::vector<std::string> robots = a->robots;
            if (robots.empty())
              for (const char* r : {"A", "B", "C", "D", "E", "ur3", "ur5", "ur10", "panda", "so100",
                                    "tiago_arm", "baxter_left", "kinova_j2s6s200"})
                robots.push_back(std::string("robots/") + r + ".yaml");
            std::vector<RobotModel> models;
            for (const auto& r : robots) models.push_back(load_robot(shipped_path(r)));
            // NAME.urdf and NAME.json per robot, NAME made safe as a file
            // name: two robots of one name would overwrite each other.
            std::vector<std::string> names;
            for (std::size_t i = 0; i < models.size(); ++i) {
              const std::string n = safe_file_name(models[i].name());
              for (std::size_t k = 0; k < i; ++k)
                if (names[k] == n)
                  throw InputError(models[i].description().source.string(), "name",
                                   "'" + models[i].name() + "' gives the file name '" + n +
                                       "', as '" + models[k].name() + "' of " +
                                       models[k].description().source.string() +
                                       " does; give each robot its own name",
                                   models[i].description().name_line);
              names.push_back(n);
            }
            std::optional<OutputDir> out, reach_dir;
            if (!a->out.empty()) {
              out.emplace(a->out);
              // Every target before the first write: none replaces a special
              // file or a URDF another of these robots was loaded from.
              std::vector<fs::path> targets;
              for (const auto& n : names)
                for (const char* ext : {".urdf", ".json"})
                  targets.push_back(out->path() / (n + ext));
              check_outputs(targets);
            }
            // The reach-out tasks are made before anything is written: a
            // robot that cannot reach out at all is refused (exit 2).
            std::vector<ReachOut> reach;
            const ReachOutOptions reach_options;
            if (!a->reach_out.empty()) {
              for (const RobotModel& m : models) {
                try {
                  reach.push_back(make_reach_out(m, reach_options));
                } catch (const std::invalid_argument& e) {
                  throw InputError(m.description().source.string(), "home", e.what());
                }
              }
              reach_dir.emplace(a->reach_out);
              std::vector<fs::path> targets;
              for (const auto& n : names)
                targets.push_back(reach_dir->path() / (n + ".reach_out.yaml"));
              check_outputs(targets, "--reach-out");
            }
            std::printf("%-12s %4s %28s %8s %14s %10s %10s\n", "robot", "dof",
                        "home ee position [m]", "reach[m]", "manip.(pos)", "smin(pos)", "smin(6D)");
            for (std::size_t i = 0; i < models.size(); ++i) {
              const RobotModel& m = models[i];
              KinematicsData kin(m);
              compute_kinematics(m, kin, m.home(), Vector::Zero(m.nv()));
              std::printf("%-12s %4d  [%7.3f %7.3f %7.3f] %8.3f %14.4g %10.4g %10.4g\n",
                          m.name().c_str(), m.nv(), kin.p.x(), kin.p.y(), kin.p.z(), m.reach(),
                          manipulability(kin.J, 0, 3), smallest_singular_value(kin.J, 0, 3),
                          smallest_singular_value(kin.J));
              if (m.home_chosen()) {
                std::printf("%-12s home chosen by the rule (rad): [", "");
                for (int j = 0; j < m.nv(); ++j)
                  std::printf("%s%.4f", j == 0 ? "" : ", ", m.home()[j]);
                std::printf("]\n");
              }
              if (!reach.empty()) {
                const ReachOut& r = reach[i];
                std::printf(
                    "%-12s reach out %.3f m along [%.3f %.3f %.3f], smin(pos) %.4g -> %.4g "
                    "(stopped by %s)\n",
                    "", r.distance, r.direction.x(), r.direction.y(), r.direction.z(), r.sigma_home,
                    r.sigma_end, to_string(r.stopped_by));
                write_file_atomic(reach_dir->path() / (names[i] + ".reach_out.yaml"),
                                  reach_out_task_yaml(r, m, reach_options), &stop_flag());
              }
              if (out) {
                const fs::path base = out->path() / names[i];
                write_file_atomic(base.string() + ".urdf", m.description().urdf_xml, &stop_flag());
                write_file_atomic(base.string() + ".json", robot_info_json(m), &stop_flag());
              }
            }
            return 0;
          }};
}

}  // namespace hmpc::cli
