#include "hmpc/control/settings.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hmpc/common.hpp"

namespace hmpc {

const char* to_string(ControllerKind k) {
  switch (k) {
    case ControllerKind::Hmpc:
      return "hmpc";
    case ControllerKind::Mpc:
      return "mpc";
    case ControllerKind::Hqp:
      return "hqp";
  }
  return "?";
}

ControllerKind controller_kind_from_string(const std::string& s) {
  if (s == "hmpc") return ControllerKind::Hmpc;
  if (s == "mpc") return ControllerKind::Mpc;
  if (s == "hqp") return ControllerKind::Hqp;
  throw std::invalid_argument("unknown controller '" + s + "' (expected hmpc, mpc or hqp)");
}

void ControllerSettings::validate() const {
  auto positive = [](double x, const char* name) {
    if (!(std::isfinite(x) && x > 0))
      throw std::invalid_argument(std::string(name) + " must be a finite number > 0");
  };
  auto non_negative = [](double x, const char* name) {
    if (!(std::isfinite(x) && x >= 0))
      throw std::invalid_argument(std::string(name) + " must be a finite number >= 0");
  };
  // A control period outside [0.1 ms, 1 s] is a typo, not a controller
  // (and a tiny one would make a run's step count explode).
  if (!(std::isfinite(dt) && dt >= 1e-4 && dt <= 1.0))
    throw std::invalid_argument("dt must be in [1e-4, 1] s");
  if (N_h < 1 || N_h > 200) throw std::invalid_argument("N_h must be in [1, 200]");
  if (N_l < 1 || N_l > N_h)
    throw std::invalid_argument(
        "N_l must be in [1, N_h]: the low level is linearised along the high level's prediction");
  positive(position_tolerance, "position_tolerance");
  positive(orientation_tolerance, "orientation_tolerance");
  non_negative(velocity_weight, "velocity_weight");
  positive(regularisation_accel_fraction, "regularisation_accel_fraction");
  positive(regularisation_velocity_fraction, "regularisation_velocity_fraction");
  if (!(std::isfinite(regularisation_jerk_time) && regularisation_jerk_time >= 0 &&
        regularisation_jerk_time <= 10.0))
    throw std::invalid_argument("regularisation_jerk_time must be in [0, 10] s");
  if (!(std::isfinite(error_saturation) && error_saturation >= 0 && error_saturation <= 1e6))
    throw std::invalid_argument("error_saturation must be in [0, 1e6] tolerances (0 = off)");
  positive(mpc_secondary_ratio, "mpc_secondary_ratio");
  positive(terminal_weight, "terminal_weight");
  non_negative(priority_tolerance, "priority_tolerance");
  if (!(std::isfinite(position_noise) && position_noise >= 0 && position_noise <= 1))
    throw std::invalid_argument("position_noise must be in [0, 1] rad");
  if (!(std::isfinite(velocity_noise) && velocity_noise >= 0 && velocity_noise <= 10))
    throw std::invalid_argument("velocity_noise must be in [0, 10] rad/s");
  non_negative(servo_position_error, "servo_position_error");
  non_negative(servo_velocity_error, "servo_velocity_error");
  if (!(std::isfinite(margin_sigmas) && margin_sigmas >= 0 && margin_sigmas <= 10))
    throw std::invalid_argument("margin_sigmas must be in [0, 10]");
  if (qp_max_iterations < 1) throw std::invalid_argument("qp_max_iterations must be >= 1");
}

}  // namespace hmpc
