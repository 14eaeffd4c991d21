// Plant interface: options, the kinematic plant (a Simulator behind Plant).
#include "hmpc/sim/plant.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace hmpc {

const char* to_string(PlantKind k) {
  switch (k) {
    case PlantKind::Kinematic:
      return "kinematic";
    case PlantKind::Mujoco:
      return "mujoco";
  }
  return "?";
}

PlantKind plant_kind_from_string(const std::string& s) {
  if (s == "kinematic") return PlantKind::Kinematic;
  if (s == "mujoco") return PlantKind::Mujoco;
  throw std::invalid_argument("plant: unknown plant '" + s + "'; expected kinematic or mujoco");
}

const char* to_string(PlantStatus s) {
  switch (s) {
    case PlantStatus::Ok:
      return "ok";
    case PlantStatus::Saturated:
      return "saturated";
    case PlantStatus::RejectedCommand:
      return "rejected_command";
    case PlantStatus::Diverged:
      return "diverged";
  }
  return "?";
}

void PlantOptions::validate() const {
  simulator_options().validate();
  if (!(std::isfinite(model_error) && model_error >= 0 && model_error <= 0.9))
    throw std::invalid_argument("model_error must be in [0, 0.9], got " +
                                std::to_string(model_error));
  if (!(std::isfinite(payload) && payload >= 0 && payload <= 100))
    throw std::invalid_argument("payload must be in [0, 100] kg, got " + number_text(payload));
}

SimulatorOptions PlantOptions::simulator_options() const {
  SimulatorOptions o;
  o.position_noise = position_noise;
  o.velocity_noise = velocity_noise;
  o.command_delay = command_delay;
  o.seed = seed;
  return o;
}

namespace {

void check_kinematic_options(const PlantOptions& o) {
  o.validate();
  if (o.model_error != 0)
    throw std::invalid_argument(
        "model_error: the kinematic plant has no masses to get wrong; use the mujoco plant");
  if (o.payload != 0)
    throw std::invalid_argument(
        "payload: the kinematic plant has no dynamics to carry it; use the mujoco plant");
}

}  // namespace

KinematicPlant::KinematicPlant(const Vector& q0, const Vector& v0, double dt,
                               const PlantOptions& options)
    : zero_(Vector::Zero(q0.size())),
      inf_(Vector::Constant(q0.size(), std::numeric_limits<double>::infinity())),
      dt_(dt),
      options_(options) {
  check_kinematic_options(options);
  if (!(std::isfinite(dt) && dt > 0 && dt <= 1e3))
    throw std::invalid_argument("dt: the control period must be finite, > 0 and <= 1000 s, got " +
                                number_text(dt));
  sim_ = std::make_unique<Simulator>(q0, v0, dt, options.simulator_options());
}

KinematicPlant::KinematicPlant(const RobotModel& model, double dt, const PlantOptions& options)
    : KinematicPlant(model.home(), Vector::Zero(model.nv()), dt, options) {}

PlantStatus KinematicPlant::step(const Eigen::Ref<const Vector>& qddot) noexcept {
  if (qddot.size() != zero_.size() || !qddot.allFinite()) {
    sim_->step(zero_);
    return PlantStatus::RejectedCommand;
  }
  sim_->step(qddot);
  return PlantStatus::Ok;
}

void KinematicPlant::reset(const Vector& q0, const Vector& v0) {
  if (q0.size() != zero_.size() || v0.size() != zero_.size())
    throw std::invalid_argument("reset: q0 and v0 must have size nv = " +
                                std::to_string(zero_.size()));
  if (!q0.allFinite() || !v0.allFinite())
    throw std::invalid_argument("reset: q0 and v0 must be finite");
  // Copy-assigned, not replaced: q(), v() and the other references stay valid
  // (same sizes, so no buffer moves).
  const Simulator fresh(q0, v0, dt_, options_.simulator_options());
  *sim_ = fresh;
}

std::unique_ptr<Plant> make_plant(PlantKind kind, const RobotModel& model, double dt,
                                  const PlantOptions& options, const ServoSettings& servo) {
  if (kind == PlantKind::Mujoco) return std::make_unique<MujocoPlant>(model, dt, options, servo);
  return std::make_unique<KinematicPlant>(model, dt, options);
}

}  // namespace hmpc
