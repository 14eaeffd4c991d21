#pragma once
/// \file simulator.hpp
/// Closed-loop arm simulator: a joint double integrator driven by the
/// commanded acceleration, held constant over each control period dt
/// (exact integration, so q, qdot are what a perfectly tracking joint
/// controller would produce). The measured state may carry noise and the
/// command may be delayed by one period.
#include <random>

#include "hmpc/common.hpp"

namespace hmpc {

struct SimulatorOptions {
  double position_noise = 0.0;  ///< std of additive noise on measured q, rad
  double velocity_noise = 0.0;  ///< std of additive noise on measured qdot, rad/s
  bool command_delay = false;   ///< apply the previous period's command (one-step delay)
  unsigned seed = 1;            ///< noise seed
  void validate() const;        ///< throws std::invalid_argument naming the field
};

class Simulator {
 public:
  /// q0, v0: initial joint state (size nv); dt: period, s.
  Simulator(const Vector& q0, const Vector& v0, double dt, const SimulatorOptions& options = {});
  /// Advance one period with joint acceleration `qddot` (rad/s^2). No allocation.
  void step(const Eigen::Ref<const Vector>& qddot);
  const Vector& q() const { return q_; }              ///< true state, rad
  const Vector& v() const { return v_; }              ///< true state, rad/s
  const Vector& applied() const { return applied_; }  ///< acceleration applied in the last step
  /// Measured state (true state + noise), refreshed by each step().
  const Vector& measured_q() const { return mq_; }
  const Vector& measured_v() const { return mv_; }
  double time() const { return t_; }

 private:
  void measure();
  Vector q_, v_, mq_, mv_, pending_, applied_;
  double dt_, t_ = 0.0;
  SimulatorOptions options_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace hmpc
