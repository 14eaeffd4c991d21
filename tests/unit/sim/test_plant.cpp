// The Plant interface's kinematic plant and the disturbance options: the
// kinematic plant is today's Simulator behind Plant, bit for bit.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>

#include "hmpc/io/robot_file.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/sim/plant.hpp"
#include "hmpc/sim/simulator.hpp"

using namespace hmpc;

namespace {

// Expects `f` to throw std::invalid_argument whose text names `field`.
template <class F>
void expect_names(F&& f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one naming " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(KinematicPlant, ReproducesSimulatorExactly) {
  const int nv = 6;
  const double dt = 0.01;
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  Vector q0(nv), v0(nv);
  for (int j = 0; j < nv; ++j) q0[j] = u(gen), v0[j] = 0.1 * u(gen);
  for (int variant = 0; variant < 4; ++variant) {
    PlantOptions o;
    o.command_delay = variant & 1;
    if (variant & 2) o.position_noise = 1e-4, o.velocity_noise = 1e-3, o.seed = 42;
    Simulator sim(q0, v0, dt, o.simulator_options());
    KinematicPlant plant(q0, v0, dt, o);
    EXPECT_EQ(plant.kind(), PlantKind::Kinematic);
    EXPECT_FALSE(plant.has_dynamics());
    for (int k = 0; k < 500; ++k) {
      Vector a(nv);
      for (int j = 0; j < nv; ++j) a[j] = u(gen);
      sim.step(a);
      EXPECT_EQ(plant.step(a), PlantStatus::Ok);
      ASSERT_EQ(plant.q(), sim.q()) << "variant " << variant << " step " << k;
      ASSERT_EQ(plant.v(), sim.v());
      ASSERT_EQ(plant.measured_q(), sim.measured_q());
      ASSERT_EQ(plant.measured_v(), sim.measured_v());
      ASSERT_EQ(plant.applied(), sim.applied());
      ASSERT_EQ(plant.time(), sim.time());
    }
    EXPECT_EQ(plant.torque().size(), nv);
    EXPECT_EQ(plant.torque_ratio(), 0.0);
    EXPECT_EQ(plant.clamp_count(), 0);
  }
}

TEST(KinematicPlant, ResetStartsOverWithTheSameNoise) {
  PlantOptions o;
  o.position_noise = 1e-3;
  const Vector q0 = Vector::Constant(3, 0.2), v0 = Vector::Zero(3);
  KinematicPlant plant(q0, v0, 0.01, o);
  const Vector first = plant.measured_q();
  for (int k = 0; k < 10; ++k) plant.step(Vector::Constant(3, 0.3));
  plant.reset(q0, v0);
  EXPECT_EQ(plant.time(), 0.0);
  EXPECT_EQ(plant.q(), q0);
  EXPECT_EQ(plant.measured_q(), first);
  expect_names([&] { plant.reset(Vector::Zero(2), v0); }, "reset");
}

TEST(KinematicPlant, RejectsNonFiniteCommandsWithAStatus) {
  KinematicPlant plant(Vector::Zero(2), Vector::Zero(2), 0.01);
  Vector a(2);
  a << 1.0, std::nan("");
  EXPECT_EQ(plant.step(a), PlantStatus::RejectedCommand);
  EXPECT_EQ(plant.q(), Vector::Zero(2));
  EXPECT_EQ(plant.step(Vector::Zero(3)), PlantStatus::RejectedCommand);
}

TEST(KinematicPlant, RefusesDisturbancesItCannotModel) {
  PlantOptions o;
  o.model_error = 0.1;
  expect_names([&] { KinematicPlant p(Vector::Zero(2), Vector::Zero(2), 0.01, o); }, "model_error");
  o = {};
  o.payload = 1.0;
  expect_names([&] { KinematicPlant p(Vector::Zero(2), Vector::Zero(2), 0.01, o); }, "payload");
}

TEST(PlantOptions, ValidateNamesTheField) {
  auto with = [](auto set) {
    PlantOptions o;
    set(o);
    return o;
  };
  expect_names([&] { with([](PlantOptions& o) { o.position_noise = -1; }).validate(); },
               "position_noise");
  expect_names([&] { with([](PlantOptions& o) { o.velocity_noise = INFINITY; }).validate(); },
               "velocity_noise");
  expect_names([&] { with([](PlantOptions& o) { o.model_error = 0.95; }).validate(); },
               "model_error");
  expect_names([&] { with([](PlantOptions& o) { o.model_error = NAN; }).validate(); },
               "model_error");
  expect_names([&] { with([](PlantOptions& o) { o.payload = -0.1; }).validate(); }, "payload");
  expect_names([&] { with([](PlantOptions& o) { o.payload = 1e3; }).validate(); }, "payload");
  PlantOptions ok;
  ok.model_error = 0.9;
  ok.payload = 100;
  EXPECT_NO_THROW(ok.validate());
}

TEST(PlantKind, Strings) {
  EXPECT_EQ(plant_kind_from_string("kinematic"), PlantKind::Kinematic);
  EXPECT_EQ(plant_kind_from_string("mujoco"), PlantKind::Mujoco);
  EXPECT_STREQ(to_string(PlantKind::Mujoco), "mujoco");
  expect_names([] { plant_kind_from_string("bullet"); }, "plant");
}

TEST(MakePlant, KinematicByDefault) {
  const RobotModel model = load_robot("robots/A.yaml");
  const auto plant = make_plant(PlantKind::Kinematic, model, 0.01);
  EXPECT_EQ(plant->kind(), PlantKind::Kinematic);
  EXPECT_EQ(plant->q(), model.home());
  EXPECT_EQ(plant->v(), Vector::Zero(model.nv()));
}
