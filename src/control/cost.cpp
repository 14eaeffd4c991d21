#include "cost.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "hmpc/math/dense_kernels.hpp"
#include "hmpc/math/so3.hpp"

namespace hmpc::detail {
namespace {

/// w of step k (1..N) from the phase's priorities and the level's role.
void set_step_weights(const LevelModel& model, LevelData& data, int k, const Priorities& pr) {
  const LevelModel& s = model;
  const double dt = s.dt;
  const double wp = 1.0 / (s.task.position_tolerance * s.task.position_tolerance);
  const double wo = 1.0 / (s.task.orientation_tolerance * s.task.orientation_tolerance);
  const double wv = s.task.velocity_weight * dt * dt;
  const double terminal = (k == model.N) ? s.task.terminal_weight : 1.0;
  for (int i = 0; i < 6; ++i) {
    double level_weight = 0.0;
    switch (model.role) {
      case LevelRole::High:
        level_weight = pr.high[i] ? 1.0 : 0.0;
        break;
      case LevelRole::Low:
        level_weight =
            pr.low[i] ? 1.0 : ((pr.high[i] && s.hierarchy.low_level_keeps_high_cost) ? 1.0 : 0.0);
        break;
      case LevelRole::Weighted:
        level_weight = pr.high[i] ? 1.0 : (pr.low[i] ? s.task.mpc_secondary_ratio : 0.0);
        break;
    }
    data.high_mask[k - 1][i] = pr.high[i];
    const double wdir = (i < 3 ? wp : wo) * level_weight;
    data.w[12 * (k - 1) + i] = wdir * terminal;
    data.w[12 * (k - 1) + 6 + i] = wdir * wv;
  }
}

/// TaskCostSettings::error_saturation on step k's pose targets. The
/// weights of the saturation are those of the task, not of this level's
/// cost: every level of a hierarchy (high, refinement, low) then moves the
/// same target, so the priority rows' e* (measured in the low level against
/// its target) and the low level's errors agree. Only the weighted mpc
/// ranks the secondary directions lower, as its cost does.
void saturate_pose_error(const LevelModel& model, LevelData& data, const Horizon& h, int k,
                         const DirectionMask& high, const DirectionMask& low, double wp,
                         double wo) {
  const auto pose0 = h.y0.segment<6>(12 * (k - 1));
  auto ref = data.yref.segment<6>(12 * (k - 1));
  const double c = model.task.error_saturation;
  for (int b = 0; b < 2; ++b) {  // position rows, orientation rows
    const double wb = b == 0 ? wp : wo;
    double norm2 = 0.0;
    for (int i = 3 * b; i < 3 * b + 3; ++i) {
      const double d = model.role == LevelRole::Weighted
                           ? (high[i] ? 1.0 : (low[i] ? model.task.mpc_secondary_ratio : 0.0))
                           : ((high[i] || low[i]) ? 1.0 : 0.0);
      const double e = pose0[i] - ref[i];
      norm2 += wb * d * e * e;
    }
    data.sat_scale[2 * (k - 1) + b] = 1.0;
    if (!(norm2 > c * c)) continue;
    // Target moved toward the free response: error direction kept, its
    // weighted size c. Rows of other directions scale alike.
    const double scale = c / std::sqrt(norm2);
    data.sat_scale[2 * (k - 1) + b] = scale;
    for (int i = 3 * b; i < 3 * b + 3; ++i) ref[i] = pose0[i] - scale * (pose0[i] - ref[i]);
  }
}

/// sqrt(w)-scaled rows of G of step k (1..N) with w > 0 into `out`'s first
/// rows (columns 0..k nv), their residuals into rs; returns how many.
template <class Rows>
int gather_weighted_rows(const Horizon& h, const Vector& residual, const Vector& w, int k,
                         Rows& out, Vector& rs) {
  const int cols = k * h.nv;
  int rows = 0;
  for (int i = 0; i < 12; ++i) {
    const int r = 12 * (k - 1) + i;
    if (!(w[r] > 0.0)) continue;
    const double sw = std::sqrt(w[r]);
    out.row(rows).head(cols) = sw * h.G.row(r).head(cols);
    rs[rows] = sw * residual[r];
    ++rows;
  }
  return rows;
}

/// G' W G (lower triangle, data.Hs) and G' W r (data.qp.g) by the own
/// kernel, one call per step: step k depends on a_0..a_{k-1} only (G is
/// block lower triangular), so its rows update the leading k nv block.
void gauss_newton_rows(LevelData& data, const Horizon& h, const Vector& w) {
  data.Hs.setZero();
  data.qp.g.setZero();
  for (int k = 1; k <= h.N; ++k) {
    const int cols = k * h.nv;
    const int rows = gather_weighted_rows(h, data.residual, w, k, data.Gr, data.rs);
    if (rows == 0) continue;
    add_gram_lower(data.Hs.data(), h.n, data.Gr.data(), h.n, rows, cols);
    for (int e = 0; e < rows; ++e)
      data.qp.g.head(cols) += data.rs[e] * data.Gr.row(e).head(cols).transpose();
  }
}

/// G' W G and G' W r for any model: the own kernel for N > 1, the reference
/// (Eigen's rank update) for N = 1.
void gauss_newton_varying(const LevelModel& model, LevelData& data, const Horizon& h,
                          const Vector& w) {
  if (h.N > 1)
    gauss_newton_rows(data, h, w);
  else
    gauss_newton_reference(model, data, h, w);
}

/// The fixed model (J_k = J, Jdot_k = Jdot): with G_ki = [alpha_{k-i} J;
/// dt J + beta_{k-i} Jd] (alpha_m = dt^2 (m - 1/2), beta_m = dt^2 (m - 1))
/// and W_k = diag(Wp_k, Wv_k):
///   H_ij = sum_{k > max(i,j)} alpha_{k-i} alpha_{k-j} J'Wp_k J + dt^2 J'Wv_k J
///          + dt beta_{k-j} J'Wv_k Jd + dt beta_{k-i} Jd'Wv_k J
///          + beta_{k-i} beta_{k-j} Jd'Wv_k Jd
/// Steps with equal weights (one run, or a few at a phase switch or a
/// terminal weight) share the four nv x nv products, so a run costs four
/// small products plus scalar sums (docs/formulation.md, section 3).
void build_fixed_gauss_newton(const LevelModel& model, LevelData& data, const Horizon& h) {
  const double dt = model.dt, dt2 = dt * dt;
  const int N = model.N, nv = model.nv;
  const Matrix6x& J = h.J[0];
  const Matrix6x& Jd = h.Jdot[0];
  const Vector& w = data.w;
  auto alpha = [dt2](int m) { return dt2 * (m - 0.5); };
  auto beta = [dt2](int m) { return dt2 * (m - 1.0); };
  data.Hs.setZero();  // lower block triangle
  int k0 = 1;
  while (k0 <= N) {
    int k1 = k0;  // run [k0, k1] of steps with equal weights
    while (k1 < N && w.segment<12>(12 * k1) == w.segment<12>(12 * (k1 - 1))) ++k1;
    const auto wp = w.segment<6>(12 * (k0 - 1));
    const auto wv = w.segment<6>(12 * (k0 - 1) + 6);
    const bool has_p = (wp.array() > 0.0).any(), has_v = (wv.array() > 0.0).any();
    if (has_p) {
      data.WJ.noalias() = wp.asDiagonal() * J;
      data.Mp.noalias() = J.transpose() * data.WJ;
    }
    if (has_v) {
      data.WJ.noalias() = wv.asDiagonal() * J;
      data.Ma.noalias() = J.transpose() * data.WJ;
      data.Mb.noalias() = data.WJ.transpose() * Jd;  // J' Wv Jd
      data.WJ.noalias() = wv.asDiagonal() * Jd;
      data.Mc.noalias() = Jd.transpose() * data.WJ;
    }
    if (has_p || has_v)
      for (int i = 0; i < N; ++i)
        for (int j = 0; j <= i; ++j) {
          // Steps k of the run with k > i (>= j).
          const int ka = std::max(k0, i + 1);
          if (ka > k1) continue;
          double cp = 0, ca = 0, cbj = 0, cbi = 0, cc = 0;
          for (int k = ka; k <= k1; ++k) {
            cp += alpha(k - i) * alpha(k - j);
            ca += dt2;
            cbj += dt * beta(k - j);
            cbi += dt * beta(k - i);
            cc += beta(k - i) * beta(k - j);
          }
          auto blk = data.Hs.block(i * nv, j * nv, nv, nv);
          if (has_p) blk += cp * data.Mp;
          if (has_v) blk += ca * data.Ma + cbj * data.Mb + cbi * data.Mb.transpose() + cc * data.Mc;
        }
    k0 = k1 + 1;
  }
  // Mirror the lower triangle: H exactly symmetric, as the general path's.
  data.qp.H = data.Hs.selfadjointView<Eigen::Lower>();
  // g_j = J' sum_{k>j} (alpha_{k-j} Wp_k r_p,k + dt Wv_k r_v,k)
  //       + Jd' sum_{k>j} beta_{k-j} Wv_k r_v,k
  for (int j = 0; j < N; ++j) {
    Vector6 u = Vector6::Zero(), s = Vector6::Zero();
    for (int k = j + 1; k <= N; ++k) {
      const auto r = data.residual.segment<12>(12 * (k - 1));
      const auto wk = w.segment<12>(12 * (k - 1));
      const Vector6 zv = wk.tail<6>().cwiseProduct(r.tail<6>());
      u += alpha(k - j) * wk.head<6>().cwiseProduct(r.head<6>()) + dt * zv;
      s += beta(k - j) * zv;
    }
    data.qp.g.segment(j * nv, nv).noalias() = J.transpose() * u;
    data.qp.g.segment(j * nv, nv).noalias() += Jd.transpose() * s;
  }
}

}  // namespace

void build_targets(const LevelModel& model, LevelData& data, const Horizon& h, double t,
                   const TaskReference& reference, const Matrix3& R0) {
  const LevelModel& s = model;
  const double dt = s.dt;
  const double wp = 1.0 / (s.task.position_tolerance * s.task.position_tolerance);
  const double wo = 1.0 / (s.task.orientation_tolerance * s.task.orientation_tolerance);
  TaskSample sample;
  for (int k = 1; k <= model.N; ++k) {
    reference.sample(t + k * dt, sample);
    const auto& pr = reference.spec().phases[sample.phase].priorities;
    auto ref = data.yref.segment<12>(12 * (k - 1));
    ref.segment<3>(0) = sample.p;
    ref.segment<3>(3) = log3(sample.R * R0.transpose());
    ref.segment<3>(6) = sample.v;
    ref.segment<3>(9) = sample.w;
    data.phase[k - 1] = sample.phase;
    set_step_weights(model, data, k, pr);
    if (s.task.error_saturation > 0.0)
      saturate_pose_error(model, data, h, k, pr.high, pr.low, wp, wo);
  }
  data.residual = h.y0 - data.yref;
}

void take_targets(const LevelModel& model, LevelData& data, const LevelData& base,
                  const TaskReference& reference) {
  data.yref = base.yref;
  data.sat_scale = base.sat_scale;
  data.residual = base.residual;
  data.high_mask = base.high_mask;
  data.phase = base.phase;
  for (int k = 1; k <= model.N; ++k)
    set_step_weights(model, data, k, reference.spec().phases[data.phase[k - 1]].priorities);
}

namespace {
/// How far joint i's free look-ahead position at step k, p_free_k,i =
/// q_free_k,i + T_i v_free_k,i (T_i = LevelModel::lookahead_i, s), lies
/// past its limit-margin band's edge (rad: negative below band_lo, positive
/// above band_hi, 0 outside the band).
double band_offset(const LevelModel& model, const LevelData& data, int k, int i) {
  const int r = (k - 1) * model.nv + i;
  const double pf = data.q_free[r] + model.lookahead[i] * data.v_free[r];
  return pf - std::clamp(pf, model.band_lo[i], model.band_hi[i]);
}

/// The limit-margin term (LevelModel::wm) into data.qp.H and g: for each
/// joint i and step k whose free look-ahead position p_free_k,i = q_free_k,i
/// + T v_free_k,i (T = LevelModel::lookahead_i, s) lies d deep in the band,
/// 1/2 w (p_k,i - edge)^2 with p_k,i = p_free_k,i + sum_{j<k} (dt^2 (k - j -
/// 1/2) + T dt) a_j,i and w = wm min(1, d / ramp_i): the weight grows from
/// 0 at the band's edge, so H and g are continuous in the state (a weight
/// that jumped on entry would make the command jump).
void add_limit_margin(const LevelModel& model, LevelData& data) {
  if (model.wm == 0.0) return;
  const int N = model.N, nv = model.nv;
  const double dt = model.dt, dt2 = dt * dt;
  for (int k = 1; k <= N; ++k)
    for (int i = 0; i < nv; ++i) {
      const double off = band_offset(model, data, k, i);
      if (off == 0.0) continue;
      const double Tdt = model.lookahead[i] * dt;
      const double w = model.wm * std::min(1.0, std::abs(off) / model.band_ramp[i]);
      const double r = w * off;
      for (int j = 0; j < k; ++j) {
        const double sj = dt2 * (k - j - 0.5) + Tdt;
        data.qp.g[j * nv + i] += sj * r;
        // w (sj sl): the same product for (j, l) and (l, j), H stays exactly symmetric.
        for (int l = 0; l < k; ++l)
          data.qp.H(j * nv + i, l * nv + i) += w * (sj * (dt2 * (k - l - 0.5) + Tdt));
      }
    }
}
/// The damping's target (RegularisationSettings::velocity_feedforward)
/// into g: the R_v term is sum_k |v_k - qdot_ff,k|^2_{R_v}, k = 1..N, whose
/// part in qdot_ff adds -dt R_v sum_{k > j} qdot_ff,k to block j (v_k
/// depends on a_j for j < k, with dt). qdot_ff,k (nv, rad/s) solves
///   (J' W J + R_v M_k) qdot = J' W xdot_ref,k
/// over the task's high-priority rows at step k, with J = h.J[k - 1] (the
/// model the prediction uses over step k; 6 x nv, world-aligned), W their
/// task weights 1/position_tolerance^2 or 1/orientation_tolerance^2 (the
/// same on every level and step, whatever the level's own cost weighs),
/// xdot_ref the reference's twist (m/s, rad/s) scaled like the pose error
/// by error_saturation (data.sat_scale: a target out of reach or far
/// behind asks for no velocity it cannot use); the two sums are added as
/// if the first were times one second squared. M_k = 1 + limit_weight
/// (d / ramp)^2 per joint, d = band_offset(), the depth of the joint's
/// free look-ahead in its limit-margin band.
/// No high-priority row, or a factor that fails (a non-finite J):
/// qdot_ff,k = 0.
void add_velocity_feedforward(const LevelModel& model, LevelData& data, const Horizon& h) {
  const LevelModel& s = model;
  const int N = model.N, nv = model.nv;
  const double dt = s.dt;
  const bool bands = s.limit_margin.fraction > 0.0 && s.regularisation.velocity_limit_weight > 0.0;
  const double wp = 1.0 / (s.task.position_tolerance * s.task.position_tolerance);
  const double wo = 1.0 / (s.task.orientation_tolerance * s.task.orientation_tolerance);
  data.vff_sum.setZero();
  for (int k = N; k >= 1; --k) {
    const Matrix6x& J = h.J[k - 1];
    data.Mff.setZero();
    data.bff.setZero();
    bool any = false;
    for (int i = 0; i < 6; ++i) {
      if (!data.high_mask[k - 1][i]) continue;
      const double wi = i < 3 ? wp : wo;
      any = true;
      const double wx = wi * data.sat_scale[2 * (k - 1) + i / 3] * data.yref[12 * (k - 1) + 6 + i];
      for (int a = 0; a < nv; ++a) {
        const double wja = wi * J(i, a);
        for (int b = 0; b < nv; ++b) data.Mff(a, b) += wja * J(i, b);
        data.bff[a] += wx * J(i, a);
      }
    }
    if (any) {
      for (int j = 0; j < nv; ++j) {
        double m = 1.0;
        if (bands) {
          const double d = band_offset(model, data, k, j) / model.band_ramp[j];
          m += s.regularisation.velocity_limit_weight * d * d;
        }
        data.Mff(j, j) += model.rv[j] * m;
      }
      data.llt_ff.compute(data.Mff);
      if (data.llt_ff.info() == Eigen::Success) {
        data.vff = data.bff;
        data.llt_ff.solveInPlace(data.vff);
        if (data.vff.allFinite()) data.vff_sum += data.vff;
      }
    }
    data.qp.g.segment((k - 1) * nv, nv) -= dt * model.rv.cwiseProduct(data.vff_sum);
  }
}

/// The pull toward the plan, weighted by the plan's weight f in [0, 1]
/// (PlanTargets::weight): the term f/2 sum_k |s_k|^2_W, s = s_free + C a,
/// s_free,k = (v_free,k - v_plan,k) + (q_free,k - q_plan,k) / planner_dt
/// (rad/s), adds f C' W C to H and f C' W s_free to g. Without a valid plan,
/// or at f = 0, nothing: the level is then the level without a planner.
void add_plan_pull(const LevelModel& model, LevelData& data) {
  if (model.w_plan.size() == 0 || data.plan == nullptr || !data.plan->valid) return;
  const double f = data.plan->weight;
  if (!(f > 0.0)) return;
  data.qp.H.noalias() += f * model.H_plan;
  const int N = model.N, nv = model.nv;
  assert(data.plan->q.cols() >= N && data.plan->q.rows() == nv);
  const double inv_tau = 1.0 / model.planner_dt;
  for (int k = 1; k <= N; ++k)
    for (int i = 0; i < nv; ++i) {
      const int r = (k - 1) * nv + i;
      const double s = (data.v_free[r] - data.plan->v(i, k - 1)) +
                       (data.q_free[r] - data.plan->q(i, k - 1)) * inv_tau;
      data.s_plan[r] = f * model.w_plan[i] * s;
    }
  data.qp.g.noalias() += model.C_plan.transpose() * data.s_plan;
}

}  // namespace

void build_cost(const LevelModel& model, LevelData& data, const Horizon& h,
                const Eigen::Ref<const Vector>& a_prev) {
  const double dt = model.dt;
  const int N = model.N, nv = model.nv;
  // H = G' W G + H_reg, g = G' W (y0 - yref) + Sv' R_v (v_free - v_ff) - [R_j a_{-1}; 0]
  // (v_ff: add_velocity_feedforward, zero when off).
  // G' W G is summed over the weighted rows only (a level weights 6 to 12
  // of each step's 12 rows), each row restricted to the columns it can
  // touch, or, for a fixed model, from J and Jdot directly.
  if (h.fixed) {
    build_fixed_gauss_newton(model, data, h);
  } else {
    gauss_newton_varying(model, data, h, data.w);
    data.qp.H = data.Hs.selfadjointView<Eigen::Lower>();
  }
  data.qp.H += model.H_reg;
  // Sv' R_v v_free with v_free = v0 at every step: block j gets dt (N - j) R_v v0.
  for (int bj = 0; bj < N; ++bj)
    for (int j = 0; j < nv; ++j)
      data.qp.g[bj * nv + j] += dt * (N - bj) * model.rv[j] * data.v_free[j];
  if (model.regularisation.velocity_feedforward) add_velocity_feedforward(model, data, h);
  data.qp.g.head(nv) -= model.rj.cwiseProduct(a_prev);
  add_limit_margin(model, data);
  add_plan_pull(model, data);
}

void build_cost_on(const LevelModel& model, LevelData& data, const Horizon& h,
                   const LevelData& base, const Eigen::Ref<const Vector>& a_prev) {
  // Rows of base must be rows of this level with the same weight and
  // residual; the added ones are this level's others.
  bool nested = !h.fixed;
  for (int r = 0; r < 12 * model.N && nested; ++r) {
    if (base.w[r] > 0.0) {
      nested = data.w[r] == base.w[r] && data.residual[r] == base.residual[r];
      data.w_add[r] = 0.0;
    } else {
      data.w_add[r] = data.w[r];
    }
  }
  if (!nested) {
    build_cost(model, data, h, a_prev);
    return;
  }
  gauss_newton_varying(model, data, h, data.w_add);
  data.qp.H = data.Hs.selfadjointView<Eigen::Lower>();
  data.qp.H += base.qp.H;  // base's G' W G plus the (shared) regularisation
  data.qp.g += base.qp.g;
  // base is a High level (the refinement), which has no margin term; its
  // g holds the pull toward the plan (the same free response).
  add_limit_margin(model, data);
}

void gauss_newton_reference(const LevelModel& /*model*/, LevelData& data, const Horizon& h,
                            const Vector& w) {
  data.Hs.setZero();
  data.qp.g.setZero();
  for (int k = 1; k <= h.N; ++k) {
    const int cols = k * h.nv;
    const int rows = gather_weighted_rows(h, data.residual, w, k, data.Gs, data.rs);
    if (rows == 0) continue;
    const auto Gk = data.Gs.topLeftCorner(rows, cols);
    data.Hs.topLeftCorner(cols, cols).selfadjointView<Eigen::Lower>().rankUpdate(Gk.transpose());
    data.qp.g.head(cols).noalias() += Gk.transpose() * data.rs.head(rows);
  }
}

}  // namespace hmpc::detail
