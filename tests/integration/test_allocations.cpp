// setup -> update -> solve: after the first step, a control step allocates
// nothing. Counted by replacing the global operator new/delete in this binary.
#include <gtest/gtest.h>

#include "hmpc/control/controller.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/qp/qp.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/sim/simulator.hpp"
#include "support/counting_new.hpp"

using hmpc::testing::count_allocations;
using namespace hmpc;

TEST(AllocationsOfParts, KinematicsAndReferenceSamplingAllocateNothing) {
  const RobotModel model = load_robot("robots/D.yaml");
  KinematicsData kin(model);
  const Vector q = model.home(), v = Vector::Constant(model.nv(), 0.1);
  compute_kinematics(model, kin, q, v);
  EXPECT_EQ(count_allocations([&] { compute_kinematics(model, kin, q, v); }), 0) << "kinematics";
  EXPECT_EQ(count_allocations([&] { compute_pose(model, kin, q); }), 0) << "pose";
  const TaskSpec task = load_task("tasks/spiral.yaml");
  const TaskReference ref(task, kin.p, kin.R);
  TaskSample s;
  EXPECT_EQ(count_allocations([&] { ref.sample(3.0, s); }), 0) << "reference";
  EXPECT_EQ(count_allocations([&] { (void)log3(kin.R); }), 0) << "log3";
}

// Whole control steps: tests/integration/test_step_allocations.cpp.
