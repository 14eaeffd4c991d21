#include <gtest/gtest.h>

#include "hmpc/io/robot_file.hpp"
#include "hmpc/robot/kinematics.hpp"

using namespace hmpc;

TEST(ChainPoints, StartAtTheBaseEndAtTheEndEffectorOnePointPerJoint) {
  for (const char* r : {"robots/A.yaml", "robots/D.yaml", "robots/panda.yaml"}) {
    const RobotModel model = load_robot(r);
    KinematicsData kin(model);
    Vector q = model.home();
    q[0] += 0.3;
    compute_pose(model, kin, q);
    const auto pts = chain_points(model, q);
    ASSERT_EQ(static_cast<int>(pts.size()), model.nv() + 2) << r;
    EXPECT_TRUE(pts.front().isZero()) << r;
    EXPECT_LT((pts.back() - kin.p).norm(), 1e-12) << r;
    // From the first joint on, the polyline is as long as reach() (the sum
    // of the segment lengths): a folded arm cannot make it longer.
    double length = 0;
    for (std::size_t i = 2; i < pts.size(); ++i) length += (pts[i] - pts[i - 1]).norm();
    EXPECT_NEAR(length, model.reach(), 1e-9) << r;
    EXPECT_GT(length, 0.3) << r;
  }
}
