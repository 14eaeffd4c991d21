// The MuJoCo plant's two joint servos (plant.hpp, docs/plant.md): the ideal
// one gives its golden state bit for bit and stays stable on random arms;
// the module one has the module's gains and effort, measures through its
// encoder and estimates the velocity, feeds forward the controller's nominal
// model, delays by its bus ticks, clamps at the effort limits, does not
// allocate, refuses bad settings naming the field.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hmpc/io/robot_file.hpp"
#include "hmpc/log.hpp"
#include "hmpc/robot/dynamics.hpp"
#include "hmpc/robot/random_arm.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/sim/plant.hpp"
#include "support/counting_new.hpp"

using namespace hmpc;

namespace {

ServoSettings module_servo() {
  ServoSettings s;
  s.profile = ServoProfile::Module;
  return s;
}

// The command of the golden runs: a_j = +-1.2 cos(2 t + 0.3 j) rad/s^2 at
// the period's midpoint t, sign alternating over joints.
void drive(Plant& p, int periods) {
  Vector a(p.nv());
  for (int k = 0; k < periods; ++k) {
    const double t = (k + 0.5) * 0.01;
    for (int j = 0; j < p.nv(); ++j)
      a[j] = (j % 2 == 0 ? 1 : -1) * 0.3 * 4.0 * std::cos(2.0 * t + 0.3 * j);
    p.step(a);
  }
}

// On a mismatch one failure, with every value got in hexfloat (the golden
// to paste when a change of the servo is meant).
void expect_bits(const Vector& got, const std::vector<double>& want, const char* what) {
  ASSERT_EQ(got.size(), static_cast<Eigen::Index>(want.size())) << what;
  std::ostringstream all;
  all << std::hexfloat;
  bool same = true;
  for (Eigen::Index j = 0; j < got.size(); ++j) {
    all << (j ? ", " : "") << got[j];
    same = same && got[j] == want[static_cast<std::size_t>(j)];
  }
  EXPECT_TRUE(same) << what << ": got {" << all.str() << "}";
}

}  // namespace

// The state after 150 periods of the golden command, as the ideal servo
// with gains on the effective inertia at the reference made it: every bit,
// so that no change of the plant's arithmetic passes unseen. On D nominal,
// and on the Panda with every disturbance.
TEST(IdealServo, GivesTheGoldenStateBitForBit) {
  {
    const RobotModel model = load_robot("robots/D.yaml");
    MujocoPlant p(model, 0.01);
    drive(p, 150);
    expect_bits(p.q(),
                {0x1.31a517d0c0626p-1, 0x1.771f53bc7fccfp-3, 0x1.13ad425820c0fp-7,
                 0x1.4cfee117d4c3cp+0, -0x1.2a89c842a537p-1, 0x1.281a7dba8718bp+1},
                "D q");
    expect_bits(p.v(),
                {0x1.5d4f9ebd6b481p-4, 0x1.15debcb788212p-2, -0x1.351e36240848cp-1,
                 0x1.c3b2317d08be5p-1, -0x1.14f45d3bacca8p+0, 0x1.2f531038e24abp+0},
                "D v");
    expect_bits(p.torque(),
                {-0x1.805c180f532e2p+0, 0x1.0d62e7c85d752p+4, -0x1.2e3cc84398f5ap+2,
                 -0x1.7d4723b21a3a7p+4, -0x1.033b8e7bd8594p+2, 0x1.74b29f7a7994p-5},
                "D torque");
    EXPECT_EQ(p.measured_q(), p.q());
    EXPECT_EQ(p.measured_v(), p.v());
    expect_bits(Eigen::Vector2d(p.stated_position_error(), p.stated_velocity_error()),
                {0x1.38603575f86bbp-13, 0x1.9a3c8ec3ecb05p-6}, "D stated");
  }
  {
    const RobotModel model = load_robot("robots/panda.yaml");
    PlantOptions o;
    o.command_delay = true;
    o.position_noise = 1e-4;
    o.velocity_noise = 1e-3;
    o.model_error = 0.2;
    o.payload = 1.0;
    o.seed = 4;
    MujocoPlant p(model, 0.01, o);
    drive(p, 150);
    expect_bits(
        p.q(),
        {0x1.313e60a1ca43p-1, -0x1.1aa6031ee816dp+0, 0x1.dd2b3cfb0b604p-7, -0x1.0894f7a034028p+1,
         -0x1.24db5b3312d4bp-1, 0x1.2f3dc19720d4ap+1, -0x1.648565e28f9b2p-3},
        "panda q");
    expect_bits(
        p.v(),
        {0x1.8ce846193ce2fp-4, 0x1.087b24edd523bp-2, -0x1.30158ae9181fap-1, 0x1.c035c177b5ebcp-1,
         -0x1.142a5b9ec9a61p+0, 0x1.3008301852ccdp+0, -0x1.2ed3e3736bc56p+0},
        "panda v");
    expect_bits(
        p.measured_q(),
        {0x1.3141e45e7b04bp-1, -0x1.1aa23d7e97085p+0, 0x1.e1cfaf40547cep-7, -0x1.0898967f4b6adp+1,
         -0x1.24dcba3700cabp-1, 0x1.2f37401feb728p+1, -0x1.64ce318c7b52fp-3},
        "panda measured q");
    expect_bits(
        p.measured_v(),
        {0x1.887fd2c4a2cdep-4, 0x1.0875fd76f87bbp-2, -0x1.2fbb548f295c8p-1, 0x1.c058f2372fc23p-1,
         -0x1.143297eea82ccp+0, 0x1.302bad420d59bp+0, -0x1.2e935e3731e54p+0},
        "panda measured v");
    expect_bits(
        p.torque(),
        {-0x1.84812481b1e9ap-2, 0x1.787d5949513fep+3, -0x1.22b7aa7d1a124p+2, 0x1.4105412dcb2aep+4,
         -0x1.0588ad5e97346p-1, 0x1.c5b0f6beb7545p+1, -0x1.1310c9c3d7e7ep+0},
        "panda torque");
    EXPECT_EQ(p.clamp_count(), 0);
    expect_bits(Eigen::Vector2d(p.stated_position_error(), p.stated_velocity_error()),
                {0x1.62f341f7f1371p-13, 0x1.d2260c4ea30d3p-6}, "panda stated");
  }
}

namespace {

// Largest eigenvalue modulus of h (M(q) + armature)^-1 diag(kd): the
// servo's damping as explicit Euler sees it, stable below 2.
double damping_eigenvalue(const RobotModel& model, DynamicsData& dyn, const Vector& q,
                          const Vector& kd, const ServoSettings& servo) {
  Matrix M = mass_matrix(model, dyn, q);
  M.diagonal().array() += servo.armature;
  const Matrix A = M.llt().solve(Matrix(kd.asDiagonal())) / servo.rate;
  return A.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace

// Random arms (seed 7, random limits, as hmpc sweep draws them), driven by
// the golden command from home: at every period the ideal servo's damping
// eigenvalue stays within its bound 2 zeta w h nv (< 2), the physics never
// diverges nor clamps, and the joints follow the reference. The set holds
// arms on which gains on the diagonal inertia M_jj(home) + armature put
// that eigenvalue above 2 at home.
TEST(IdealServo, StaysWithinItsDampingBoundAndTracksOnCoupledRandomArms) {
  RandomArmOptions ro;
  ro.random_limits = true;
  const ServoSettings servo;
  int unstable_on_the_diagonal = 0;
  for (std::uint64_t i = 0; i < 16; ++i) {
    const RandomArm arm = make_random_arm(7, i, ro, "arm_" + std::to_string(i));
    const RobotModel& model = arm.model;
    const int nv = model.nv();
    DynamicsData dyn(model);
    {
      const Matrix& M = mass_matrix(model, dyn, model.home());
      const Vector diagonal = 2.0 * servo.damping_ratio * servo.bandwidth *
                              (M.diagonal().array() + servo.armature).matrix();
      unstable_on_the_diagonal +=
          damping_eigenvalue(model, dyn, model.home(), diagonal, servo) > 2.0;
    }
    const double bound = 2.0 * servo.damping_ratio * servo.bandwidth / servo.rate * nv;
    MujocoPlant p(model, 0.01);
    Vector a(nv);
    double worst = 0, error = 0;
    for (int k = 0; k < 150; ++k) {
      const Vector at = p.reference_q();
      const double t = (k + 0.5) * 0.01;
      for (int j = 0; j < nv; ++j)
        a[j] = (j % 2 == 0 ? 1 : -1) * 0.3 * 4.0 * std::cos(2.0 * t + 0.3 * j);
      ASSERT_NE(p.step(a), PlantStatus::Diverged) << model.name() << " period " << k;
      worst = std::max(worst, damping_eigenvalue(model, dyn, at, p.kd(), servo));
      error = std::max(error, (p.q() - p.reference_q()).cwiseAbs().maxCoeff());
    }
    EXPECT_LE(worst, bound + 1e-9) << model.name();
    EXPECT_EQ(p.clamp_count(), 0) << model.name();
    EXPECT_LT(error, 1e-3) << model.name() << ": rad from the reference";
  }
  EXPECT_GT(unstable_on_the_diagonal, 0);
}

// The gains are those of the effective inertia at the period's reference:
// after each period, kd() and kp() are 2 zeta w I and w^2 I with I_j = 1 /
// ((M(q_r) + armature)^-1)_jj at the reference the period began from; after
// reset(q0), those at q0.
TEST(IdealServo, GainsFollowTheEffectiveInertiaOfTheReference) {
  const RobotModel model = load_robot("robots/D.yaml");
  const ServoSettings servo;
  DynamicsData dyn(model);
  const double w = servo.bandwidth, z = servo.damping_ratio;
  auto expect_gains_at = [&](const MujocoPlant& p, const Vector& q, const std::string& what) {
    Matrix M = mass_matrix(model, dyn, q);
    M.diagonal().array() += servo.armature;
    const Vector inertia = M.inverse().diagonal().cwiseInverse();
    for (int j = 0; j < model.nv(); ++j) {
      EXPECT_NEAR(p.kd()[j], 2.0 * z * w * inertia[j], 1e-9 * p.kd()[j]) << what << " joint " << j;
      EXPECT_NEAR(p.kp()[j], w * w * inertia[j], 1e-9 * p.kp()[j]) << what << " joint " << j;
    }
  };
  MujocoPlant p(model, 0.01);
  expect_gains_at(p, model.home(), "at construction");
  Vector a = Vector::Constant(model.nv(), 2.0);
  Vector before = p.kd();
  for (int k = 0; k < 60; ++k) {
    const Vector at = p.reference_q();
    p.step(a);
    expect_gains_at(p, at, "period " + std::to_string(k));
  }
  EXPECT_GT((p.kd() - before).cwiseAbs().maxCoeff(), 1e-3 * before.maxCoeff())
      << "the reference moved 0.36 rad per joint; the gains must have moved with it";
  Vector q0 = model.home();
  q0[1] += 0.5, q0[2] -= 0.7;
  p.reset(q0, Vector::Zero(model.nv()));
  expect_gains_at(p, q0, "after reset");
}

// Settings beyond the stability the gains guarantee (nv w h (zeta + w h /
// 4) >= 1) are accepted with a Warning naming the condition; the defaults
// on D are not warned about.
TEST(IdealServo, WarnsWhereItsStabilityIsNotGuaranteed) {
  const RobotModel model = load_robot("robots/D.yaml");
  std::vector<std::string> warnings;
  const LogHandler previous = set_log_handler([&](LogLevel level, std::string_view m) {
    if (level == LogLevel::Warning) warnings.emplace_back(m);
  });
  { MujocoPlant quiet(model, 0.01); }
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  ServoSettings fast;
  fast.bandwidth = 200.0;  // 6 x 0.2 x (1 + 0.05) = 1.26
  { MujocoPlant loud(model, 0.01, {}, fast); }
  set_log_handler(previous);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("stability is not guaranteed on 6 joints"), std::string::npos)
      << warnings[0];
  EXPECT_NE(warnings[0].find("nv w h (zeta + w h / 4) < 1"), std::string::npos) << warnings[0];
}

TEST(ServoProfile, NamesRoundTripAndUnknownOnesAreRefused) {
  for (const ServoProfile p : {ServoProfile::Ideal, ServoProfile::Module})
    EXPECT_EQ(servo_profile_from_string(to_string(p)), p);
  EXPECT_THROW(servo_profile_from_string("perfect"), std::invalid_argument);
  EXPECT_STREQ(servo_name(PlantKind::Kinematic, module_servo()), "none");
  EXPECT_STREQ(servo_name(PlantKind::Mujoco, ServoSettings{}), "ideal");
  EXPECT_STREQ(servo_name(PlantKind::Mujoco, module_servo()), "module");
}

TEST(ModuleServo, HasTheModulesGainsAndEffortScaledForOtherJoints) {
  const RobotModel d = load_robot("robots/D.yaml");
  MujocoPlant pd(d, 0.01, {}, module_servo());
  for (int j = 0; j < d.nv(); ++j) {
    EXPECT_EQ(pd.kp()[j], 1000.0) << j;
    EXPECT_EQ(pd.kd()[j], 30.0) << j;
    EXPECT_EQ(pd.effort_limit()[j], 314.0) << j;
  }
  EXPECT_DOUBLE_EQ(pd.encoder_resolution(), 2 * M_PI / 524288);
  const RobotModel panda = load_robot("robots/panda.yaml");
  MujocoPlant pp(panda, 0.01, {}, module_servo());
  const Vector e = effort_limits(panda);
  for (int j = 0; j < panda.nv(); ++j) {
    EXPECT_DOUBLE_EQ(pp.kp()[j], 1000.0 * e[j] / 314.0) << j;
    EXPECT_DOUBLE_EQ(pp.kd()[j], 30.0 * e[j] / 314.0) << j;
  }
  // The loop each joint gets at home, with the drive's rotor inertia (for
  // docs/plant.md): I = M_jj(home) + armature, w = sqrt(kp / I), zeta = kd /
  // (2 sqrt(kp I)).
  for (const RobotModel* m : {&d, &panda}) {
    MujocoPlant p(*m, 0.01, {}, module_servo());
    DynamicsData dyn(*m);
    const Matrix& M = mass_matrix(*m, dyn, m->home());
    for (int j = 0; j < m->nv(); ++j) {
      const double I = M(j, j) + p.servo().armature;
      std::printf(
          "[ module   ] %-6s joint %d: kp %7.1f kd %5.2f I %.3f kg m^2 w %5.1f rad/s "
          "zeta %.2f\n",
          m->name().c_str(), j, p.kp()[j], p.kd()[j], I, std::sqrt(p.kp()[j] / I),
          p.kd()[j] / (2 * std::sqrt(p.kp()[j] * I)));
    }
    std::printf("[ module   ] %-6s stated error %.2e rad, %.2e rad/s\n", m->name().c_str(),
                p.stated_position_error(), p.stated_velocity_error());
  }
  // The stated error covers at least half a count and the measurement's age.
  EXPECT_GE(pd.stated_position_error(), 0.5 * pd.encoder_resolution() + 1e-3 * 2.0);
  EXPECT_TRUE(std::isfinite(pd.stated_velocity_error()));
  EXPECT_GT(pd.stated_velocity_error(), MujocoPlant(d, 0.01).stated_velocity_error());
}

// The controller's measurement is the encoder's (on its grid, not the true
// position) and the estimated velocity (not the simulator's, but close to
// it once the motion is steady).
TEST(ModuleServo, MeasuresThroughTheEncoderAndEstimatesTheVelocity) {
  const RobotModel model = load_robot("robots/D.yaml");
  MujocoPlant p(model, 0.01, {}, module_servo());
  const int nv = model.nv();
  const double res = p.encoder_resolution();
  const Vector a = Vector::Constant(nv, 0.5);
  double max_v_error = 0;
  for (int k = 0; k < 60; ++k) {
    p.step(k < 40 ? a : Vector::Zero(nv));  // 0.4 s up to 0.2 rad/s, then steady
    for (int j = 0; j < nv; ++j) {
      const double counts = p.measured_q()[j] / res;
      ASSERT_LT(std::abs(counts - std::round(counts)), 1e-6)
          << "on the encoder's grid: period " << k << " joint " << j;
    }
    ASSERT_NE(p.measured_q(), p.q()) << k;
    ASSERT_NE(p.measured_v(), p.v()) << k;
    if (k >= 50)
      max_v_error = std::max(max_v_error, (p.measured_v() - p.v()).cwiseAbs().maxCoeff());
  }
  // Steady 0.2 rad/s: the estimate is within the stated error of the truth.
  EXPECT_LT(max_v_error, p.stated_velocity_error());
  std::printf("[ module   ] D steady 0.2 rad/s: max |v_est - v| %.2e rad/s (stated %.2e)\n",
              max_v_error, p.stated_velocity_error());
}

// Held at home, the torque of the last tick is the controller's nominal
// gravity (not the plant's, with 30 % model error) plus the PD on the
// encoder's position and the estimated velocity, which the measurement is
// (no noise, one tick of bus delay: the sample of the last tick).
TEST(ModuleServo, FeedsForwardTheNominalModelAndServoesOnTheMeasurement) {
  const RobotModel model = load_robot("robots/D.yaml");
  const int nv = model.nv();
  DynamicsData dyn(model);
  const Vector zero = Vector::Zero(nv);
  const Vector g = inverse_dynamics(model, dyn, model.home(), zero, zero);
  for (const double error : {0.0, 0.3}) {
    SCOPED_TRACE(error);
    PlantOptions o;
    o.model_error = error;
    o.seed = 2;
    MujocoPlant p(model, 0.01, o, module_servo());
    for (int k = 0; k < 100; ++k) p.step(zero);
    const Vector expect = g + p.kp().cwiseProduct(model.home() - p.measured_q()) -
                          p.kd().cwiseProduct(p.measured_v());
    EXPECT_LT((p.torque() - expect).cwiseAbs().maxCoeff(), 1e-9);
    if (error > 0) {  // the PD carries what the nominal model gets wrong
      EXPECT_GT((p.torque() - g).cwiseAbs().maxCoeff(), 0.1);
    }
  }
  // The ideal servo also feeds forward the nominal model, on the true state
  // (of the last tick's start: within a tick's motion of the period's end).
  PlantOptions o;
  o.model_error = 0.3;
  o.seed = 2;
  MujocoPlant ideal(model, 0.01, o);
  for (int k = 0; k < 100; ++k) ideal.step(zero);
  const Vector expect =
      g + ideal.kp().cwiseProduct(model.home() - ideal.q()) - ideal.kd().cwiseProduct(ideal.v());
  EXPECT_LT((ideal.torque() - expect).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_GT((ideal.torque() - g).cwiseAbs().maxCoeff(), 0.1);
}

// With a bus delay of a whole period (10 ticks) the first period's command
// reaches no joint: the arm holds (within the creep of MuJoCo's soft dry
// friction, < 1e-6 rad) and the controller reads the state at the period's
// start; with one tick it moves (about a (9 h)^2 / 2 = 8e-5 rad).
TEST(ModuleServo, TheBusDelaysTheReferenceByItsTicks) {
  const RobotModel model = load_robot("robots/D.yaml");
  const Vector a = Vector::Constant(model.nv(), 2.0);
  ServoSettings s = module_servo();
  s.module.comm_delay_ticks = 10;
  MujocoPlant late(model, 0.01, {}, s);
  late.step(a);
  EXPECT_LT((late.q() - model.home()).cwiseAbs().maxCoeff(), 1e-6);
  MujocoPlant soon(model, 0.01, {}, module_servo());
  soon.step(a);
  EXPECT_GT((soon.q() - model.home()).cwiseAbs().maxCoeff(), 1e-5);
  // The second period: `late` moves now, its measurement is still the
  // sample of the period's start (the state after period 1, at home).
  const Vector q1 = late.q();
  late.step(a);
  EXPECT_GT((late.q() - q1).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((late.measured_q() - q1).cwiseAbs().maxCoeff(), late.encoder_resolution());
}

TEST(ModuleServo, ClampsAtTheEffortLimitsAndDoesNotAllocate) {
  const RobotModel model = load_robot("robots/ur5.yaml");
  PlantOptions o;
  o.payload = 40.0;  // beyond what the UR5's wrists can carry
  MujocoPlant p(model, 0.01, o, module_servo());
  double over = 0;
  for (int k = 0; k < 100; ++k) {
    ASSERT_NE(p.step(Vector::Zero(model.nv())), PlantStatus::Diverged);
    over = std::max(over, (p.torque().cwiseAbs() - p.effort_limit()).maxCoeff());
  }
  EXPECT_GT(p.clamp_count(), 0);
  EXPECT_LE(over, 1e-12);

  const RobotModel panda = load_robot("robots/panda.yaml");
  PlantOptions n;
  n.command_delay = true;
  n.position_noise = 1e-4;
  n.velocity_noise = 1e-3;
  n.model_error = 0.2;
  n.payload = 1.0;
  ServoSettings s = module_servo();
  s.module.comm_delay_ticks = 3;
  MujocoPlant q(panda, 0.01, n, s);
  const Vector a = Vector::Constant(panda.nv(), 0.1);
  q.step(a);
  const long allocations = hmpc::testing::count_allocations([&] {
    for (int k = 0; k < 100; ++k) q.step(a);
  });
  EXPECT_EQ(allocations, 0);
}

TEST(ModuleServo, ResetRestartsTheRun) {
  const RobotModel model = load_robot("robots/B.yaml");
  PlantOptions o;
  o.position_noise = 1e-4;
  MujocoPlant p(model, 0.01, o, module_servo());
  const Vector a = Vector::Constant(model.nv(), 0.2);
  for (int k = 0; k < 50; ++k) p.step(a);
  const Vector q50 = p.q(), m50 = p.measured_q();
  p.reset(model.home(), Vector::Zero(model.nv()));
  for (int k = 0; k < 50; ++k) p.step(a);
  EXPECT_EQ(p.q(), q50);
  EXPECT_EQ(p.measured_q(), m50);
}

TEST(ModuleServo, BadSettingsNameTheField) {
  const RobotModel model = load_robot("robots/A.yaml");
  const auto names = [&](const ServoSettings& s, const std::string& field) {
    try {
      MujocoPlant p(model, 0.01, {}, s);
      ADD_FAILURE() << "no exception; expected one naming " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  ServoSettings s = module_servo();
  s.module.comm_delay_ticks = 0;
  names(s, "module.comm_delay_ticks");
  s = module_servo();
  s.module.comm_delay_ticks = 11;  // more than the 10 ticks of a period
  names(s, "module.comm_delay_ticks");
  s = module_servo();
  s.module.kp = 0;
  names(s, "module.kp");
  s = module_servo();
  s.module.kd = NAN;
  names(s, "module.kd");
  s = module_servo();
  s.module.rated_effort = -1;
  names(s, "module.rated_effort");
  s = module_servo();
  s.module.encoder_bits = 4;
  names(s, "module.encoder_bits");
  s = module_servo();
  s.module.velocity_filter = 600;  // above rate / 2
  names(s, "module.velocity_filter");
}
