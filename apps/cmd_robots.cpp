// hmpc robots / hmpc urdf: what the robot files describe.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli_common.hpp"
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
    std::string out;
  };
  auto a = std::make_shared<Args>();
  auto* t = app.add_subcommand("robots", "table of robots (DoF, home pose, reach, conditioning)");
  t->add_option("robots", a->robots, "robot YAMLs (default: the shipped ones)");
  add_out_option(t, a->out,
                 "write each robot's URDF, and its chain at home (JSON, for python/skeleton.py)");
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
            std::optional<OutputDir> out;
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
              if (out) {
                const fs::path base = out->path() / names[i];
                write_file_atomic(base.string() + ".urdf", m.description().urdf_xml, &stop_flag());
                // The chain at home, for python/skeleton.py.
                nlohmann::json pts = nlohmann::json::array();
                for (const Vector3& pt : chain_points(m, m.home()))
                  pts.push_back({pt.x(), pt.y(), pt.z()});
                write_file_atomic(
                    base.string() + ".json",
                    nlohmann::json{
                        {"robot", m.name()},
                        {"dof", m.nv()},
                        {"home", std::vector<double>(m.home().data(), m.home().data() + m.nv())},
                        {"chain_points", pts}}
                            .dump(2) +
                        "\n",
                    &stop_flag());
              }
            }
            return 0;
          }};
}

}  // namespace hmpc::cli
