/// \file own_loop.cpp
/// Your own control loop in C++. This example teaches one thing: how to
/// drive hmpc's controller from a loop you own, with your own plant, instead
/// of `hmpc run` (which uses the library's closed-loop driver and plants).
///
///   load the robot and the task -> make the controller -> every period:
///   step() at time t from the measured state -> apply the commanded joint
///   acceleration to the plant (here: a joint double integrator, integrated
///   exactly over the period) -> at the end, the end-effector position error.
///
/// Usage: own_loop [--seconds S] [ROBOT.yaml [TASK.yaml]]
/// Defaults: robots/D.yaml, tasks/spiral.yaml (found in the working
/// directory, else in the installed data, hmpc::shipped_path), the whole task.
/// Exit status 0 when every step was answered, 1 when the controller rejected
/// the state, 2 on bad arguments or files.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "hmpc/control/controller.hpp"
#include "hmpc/io/data.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/task/trajectory.hpp"

int main(int argc, char** argv) {
  std::string robot_file = "robots/D.yaml", task_file = "tasks/spiral.yaml";
  double seconds = -1;  // < 0: the whole task
  int positional = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--seconds" && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else if (positional == 0) {
      robot_file = arg, ++positional;
    } else if (positional == 1) {
      task_file = arg, ++positional;
    } else {
      std::fprintf(stderr, "usage: own_loop [--seconds S] [ROBOT.yaml [TASK.yaml]]\n");
      return 2;
    }
  }
  try {
    // 1. The robot and the task. The task is anchored at the end effector's
    //    pose at the robot's home configuration.
    const hmpc::RobotModel model = hmpc::load_robot(hmpc::shipped_path(robot_file));
    const hmpc::TaskSpec task = hmpc::load_task(hmpc::shipped_path(task_file));
    const int nv = model.nv();  // hmpc's arms have revolute joints only: nq == nv
    hmpc::KinematicsData kin(model);
    hmpc::compute_pose(model, kin, model.home());
    const hmpc::TaskReference reference(task, kin.p, kin.R);

    // 2. The controller (hierarchical MPC, default settings: dt = 0.01 s).
    const hmpc::ControllerSettings settings;
    const auto controller = hmpc::make_controller(hmpc::ControllerKind::Hmpc, model, settings);
    const double dt = settings.dt;

    // 3. The loop. The plant is yours: here a double integrator, q'' = qddot.
    hmpc::Vector q = model.home(), v = hmpc::Vector::Zero(nv);
    hmpc::ControlOutput out;
    out.qddot = hmpc::Vector::Zero(nv);  // sized once: step() does not allocate
    const double duration = seconds >= 0 ? seconds : reference.duration();
    const int steps = static_cast<int>(duration / dt + 0.5);
    int fallbacks = 0;
    for (int k = 0; k < steps; ++k) {
      const double t = k * dt;
      const hmpc::ControlStatus status = controller->step(t, q, v, reference, out);
      if (status == hmpc::ControlStatus::RejectedState) {
        std::fprintf(stderr, "own_loop: the controller rejected the state at t = %.2f s\n", t);
        return 1;
      }
      if (status == hmpc::ControlStatus::Fallback) ++fallbacks;  // still a safe command
      // Exact over the period for a constant acceleration.
      q += dt * v + 0.5 * dt * dt * out.qddot;
      v += dt * out.qddot;
    }

    // 4. Where the end effector is against where the task wants it.
    const double t_end = steps * dt;
    hmpc::TaskSample ref;
    reference.sample(t_end, ref);
    hmpc::compute_pose(model, kin, q);
    std::printf("%s on %s: %d steps of %g s, %d fallbacks, final position error %.3g mm\n",
                model.name().c_str(), task.name.c_str(), steps, dt, fallbacks,
                1e3 * (kin.p - ref.p).norm());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "own_loop: %s\n", e.what());
    return 2;
  }
}
