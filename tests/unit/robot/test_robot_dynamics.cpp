// The robot layer's dynamics (dynamics.hpp): equal to Pinocchio's crba and
// rnea on every shipped robot, and checked against physics Pinocchio's
// algorithms do not share with them: the kinetic energy 1/2 v' M v, gravity
// as the gradient of the potential energy (central differences), M's
// columns as differences of inverse dynamics. No allocation after
// construction; wrong sizes are refused naming the argument.
#include <gtest/gtest.h>

#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/energy.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <random>

#include "hmpc/io/robot_file.hpp"
#include "hmpc/robot/dynamics.hpp"
#include "robot/robot_impl.hpp"
#include "support/counting_new.hpp"
#include "unit/robot/robot_test_util.hpp"

namespace hmpc {
namespace {

using test::random_q;
using test::robot_file;

Vector random_vector(int n, double scale, std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vector x(n);
  for (int i = 0; i < n; ++i) x[i] = u(gen);
  return x;
}

class Dynamics : public ::testing::TestWithParam<std::string> {};

TEST_P(Dynamics, EqualsPinocchiosCrbaAndRnea) {
  const RobotModel model = load_robot(robot_file(GetParam()));
  DynamicsData data(model);
  const pinocchio::Model& pm = model.impl().model;
  pinocchio::Data pd(pm);
  std::mt19937 gen(31);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector q = random_q(model, gen);
    const Vector v = random_vector(model.nv(), 2.0, gen), a = random_vector(model.nv(), 5.0, gen);
    pinocchio::rnea(pm, pd, q, v, a);
    EXPECT_EQ(inverse_dynamics(model, data, q, v, a), pd.tau) << trial;
    pinocchio::crba(pm, pd, q);
    const Matrix& M = mass_matrix(model, data, q);
    for (int i = 0; i < model.nv(); ++i)
      for (int j = i; j < model.nv(); ++j) {
        EXPECT_EQ(M(i, j), pd.M(i, j)) << trial << " " << i << " " << j;
        EXPECT_EQ(M(j, i), pd.M(i, j)) << "symmetric: " << trial << " " << i << " " << j;
      }
  }
}

TEST_P(Dynamics, AgreesWithTheEnergiesAndItself) {
  const RobotModel model = load_robot(robot_file(GetParam()));
  const int nv = model.nv();
  DynamicsData data(model);
  const pinocchio::Model& pm = model.impl().model;
  pinocchio::Data pd(pm);
  std::mt19937 gen(77);
  const Vector zero = Vector::Zero(nv);
  for (int trial = 0; trial < 10; ++trial) {
    const Vector q = random_q(model, gen), v = random_vector(nv, 2.0, gen);
    const Matrix M = mass_matrix(model, data, q);
    // Kinetic energy, from the bodies' velocities (not from M).
    const double T = pinocchio::computeKineticEnergy(pm, pd, q, v);
    EXPECT_NEAR(0.5 * v.dot(M * v), T, 1e-10 * std::max(1.0, T)) << trial;
    EXPECT_GT(M.selfadjointView<Eigen::Upper>().ldlt().vectorD().minCoeff(), 0.0)
        << "M positive definite";
    // Gravity torques = dU/dq, U the potential energy, by central differences.
    const Vector g = inverse_dynamics(model, data, q, zero, zero);
    const double h = 1e-6;
    for (int i = 0; i < nv; ++i) {
      Vector qp = q, qm = q;
      qp[i] += h, qm[i] -= h;
      const double dU = (pinocchio::computePotentialEnergy(pm, pd, qp) -
                         pinocchio::computePotentialEnergy(pm, pd, qm)) /
                        (2 * h);
      EXPECT_NEAR(g[i], dU, 1e-5 * std::max(1.0, std::abs(dU))) << trial << " joint " << i;
    }
    // Inverse dynamics is affine in a, with M as its slope.
    const Vector b = inverse_dynamics(model, data, q, v, zero);
    for (int i = 0; i < nv; ++i) {
      Vector e = Vector::Zero(nv);
      e[i] = 1.0;
      const Vector col = inverse_dynamics(model, data, q, v, e) - b;
      EXPECT_LT((col - M.col(i)).norm(), 1e-9 * std::max(1.0, M.col(i).norm())) << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedRobots, Dynamics, ::testing::ValuesIn(test::shipped_robots()));

TEST(Dynamics, EvaluatesWithoutAllocating) {
  const RobotModel model = load_robot(robot_file("panda"));
  DynamicsData data(model);
  const Vector q = model.home(), v = Vector::Constant(model.nv(), 0.3),
               a = Vector::Constant(model.nv(), -0.2);
  mass_matrix(model, data, q);
  inverse_dynamics(model, data, q, v, a);
  const long n = hmpc::testing::count_allocations([&] {
    for (int k = 0; k < 50; ++k) {
      mass_matrix(model, data, q);
      inverse_dynamics(model, data, q, v, a);
    }
  });
  EXPECT_EQ(n, 0);
}

TEST(Dynamics, WrongSizesAreRefusedNamingTheArgument) {
  const RobotModel model = load_robot(robot_file("D"));
  DynamicsData data(model);
  const Vector ok = Vector::Zero(model.nv()), bad = Vector::Zero(model.nv() + 1);
  const auto names = [](auto f, const std::string& field) {
    try {
      f();
      ADD_FAILURE() << "no exception; expected one naming " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  names([&] { mass_matrix(model, data, bad); }, "q");
  names([&] { inverse_dynamics(model, data, bad, ok, ok); }, "q");
  names([&] { inverse_dynamics(model, data, ok, bad, ok); }, "v");
  names([&] { inverse_dynamics(model, data, ok, ok, bad); }, "a");
  const RobotModel panda = load_robot(robot_file("panda"));
  DynamicsData other(panda);
  names([&] { inverse_dynamics(model, other, ok, ok, ok); }, "data");
}

TEST(Dynamics, EffortLimitsAreTheModules) {
  const RobotModel model = load_robot(robot_file("D"));
  const Vector e = effort_limits(model);
  ASSERT_EQ(e.size(), model.nv());
  for (int j = 0; j < model.nv(); ++j) EXPECT_EQ(e[j], 314.0) << j;
  const Vector p = effort_limits(load_robot(robot_file("panda")));
  EXPECT_EQ(p[0], 87.0);
  EXPECT_EQ(p[6], 12.0);
}

}  // namespace
}  // namespace hmpc
