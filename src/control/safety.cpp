#include "hmpc/control/safety.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hmpc {

Margins limit_margins(const ControllerSettings& s) {
  return {s.arm.margin_sigmas * (s.arm.position_noise + s.dt * s.arm.velocity_noise) +
              s.arm.servo_position_error,
          s.arm.margin_sigmas * s.arm.velocity_noise + s.arm.servo_velocity_error};
}

JointLimits controller_limits(const JointLimits& robot, const ControllerSettings& s) {
  const Margins m = limit_margins(s);
  const double mq = m.position, mv = m.velocity;
  JointLimits L = robot;
  if (mq == 0 && mv == 0) return L;
  const char* q_field = s.arm.servo_position_error > 0 ? "servo_position_error" : "position_noise";
  const char* v_field = s.arm.servo_velocity_error > 0 ? "servo_velocity_error" : "velocity_noise";
  for (Eigen::Index j = 0; j < L.q_max.size(); ++j) {
    const double range = robot.q_max[j] - robot.q_min[j];
    if (std::isfinite(range)) {
      if (!(2 * mq <= 0.9 * range))
        throw std::invalid_argument(std::string(q_field) + ": the position margin of " +
                                    number_text(mq) + " rad leaves joint " + std::to_string(j) +
                                    " less than a tenth of its range of " + number_text(range) +
                                    " rad");
    }
    // An unbounded side stays unbounded (inf - m = inf).
    L.q_max[j] = robot.q_max[j] - mq;
    L.q_min[j] = robot.q_min[j] + mq;
    if (!(mv <= 0.9 * robot.v_max[j]))
      throw std::invalid_argument(std::string(v_field) + ": the velocity margin of " +
                                  number_text(mv) + " rad/s leaves joint " + std::to_string(j) +
                                  " less than a tenth of its limit of " +
                                  number_text(robot.v_max[j]) + " rad/s");
    L.v_max[j] = robot.v_max[j] - mv;
  }
  return L;
}

}  // namespace hmpc
