// Uses an installed hmpc: a shipped robot and task found through the
// installed data folder (hmpc::data_dir()), the hierarchical MPC made for
// them, and one control step from the robot's home state. Prints the data
// folder, the files and the command; exit status 0 when the step was Ok
// and the command finite, 1 otherwise.
#include <cstdio>
#include <exception>

#include "hmpc/control/controller.hpp"
#include "hmpc/io/data.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/robot/robot_model.hpp"

int main() try {
  const std::filesystem::path data = hmpc::data_dir();
  std::printf("data_dir: %s\n", data.c_str());
  if (data.empty()) return 1;
  const std::filesystem::path robot_file = hmpc::shipped_path("robots/D.yaml");
  const std::filesystem::path task_file = hmpc::shipped_path("tasks/spiral.yaml");
  std::printf("robot: %s\ntask: %s\n", robot_file.c_str(), task_file.c_str());

  const hmpc::RobotModel model = hmpc::load_robot(robot_file);
  const hmpc::TaskSpec task = hmpc::load_task(task_file);
  hmpc::KinematicsData kin(model);
  hmpc::compute_pose(model, kin, model.home());
  const hmpc::TaskReference reference(task, kin.p, kin.R);

  const auto controller =
      hmpc::make_controller(hmpc::ControllerKind::Hmpc, model, hmpc::ControllerSettings{});
  hmpc::ControlOutput out;
  out.qddot = hmpc::Vector::Zero(model.nv());
  const hmpc::ControlStatus status =
      controller->step(0.0, model.home(), hmpc::Vector::Zero(model.nv()), reference, out);
  std::printf("status: %s\nqddot:", hmpc::to_string(status));
  for (int i = 0; i < out.qddot.size(); ++i) std::printf(" %.6g", out.qddot(i));
  std::printf("\n");
  const bool ok =
      status == hmpc::ControlStatus::Ok && out.qddot.size() == model.nv() && out.qddot.allFinite();
  return ok ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "hmpc_consumer: %s\n", e.what());
  return 1;
}
