// The oracle (oracle.hpp, docs/oracle.md): the trajectory optimiser over
// the whole run from the home at rest, and a Controller that replays it.
#include "hmpc/eval/oracle.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace hmpc {

TrajectoryPlan plan_oracle(const RobotModel& model, const TaskReference& reference,
                           const JointLimits& limits, double dt, int steps,
                           const PlanSettings& settings, const std::atomic<int>* stop) {
  check_plan(model, limits, dt, steps, settings);
  PlanStart start;
  start.q0 = model.home();
  start.v0 = Vector::Zero(model.nv());
  return plan_from(model, reference, limits, dt, steps, settings, start, stop);
}

namespace {

class OracleController final : public Controller {
 public:
  OracleController(TrajectoryPlan plan, const ControllerSettings& s) : plan_(std::move(plan)) {
    s.validate();
    settings_ = s;
    const int nv = static_cast<int>(plan_.a.rows());
    for (auto [p, N] : {std::pair{&high_, s.N_h}, std::pair{&low_, s.N_l}}) {
      p->q = Matrix::Zero(nv, N + 1);
      p->qdot = Matrix::Zero(nv, N + 1);
      p->qddot = Matrix::Zero(nv, N);
    }
  }
  const char* name() const override { return "oracle"; }

  ControlStatus step(double t, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& v,
                     const TaskReference&, ControlOutput& out) noexcept override {
    const Eigen::Index nv = plan_.a.rows();
    out.qp_iterations = 0;
    out.timings = StepTimings{};
    out.reason = FallbackReason::None;
    out.high_status = out.low_status = QpStatus::Solved;
    if (out.qddot.size() != nv) out.qddot = Vector::Zero(nv);  // only on a caller's fresh output
    if (!accepts_step_time(t, t_last_, !have_time_) || q.size() != nv || v.size() != nv ||
        !q.allFinite() || !v.allFinite()) {
      out.qddot.setZero();
      out.high_status = out.low_status = QpStatus::NotSetup;
      return out.status = ControlStatus::RejectedState;
    }
    t_last_ = t;
    have_time_ = true;
    const Eigen::Index last = plan_.a.cols() - 1;
    const double kd = std::round(t / settings_.dt);
    const Eigen::Index k = kd <= 0                           ? 0
                           : kd >= static_cast<double>(last) ? last
                                                             : static_cast<Eigen::Index>(kd);
    out.qddot = plan_.a.col(k);
    for (Prediction* p : {&high_, &low_}) {
      const Eigen::Index N = p->qddot.cols();
      for (Eigen::Index i = 0; i <= N; ++i) {
        const Eigen::Index c = std::min(k + i, last);
        p->q.col(i) = plan_.q.col(c);
        p->qdot.col(i) = plan_.v.col(c);
        if (i < N) p->qddot.col(i) = plan_.a.col(c);
      }
    }
    return out.status = ControlStatus::Ok;
  }
  void reset() noexcept override { have_time_ = false; }
  const Prediction& high_prediction() const override { return high_; }
  const Prediction& prediction() const override { return low_; }

 private:
  TrajectoryPlan plan_;
  double t_last_ = 0.0;  // s: the last accepted step's time
  bool have_time_ = false;
  Prediction high_, low_;
};

}  // namespace

std::unique_ptr<Controller> make_oracle_controller(TrajectoryPlan plan,
                                                   const ControllerSettings& settings) {
  const Eigen::Index nv = plan.a.rows();
  if (nv < 1 || plan.a.cols() < 1 || plan.q.rows() != nv || plan.v.rows() != nv ||
      plan.q.cols() != plan.a.cols() || plan.v.cols() != plan.a.cols() || !plan.a.allFinite())
    throw std::invalid_argument(
        "make_oracle_controller: plan.q, plan.v, plan.a must be finite nv x steps matrices");
  return std::make_unique<OracleController>(std::move(plan), settings);
}

}  // namespace hmpc
