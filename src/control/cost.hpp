#pragma once
// A level's cost (private header): targets and row weights from the task
// reference, then H and g of the QP (level.hpp for the QP's form).
#include "level.hpp"

namespace hmpc::detail {

/// Targets, weights and residual of steps k = 1..N: the reference sampled at
/// t + k dt (pose targets in the tangent space at R0, the measured ee
/// rotation), weights by the sample's phase priorities and the level's role,
/// pose targets moved toward the free response where
/// TaskCostSettings::error_saturation clips the error. Reads h.y0.
void build_targets(const LevelModel& model, LevelData& data, const Horizon& h, double t,
                   const TaskReference& reference, const Matrix3& R0);

/// The targets of `base`, a level of another role built along the same
/// horizon, state and reference (neither of them Weighted: the saturated
/// targets do not depend on the role then); only the weights are this
/// level's own.
void take_targets(const LevelModel& model, LevelData& data, const LevelData& base,
                  const TaskReference& reference);

/// H, g of the QP from the targets (after build_targets / take_targets and
/// build_joint_constraints, whose free joint velocities it reads). a_prev:
/// the acceleration applied over the last period (nv, rad/s^2), a_{-1} of
/// the acceleration-change term.
void build_cost(const LevelModel& model, LevelData& data, const Horizon& h,
                const Eigen::Ref<const Vector>& a_prev);

/// The same, reusing `base` (built just before along the same horizon,
/// state, reference, a0 box, a_prev and settings) whose cost rows are a
/// subset of this level's with the same weights and residuals (hmpc's
/// refinement under its low level with low_level_keeps_high_cost):
///   H = H_base + G' W_add G,   g = g_base + G' W_add (y0 - yref),
/// W_add the rows weighted here and not in base. Where the rows do not nest
/// (other weights, other residuals, or a fixed model) it is build_cost().
void build_cost_on(const LevelModel& model, LevelData& data, const Horizon& h,
                   const LevelData& base, const Eigen::Ref<const Vector>& a_prev);

/// The reference build of G' W G (lower triangle into data.Hs) and G' W r
/// (into data.qp.g) over the rows with w > 0, for any model: Eigen rank
/// updates, one per step. build_cost uses it for N = 1; the tests compare it
/// with the dense definition G' W G.
void gauss_newton_reference(const LevelModel& model, LevelData& data, const Horizon& h,
                            const Vector& w);

}  // namespace hmpc::detail
