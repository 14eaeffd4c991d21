// hmpc robots / hmpc urdf: what the robot files describe.
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/robot/kinematics.hpp"

namespace hmpc::cli {

Command add_urdf_command(CLI::App& app) {
  auto robot = std::make_shared<std::string>();
  auto* u = app.add_subcommand("urdf", "print the URDF of a robot file");
  u->add_option("robot", *robot, "robot YAML")->required();
  return {u, [robot] {
            std::cout << load_robot_description(shipped(*robot)).urdf_xml;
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
  t->add_option("--out", a->out,
                "write each robot's URDF, and its chain at home (JSON, for python/skeleton.py)");
  return {t, [a] {
            std::vector<std::string> robots = a->robots;
            if (robots.empty())
              for (const char* r : {"A", "B", "C", "D", "E", "ur5", "panda"})
                robots.push_back(std::string("robots/") + r + ".yaml");
            std::vector<RobotModel> models;
            for (const auto& r : robots) models.push_back(RobotModel::from_file(shipped(r)));
            if (!a->out.empty()) check_writable_dir(a->out);
            std::printf("%-12s %4s %28s %8s %14s %10s %10s\n", "robot", "dof",
                        "home ee position [m]", "reach[m]", "manip.(pos)", "smin(pos)", "smin(6D)");
            for (const auto& m : models) {
              KinematicsData kin(m);
              compute_kinematics(m, kin, m.home(), Vector::Zero(m.nv()));
              std::printf("%-12s %4d  [%7.3f %7.3f %7.3f] %8.3f %14.4g %10.4g %10.4g\n",
                          m.name().c_str(), m.nv(), kin.p.x(), kin.p.y(), kin.p.z(), m.reach(),
                          manipulability(kin.J, 0, 3), smallest_singular_value(kin.J, 0, 3),
                          smallest_singular_value(kin.J));
              if (!a->out.empty()) {
                std::ofstream(fs::path(a->out) / (m.name() + ".urdf")) << m.description().urdf_xml;
                // The chain at home, for python/skeleton.py.
                nlohmann::json pts = nlohmann::json::array();
                for (const Vector3& pt : chain_points(m, m.home()))
                  pts.push_back({pt.x(), pt.y(), pt.z()});
                std::ofstream(fs::path(a->out) / (m.name() + ".json"))
                    << nlohmann::json{{"robot", m.name()},
                                      {"dof", m.nv()},
                                      {"home", std::vector<double>(m.home().data(),
                                                                   m.home().data() + m.nv())},
                                      {"chain_points", pts}}
                           .dump(2)
                    << "\n";
              }
            }
            return 0;
          }};
}

}  // namespace hmpc::cli
