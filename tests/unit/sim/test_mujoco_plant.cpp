// MujocoPlant: the MuJoCo model of every shipped robot has Pinocchio's
// kinematics; the joint layer tracks its reference, clamps and counts
// torques; the disturbances do what plant.hpp says.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>

#include "hmpc/io/robot_file.hpp"
#include "hmpc/log.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/sim/plant.hpp"
#include "support/counting_new.hpp"

using namespace hmpc;

namespace {

std::vector<std::filesystem::path> shipped_robots() {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator("robots"))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// q uniform inside the joint limits, seeded.
Vector random_q(const RobotModel& model, std::mt19937& gen) {
  Vector q(model.nv());
  for (int j = 0; j < model.nv(); ++j) {
    std::uniform_real_distribution<double> u(model.limits().q_min[j], model.limits().q_max[j]);
    q[j] = u(gen);
  }
  return q;
}

struct Tracking {
  double max_error = 0;       ///< max over joints and periods of |q - q_ref|, rad
  double max_ratio = 0;       ///< max applied |tau| / limit
  double max_demanded = 0;    ///< max demanded |tau| / limit
  double max_over_limit = 0;  ///< max (|tau| - limit), N m, applied torques
  long clamps = 0;
  bool all_finite = true;
};

// Drives the plant with the piecewise-constant acceleration of the joint
// reference home + A (1 - cos(w t)) per joint (A = `amplitude` rad, sign
// alternating over joints), for `seconds`; returns the servo's tracking.
Tracking track_sinusoid(MujocoPlant& plant, double amplitude, double w, double seconds) {
  Tracking r;
  const int nv = plant.nv();
  const double dt = plant.dt();
  Vector a(nv);
  const int steps = static_cast<int>(seconds / dt);
  for (int k = 0; k < steps; ++k) {
    const double tm = (k + 0.5) * dt;
    for (int j = 0; j < nv; ++j) a[j] = (j % 2 ? -1 : 1) * amplitude * w * w * std::cos(w * tm);
    const PlantStatus s = plant.step(a);
    r.all_finite = r.all_finite && s != PlantStatus::Diverged && plant.q().allFinite();
    r.max_error = std::max(r.max_error, (plant.q() - plant.reference_q()).cwiseAbs().maxCoeff());
    r.max_ratio = std::max(r.max_ratio, plant.torque_ratio());
    r.max_demanded = std::max(r.max_demanded, plant.demanded_torque_ratio());
    r.max_over_limit =
        std::max(r.max_over_limit, (plant.torque().cwiseAbs() - plant.effort_limit()).maxCoeff());
  }
  r.clamps = plant.clamp_count();
  return r;
}

}  // namespace

TEST(MujocoPlant, EveryShippedRobotLoadsWithPinocchiosKinematics) {
  std::mt19937 gen(2024);
  const auto robots = shipped_robots();
  ASSERT_GE(robots.size(), 9u);
  for (const auto& file : robots) {
    SCOPED_TRACE(file.string());
    const RobotModel model = load_robot(file);
    MujocoPlant plant(model, 0.01);
    ASSERT_EQ(plant.nv(), model.nv());
    EXPECT_EQ(plant.q(), model.home());
    KinematicsData kin(model);
    double worst_p = 0, worst_R = 0;
    for (int i = 0; i < 50; ++i) {
      const Vector q = i == 0 ? model.home() : random_q(model, gen);
      compute_pose(model, kin, q);
      const Eigen::Isometry3d T = plant.ee_pose(q);
      worst_p = std::max(worst_p, (T.translation() - kin.p).norm());
      worst_R = std::max(worst_R, (T.linear() - kin.R).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst_p, 1e-9) << "ee position, m";
    EXPECT_LT(worst_R, 1e-9) << "ee rotation entries";
    EXPECT_GT(plant.total_mass(), 1.0);
    for (int j = 0; j < model.nv(); ++j) {
      EXPECT_GT(plant.kp()[j], 0) << j;
      EXPECT_GT(plant.kd()[j], 0) << j;
      EXPECT_GT(plant.effort_limit()[j], 0) << j;
    }
  }
}

TEST(MujocoPlant, JointsLockedAwayFromZeroAreWeldedWhereTheModelHoldsThem) {
  // A chain with a revolute (0.6 rad) and a prismatic (0.05 m) joint whose
  // URDF ranges are one value, under rotated origins, and a joint named
  // like its child link, which is also the ee frame.
  const std::string in =
      "<inertial><mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.02\" izz=\"0.03\" "
      "ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>";
  const auto joint = [](const std::string& name, const std::string& type, const std::string& parent,
                        const std::string& child, const std::string& origin,
                        const std::string& axis, double lo, double hi) {
    return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
           "\"/><child link=\"" + child + "\"/><origin " + origin + "/><axis xyz=\"" + axis +
           "\"/><limit lower=\"" + std::to_string(lo) + "\" upper=\"" + std::to_string(hi) +
           "\" effort=\"80\" velocity=\"1\"/></joint>\n";
  };
  RobotDescription d;
  d.name = "welded";
  d.ee_frame = "l5";
  d.urdf_xml =
      "<robot name=\"welded\">\n<link name=\"l0\"/>\n" +
      joint("j1", "revolute", "l0", "l1", "xyz=\"0 0 0.1\"", "0 0 1", -2, 2) +
      "<link name=\"l1\">" + in + "</link>\n" +
      joint("j2", "revolute", "l1", "l2", "xyz=\"0.05 0 0.3\" rpy=\"0.3 0 0.2\"", "0 1 0", 0.6,
            0.6) +
      "<link name=\"l2\">" + in + "</link>\n" +
      joint("j3", "revolute", "l2", "l3", "xyz=\"0 0.02 0.3\" rpy=\"0 0.4 0\"", "1 0 0", -2, 2) +
      "<link name=\"l3\">" + in + "</link>\n" +
      joint("j4", "prismatic", "l3", "l4", "xyz=\"0 0 0.2\" rpy=\"-0.5 0 0.1\"", "0 0.6 0.8", 0.05,
            0.05) +
      "<link name=\"l4\">" + in + "</link>\n" +
      joint("l5", "revolute", "l4", "l5", "xyz=\"0.1 0 0.1\"", "0 0 1", -2, 2) +
      "<link name=\"l5\">" + in + "</link>\n</robot>\n";
  d.home = Vector::Zero(3);
  const RobotModel model(d);
  ASSERT_EQ(model.joint_names(), (std::vector<std::string>{"j1", "j3", "l5"}));
  ASSERT_EQ(model.locked_positions(), (std::vector<double>{0.6, 0.05}));
  // MuJoCo's URDF import warns about j4's equal limits: the warning goes to
  // hmpc's log handler, not to a MUJOCO_LOG.TXT in the working directory.
  std::vector<std::string> warnings;
  const LogHandler before = set_log_handler([&warnings](LogLevel level, std::string_view m) {
    if (level == LogLevel::Warning) warnings.emplace_back(m);
  });
  const std::filesystem::path cwd = std::filesystem::current_path();
  const std::filesystem::path tmp =
      std::filesystem::temp_directory_path() / ("hmpc_mujoco_log_" + std::to_string(::getpid()));
  std::filesystem::create_directories(tmp);
  std::filesystem::current_path(tmp);
  const MujocoPlant plant(model, 0.01);
  std::filesystem::current_path(cwd);
  set_log_handler(before);
  EXPECT_FALSE(std::filesystem::exists(tmp / "MUJOCO_LOG.TXT"));
  std::filesystem::remove_all(tmp);
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings[0].find("MuJoCo: joint 'j2' has equal lower and upper limits"),
            std::string::npos)
      << warnings[0];
  KinematicsData kin(model);
  std::mt19937 gen(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector q = random_q(model, gen);
    compute_pose(model, kin, q);
    const Eigen::Isometry3d T = plant.ee_pose(q);
    EXPECT_LT((T.translation() - kin.p).norm(), 1e-9);
    EXPECT_LT((T.linear() - kin.R).norm(), 1e-9);
  }
}

TEST(MujocoPlant, GeneratedArmsCarryTheModuleMassesAndEffort) {
  const RobotModel model = load_robot("robots/D.yaml");
  MujocoPlant plant(model, 0.01);
  // (yaw + elbow) x 3 + end effector 0.5 kg (docs/modules.md, "Dynamics").
  EXPECT_NEAR(plant.total_mass(), 3 * (3.587 + 0.567 + 3.614 + 1.148) + 0.5, 1e-9);
  for (int j = 0; j < model.nv(); ++j) EXPECT_EQ(plant.effort_limit()[j], 314.0);
}

TEST(MujocoPlant, HoldsStillAgainstGravityAtHome) {
  for (const char* robot : {"robots/D.yaml", "robots/ur5.yaml", "robots/panda.yaml"}) {
    SCOPED_TRACE(robot);
    const RobotModel model = load_robot(robot);
    MujocoPlant plant(model, 0.01);
    const Vector zero = Vector::Zero(model.nv());
    for (int k = 0; k < 200; ++k) ASSERT_NE(plant.step(zero), PlantStatus::Diverged);
    EXPECT_LT((plant.q() - model.home()).cwiseAbs().maxCoeff(), 1e-4);
    EXPECT_LT(plant.v().cwiseAbs().maxCoeff(), 1e-3);
    EXPECT_GT(plant.torque().norm(), 1.0) << "gravity is on";
  }
}

TEST(MujocoPlant, ServoTracksASinusoidOnEveryShippedRobot) {
  for (const auto& file : shipped_robots()) {
    SCOPED_TRACE(file.string());
    const RobotModel model = load_robot(file);
    MujocoPlant plant(model, 0.01);
    const Tracking r = track_sinusoid(plant, 0.2, 1.5, 6.0);
    EXPECT_TRUE(r.all_finite);
    EXPECT_LT(r.max_error, 5e-4) << "rad";
    EXPECT_EQ(r.clamps, 0);
    EXPECT_LE(r.max_ratio, 1.0);
    std::printf("[ servo    ] %-10s max |q - q_ref| %.2e rad, max |tau|/limit %.3f\n",
                model.name().c_str(), r.max_error, r.max_ratio);
  }
}

TEST(MujocoPlant, ModelErrorAndPayloadGrowTheErrorNeverTheTorque) {
  const RobotModel model = load_robot("robots/D.yaml");
  MujocoPlant exact(model, 0.01);
  const Tracking e = track_sinusoid(exact, 0.4, 2.0, 6.0);
  PlantOptions o;
  o.model_error = 0.2;
  o.payload = 1.0;
  o.seed = 3;
  MujocoPlant wrong(model, 0.01, o);
  const Tracking w = track_sinusoid(wrong, 0.4, 2.0, 6.0);
  std::printf("[ servo    ] D exact: max err %.2e rad; model error 20 %% + 1 kg: %.2e rad\n",
              e.max_error, w.max_error);
  EXPECT_TRUE(e.all_finite && w.all_finite);
  EXPECT_GT(w.max_error, 3 * e.max_error);
  EXPECT_LT(w.max_error, 0.05);
  EXPECT_LE(w.max_ratio, 1.0);
  EXPECT_LE(w.max_over_limit, 1e-12);
}

TEST(MujocoPlant, ClampsAtTheEffortLimitAndCountsEveryClamp) {
  const RobotModel model = load_robot("robots/ur5.yaml");
  PlantOptions o;
  o.payload = 40.0;  // beyond what the UR5's wrists can carry
  MujocoPlant plant(model, 0.01, o);
  long saturated = 0;
  Tracking r;
  for (int k = 0; k < 100; ++k) {
    const PlantStatus s = plant.step(Vector::Zero(model.nv()));
    ASSERT_NE(s, PlantStatus::Diverged);
    if (s == PlantStatus::Saturated) ++saturated;
    r.max_over_limit =
        std::max(r.max_over_limit, (plant.torque().cwiseAbs() - plant.effort_limit()).maxCoeff());
    EXPECT_LE(plant.torque_ratio(), 1.0);
  }
  EXPECT_GT(plant.clamp_count(), 0);
  EXPECT_EQ(plant.saturated_steps(), saturated);
  EXPECT_GT(saturated, 0);
  EXPECT_LE(r.max_over_limit, 1e-12);
  EXPECT_GT(plant.demanded_torque_ratio(), 1.0);
}

TEST(MujocoPlant, ModelErrorFactorsAreSeededAndBounded) {
  const RobotModel model = load_robot("robots/B.yaml");
  PlantOptions o;
  o.model_error = 0.3;
  o.seed = 11;
  MujocoPlant a(model, 0.01, o), b(model, 0.01, o);
  ASSERT_FALSE(a.mass_factors().empty());
  EXPECT_EQ(a.mass_factors(), b.mass_factors());
  EXPECT_EQ(a.mass_factors().size(), a.mass_factor_bodies().size());
  for (double f : a.mass_factors()) {
    EXPECT_GE(f, 0.7);
    EXPECT_LE(f, 1.3);
  }
  o.seed = 12;
  MujocoPlant c(model, 0.01, o);
  EXPECT_NE(a.mass_factors(), c.mass_factors());
  MujocoPlant nominal(model, 0.01);
  for (double f : nominal.mass_factors()) EXPECT_EQ(f, 1.0);
  o = {};
  o.payload = 2.5;
  MujocoPlant loaded(model, 0.01, o);
  EXPECT_NEAR(loaded.total_mass() - nominal.total_mass(), 2.5, 1e-12);
}

TEST(MujocoPlant, DelayAndNoiseAsTheKinematicPlant) {
  const RobotModel model = load_robot("robots/A.yaml");
  PlantOptions o;
  o.command_delay = true;
  o.position_noise = 1e-4;
  o.velocity_noise = 1e-3;
  o.seed = 5;
  MujocoPlant plant(model, 0.01, o);
  KinematicPlant kin(model, 0.01, o);
  const int nv = model.nv();
  Vector a = Vector::Constant(nv, 0.3), zero = Vector::Zero(nv);
  double sq = 0, sv = 0;
  int n = 0;
  for (int k = 0; k < 300; ++k) {
    plant.step(k == 0 ? a : zero);
    kin.step(k == 0 ? a : zero);
    if (k == 0) {
      EXPECT_EQ(plant.applied(), zero) << "delayed: nothing applied over period 0";
    }
    if (k == 1) {
      EXPECT_EQ(plant.applied(), a);
    }
    // The servo reference is the kinematic plant's true state.
    ASSERT_LT((plant.reference_q() - kin.q()).cwiseAbs().maxCoeff(), 1e-12);
    // The noise is the same draw on both plants.
    ASSERT_LT(((plant.measured_q() - plant.q()) - (kin.measured_q() - kin.q())).norm(), 1e-12);
    sq += (plant.measured_q() - plant.q()).squaredNorm();
    sv += (plant.measured_v() - plant.v()).squaredNorm();
    n += nv;
  }
  EXPECT_NEAR(std::sqrt(sq / n), 1e-4, 1e-5);
  EXPECT_NEAR(std::sqrt(sv / n), 1e-3, 1e-4);
  EXPECT_LT((plant.q() - kin.q()).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(MujocoPlant, BadSettingsNameTheField) {
  const RobotModel model = load_robot("robots/A.yaml");
  auto names = [&](auto make, const std::string& field) {
    try {
      make();
      ADD_FAILURE() << "no exception; expected one naming " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  names([&] { MujocoPlant p(model, 0.0105); }, "dt");
  names([&] { MujocoPlant p(model, -1); }, "dt");
  ServoSettings s;
  s.bandwidth = 500;
  names([&] { MujocoPlant p(model, 0.01, {}, s); }, "bandwidth");
  s = {};
  s.rate = 10;
  names([&] { MujocoPlant p(model, 0.01, {}, s); }, "rate");
  s = {};
  s.damping_ratio = 0;
  names([&] { MujocoPlant p(model, 0.01, {}, s); }, "damping_ratio");
  s = {};
  s.joint_friction = -1;
  names([&] { MujocoPlant p(model, 0.01, {}, s); }, "joint_friction");
  PlantOptions o;
  o.model_error = 2;
  names([&] { MujocoPlant p(model, 0.01, o); }, "model_error");
  MujocoPlant p(model, 0.01);
  names([&] { p.reset(Vector::Zero(2), Vector::Zero(2)); }, "reset");
  Vector bad = Vector::Zero(model.nv());
  bad[0] = NAN;
  EXPECT_EQ(p.step(bad), PlantStatus::RejectedCommand);
  EXPECT_TRUE(p.q().allFinite());
}

TEST(MujocoPlant, ResetRestartsTheRun) {
  const RobotModel model = load_robot("robots/B.yaml");
  MujocoPlant plant(model, 0.01);
  const Vector a = Vector::Constant(model.nv(), 0.2);
  for (int k = 0; k < 50; ++k) plant.step(a);
  const Vector q50 = plant.q();
  plant.reset(model.home(), Vector::Zero(model.nv()));
  EXPECT_EQ(plant.time(), 0.0);
  EXPECT_EQ(plant.clamp_count(), 0);
  for (int k = 0; k < 50; ++k) plant.step(a);
  EXPECT_EQ(plant.q(), q50) << "deterministic";
}

TEST(MujocoPlant, StepDoesNotAllocate) {
  const RobotModel model = load_robot("robots/panda.yaml");
  PlantOptions o;
  o.command_delay = true;
  o.position_noise = 1e-4;
  o.velocity_noise = 1e-3;
  o.model_error = 0.2;
  o.payload = 1.0;
  MujocoPlant plant(model, 0.01, o);
  const Vector a = Vector::Constant(model.nv(), 0.1);
  plant.step(a);
  const long n = hmpc::testing::count_allocations([&] {
    for (int k = 0; k < 100; ++k) plant.step(a);
  });
  EXPECT_EQ(n, 0);
}

// The bodies the physics plant simulates are checked before MuJoCo sees
// them (PhysicsBounds): a moving body without mass (none given, or one
// urdfdom cannot read), an absurd mass, inertia or centre of mass is an
// InputError naming the robot file, `urdf`, its line and the link, on one
// line (MuJoCo's own refusal was three lines without FILE:LINE, a NaN mass
// 24 lines with urdfdom's raw output; 1e308 kg diverged at the first tick).
TEST(Physics, AbsurdBodiesAreRefusedNamingTheRobotFileAndTheLink) {
  const std::string dir = "tests/data/robot/physics/";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"zero_mass",
       "link 'l1' (moved by joint 'j1', with the links fixed to it) has a mass of 0 kg"},
      {"no_inertial", "has a mass of 0 kg (a link without <inertial>"},
      {"nan_mass", "has a mass of 0 kg (a link without <inertial>"},
      {"huge_mass",
       "has a mass of 1e+308 kg; the physics plant needs each moving body's mass in "
       "[1e-06, 10000] kg"},
      {"huge_inertia", "has an inertia entry outside [-10000, 10000] kg m^2"},
      {"far_com", "has its centre of mass more than 10 m from its joint"},
  };
  hmpc::set_log_handler([](hmpc::LogLevel, std::string_view) {});  // urdfdom's NaN warning
  for (const auto& [name, expect] : cases) {
    SCOPED_TRACE(name);
    const RobotModel model = load_robot(dir + name + ".yaml");  // kinematics load
    try {
      MujocoPlant plant(model, 0.01);
      ADD_FAILURE() << "built";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(dir + name + ".yaml:3: urdf: ", 0), 0u) << what;
      EXPECT_NE(what.find(expect), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
  hmpc::set_log_handler(nullptr);
  EXPECT_NO_THROW(MujocoPlant(load_robot(dir + "good.yaml"), 0.01));
}
