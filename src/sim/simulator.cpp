#include "hmpc/sim/simulator.hpp"

#include <cmath>
#include <stdexcept>

namespace hmpc {

void SimulatorOptions::validate() const {
  if (!(std::isfinite(position_noise) && position_noise >= 0))
    throw std::invalid_argument("position_noise must be finite and >= 0");
  if (!(std::isfinite(velocity_noise) && velocity_noise >= 0))
    throw std::invalid_argument("velocity_noise must be finite and >= 0");
}

Simulator::Simulator(const Vector& q0, const Vector& v0, double dt, const SimulatorOptions& o)
    : q_(q0),
      v_(v0),
      mq_(q0),
      mv_(v0),
      pending_(Vector::Zero(q0.size())),
      applied_(Vector::Zero(q0.size())),
      dt_(dt),
      options_(o),
      rng_(o.seed) {
  if (q0.size() != v0.size()) throw std::invalid_argument("Simulator: q0 and v0 sizes differ");
  if (!(dt > 0)) throw std::invalid_argument("Simulator: dt must be > 0");
  o.validate();
  measure();
}

void Simulator::step(const Eigen::Ref<const Vector>& qddot) {
  if (options_.command_delay) {
    applied_ = pending_;
    pending_ = qddot;
  } else {
    applied_ = qddot;
  }
  q_ += dt_ * v_ + (0.5 * dt_ * dt_) * applied_;
  v_ += dt_ * applied_;
  t_ += dt_;
  measure();
}

void Simulator::measure() {
  mq_ = q_;
  mv_ = v_;
  if (options_.position_noise > 0)
    for (Eigen::Index i = 0; i < mq_.size(); ++i) mq_[i] += options_.position_noise * normal_(rng_);
  if (options_.velocity_noise > 0)
    for (Eigen::Index i = 0; i < mv_.size(); ++i) mv_[i] += options_.velocity_noise * normal_(rng_);
}

}  // namespace hmpc
