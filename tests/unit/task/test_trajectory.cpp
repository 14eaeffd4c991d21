// Trajectories: through every waypoint, C2 (finite differences), limits
// respected and tight, at rest at the ends, SO(3) geodesic at constant rate in
// s, world-axis angular velocity, spiral geometry, start-pose anchoring, no
// allocation in sample().
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <numbers>
#include <random>

#include "hmpc/io/task_file.hpp"
#include "hmpc/task/trajectory.hpp"

// Count heap allocations to prove sample() allocates nothing. GCC flags the
// malloc/free pair inside these replacements as a new/delete mismatch once it
// inlines them; they are a matched pair by construction.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace hmpc {
namespace {

// Independent of the library's so3 helpers: Eigen's angle-axis (via quaternion).
Vector3 log_ref(const Matrix3& R) {
  const Eigen::AngleAxisd aa(Eigen::Quaterniond(R).normalized());
  return aa.angle() * aa.axis();
}
Matrix3 exp_ref(const Vector3& w) {
  const double th = w.norm();
  if (th < 1e-14) return Matrix3::Identity();
  return Eigen::AngleAxisd(th, w / th).toRotationMatrix();
}
double quintic_ref(double tau) {
  return 10 * std::pow(tau, 3) - 15 * std::pow(tau, 4) + 6 * std::pow(tau, 5);
}

TaskSample at(const Trajectory& tr, double t) {
  TaskSample s;
  tr.sample(t, s);
  return s;
}

// Six waypoints, seeded: mixed translation+rotation, a rotation-only segment,
// a translation-only segment; orientations far from identity so world and body
// angular velocities differ.
std::vector<Waypoint> random_waypoints(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Waypoint> w(6);
  for (auto& x : w) {
    x.p = 0.15 * Vector3(u(rng), u(rng), u(rng));
    x.R = exp_ref(1.2 * Vector3(u(rng), u(rng), u(rng)));
  }
  w[3].p = w[2].p;  // 2 -> 3 rotates only
  w[5].R = w[4].R;  // 4 -> 5 translates only
  return w;
}

const WaypointLimits kLimits{0.05, 0.1, 0.4, 0.7};

std::shared_ptr<const WaypointTrajectory> make(const std::vector<Waypoint>& w,
                                               const WaypointLimits& lim = kLimits) {
  auto tr = std::dynamic_pointer_cast<const WaypointTrajectory>(make_waypoint_trajectory(w, lim));
  EXPECT_TRUE(tr);
  return tr;
}

TEST(WaypointTrajectory, PassesThroughEveryWaypointAtRest) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto w = random_waypoints(seed);
    const auto tr = make(w);
    const auto& T = tr->waypoint_times();
    ASSERT_EQ(T.size(), w.size());
    EXPECT_EQ(T.front(), 0.0);
    EXPECT_DOUBLE_EQ(T.back(), tr->duration());
    for (std::size_t i = 0; i < w.size(); ++i) {
      const TaskSample s = at(*tr, T[i]);
      EXPECT_LT((s.p - w[i].p).norm(), 1e-12) << "waypoint " << i;
      EXPECT_LT((s.R - w[i].R).norm(), 1e-12) << "waypoint " << i;
      EXPECT_LT(s.v.norm() + s.a.norm() + s.w.norm() + s.dw.norm(), 1e-12) << "waypoint " << i;
      if (i + 1 < w.size()) {
        EXPECT_GT(T[i + 1], T[i]);
      }
    }
  }
}

TEST(WaypointTrajectory, HoldsEndsOutsideTheInterval) {
  const auto w = random_waypoints(4);
  const auto tr = make(w);
  for (double t : {-1.0, -1e-9, 0.0}) {
    const TaskSample s = at(*tr, t);
    EXPECT_LT((s.p - w.front().p).norm(), 1e-15);
    EXPECT_LT((s.R - w.front().R).norm(), 1e-15);
    EXPECT_EQ(s.v.norm() + s.a.norm() + s.w.norm() + s.dw.norm(), 0.0);
  }
  for (double t : {tr->duration(), tr->duration() + 1e-9, tr->duration() + 10}) {
    const TaskSample s = at(*tr, t);
    EXPECT_LT((s.p - w.back().p).norm(), 1e-15);
    EXPECT_LT((s.R - w.back().R).norm(), 1e-15);
    EXPECT_EQ(s.v.norm() + s.a.norm() + s.w.norm() + s.dw.norm(), 0.0);
  }
  // Just inside the ends: already (almost) at rest, continuously.
  const double e = 1e-6;
  for (double t : {e, tr->duration() - e}) {
    const TaskSample s = at(*tr, t);
    EXPECT_LT(s.v.norm(), 1e-9);
    EXPECT_LT(s.a.norm(), 1e-4);
  }
}

TEST(WaypointTrajectory, DerivativesMatchFiniteDifferences) {
  const auto w = random_waypoints(5);
  const auto tr = make(w);
  const double h = 1e-5;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ut(h, tr->duration() - h);
  double worst_v = 0, worst_a = 0, worst_w = 0, worst_dw = 0;
  for (int k = 0; k < 2000; ++k) {
    const double t = ut(rng);
    const TaskSample s = at(*tr, t), sp = at(*tr, t + h), sm = at(*tr, t - h);
    worst_v = std::max(worst_v, (s.v - (sp.p - sm.p) / (2 * h)).norm());
    worst_a = std::max(worst_a, (s.a - (sp.v - sm.v) / (2 * h)).norm());
    // World-axis angular velocity: R(t+h) R(t-h)^T = exp([w] 2h).
    worst_w = std::max(worst_w, (s.w - log_ref(sp.R * sm.R.transpose()) / (2 * h)).norm());
    worst_dw = std::max(worst_dw, (s.dw - (sp.w - sm.w) / (2 * h)).norm());
  }
  EXPECT_LT(worst_v, 1e-8);
  EXPECT_LT(worst_a, 1e-6);  // across a boundary the jerk jumps: O(h) there
  EXPECT_LT(worst_w, 1e-8);
  EXPECT_LT(worst_dw, 1e-6);
  // A body-axis angular velocity would not pass: the test can tell them apart.
  const TaskSample s = at(*tr, 0.5 * (tr->waypoint_times()[0] + tr->waypoint_times()[1]));
  EXPECT_GT((s.R.transpose() * s.w - s.w).norm(), 1e-3);
}

TEST(WaypointTrajectory, ContinuousUpToAccelerationAcrossBoundaries) {
  const auto w = random_waypoints(6);
  const auto tr = make(w);
  const auto& T = tr->waypoint_times();
  for (std::size_t i = 1; i + 1 < T.size(); ++i) {
    for (double d : {1e-5, 1e-7}) {
      const TaskSample a = at(*tr, T[i] - d), b = at(*tr, T[i] + d);
      // Values and the first two derivatives close to each other (and to the
      // waypoint at rest) as d -> 0; the bound scales with d.
      EXPECT_LT((a.p - b.p).norm(), 1e-3 * d) << i;
      EXPECT_LT((a.v - b.v).norm(), 1e-2 * d) << i;
      EXPECT_LT((a.a - b.a).norm(), 1e2 * d) << i;
      EXPECT_LT((log_ref(a.R.transpose() * b.R)).norm(), 1e-2 * d) << i;
      EXPECT_LT((a.w - b.w).norm(), 1e-1 * d) << i;
      EXPECT_LT((a.dw - b.dw).norm(), 1e3 * d) << i;
    }
  }
}

// Dense sampling of each segment: the limits hold and one of them is reached
// (the segment is the shortest quintic within the limits).
void check_limits_tight(const WaypointTrajectory& tr, const WaypointLimits& lim) {
  const auto& T = tr.waypoint_times();
  for (std::size_t i = 0; i + 1 < T.size(); ++i) {
    double v = 0, a = 0, w = 0, dw = 0;
    const int n = 4000;
    for (int j = 0; j <= n; ++j) {
      const TaskSample s = at(tr, T[i] + (T[i + 1] - T[i]) * j / n);
      v = std::max(v, s.v.norm());
      a = std::max(a, s.a.norm());
      w = std::max(w, s.w.norm());
      dw = std::max(dw, s.dw.norm());
    }
    EXPECT_LE(v, lim.max_velocity * (1 + 1e-9)) << "segment " << i;
    EXPECT_LE(a, lim.max_acceleration * (1 + 1e-9)) << "segment " << i;
    EXPECT_LE(w, lim.max_angular_velocity * (1 + 1e-9)) << "segment " << i;
    EXPECT_LE(dw, lim.max_angular_acceleration * (1 + 1e-9)) << "segment " << i;
    const double tight =
        std::max({v / lim.max_velocity, a / lim.max_acceleration, w / lim.max_angular_velocity,
                  dw / lim.max_angular_acceleration});
    EXPECT_GT(tight, 1 - 1e-5) << "segment " << i << " is slower than needed";
  }
}

TEST(WaypointTrajectory, LimitsRespectedAndTight) {
  for (unsigned seed : {7u, 8u}) {
    const auto tr = make(random_waypoints(seed));
    check_limits_tight(*tr, kLimits);
  }
  // Long segments are velocity-bound, short ones acceleration-bound: both kinds.
  std::vector<Waypoint> w(3);
  w[1].p = Vector3(2.0, 0, 0);     // long: v limit reached
  w[2].p = Vector3(2.0, 0.01, 0);  // short: a limit reached
  const auto tr = make(w);
  check_limits_tight(*tr, kLimits);
  const double Tlong = tr->waypoint_times()[1], Tshort = tr->waypoint_times()[2] - Tlong;
  EXPECT_NEAR(Tlong, 15.0 / 8.0 * 2.0 / kLimits.max_velocity, 1e-12);
  EXPECT_NEAR(Tshort, std::sqrt(10.0 / std::sqrt(3.0) * 0.01 / kLimits.max_acceleration), 1e-12);
}

TEST(WaypointTrajectory, DefaultAngularLimitsFromTheLinearOnes) {
  // Rotation only: timed by max_velocity / 0.1 m and max_acceleration / 0.1 m.
  std::vector<Waypoint> w(2);
  w[1].R = exp_ref(Vector3(0.0, 0.0, 1.5));
  const auto tr =
      std::dynamic_pointer_cast<const WaypointTrajectory>(make_waypoint_trajectory(w, 0.05, 0.1));
  ASSERT_TRUE(tr);
  EXPECT_DOUBLE_EQ(tr->limits().max_angular_velocity, 0.05 / kAngularLimitRadius);
  EXPECT_DOUBLE_EQ(tr->limits().max_angular_acceleration, 0.1 / kAngularLimitRadius);
  EXPECT_GT(tr->duration(), 0.0);
  check_limits_tight(*tr, tr->limits());
  EXPECT_EQ(at(*tr, 0.5 * tr->duration()).v.norm(), 0.0);
}

TEST(WaypointTrajectory, OrientationIsAConstantRateGeodesicInS) {
  const auto w = random_waypoints(9);
  const auto tr = make(w);
  const auto& T = tr->waypoint_times();
  for (std::size_t i = 0; i + 1 < w.size(); ++i) {
    const Vector3 phi = log_ref(w[i].R.transpose() * w[i + 1].R);
    for (int j = 1; j < 50; ++j) {
      const double tau = j / 50.0;
      const TaskSample s = at(*tr, T[i] + tau * (T[i + 1] - T[i]));
      const double sr = quintic_ref(tau);
      // Eq. 2 with t/T -> s(tau): log(R_i^T R(t)) = s phi, the same s as the position.
      EXPECT_LT((log_ref(w[i].R.transpose() * s.R) - sr * phi).norm(), 1e-10) << i << " " << j;
      EXPECT_LT((s.p - (w[i].p + sr * (w[i + 1].p - w[i].p))).norm(), 1e-12);
      // Fixed axis in world axes.
      if (phi.norm() > 1e-9) {
        EXPECT_LT((s.w.normalized() - w[i].R * phi.normalized()).norm(), 1e-9);
      }
    }
  }
}

TEST(WaypointTrajectory, LogIsRobustNearPi) {
  std::vector<Waypoint> w(2);
  w[1].R = exp_ref(Vector3(1, 2, -1).normalized() * (std::numbers::pi - 1e-7));
  const auto tr = make(w);
  const TaskSample s = at(*tr, tr->duration());
  EXPECT_LT((s.R - w[1].R).norm(), 1e-12);
  // Just before the end the interpolant is within the geodesic of length ~pi.
  const TaskSample m = at(*tr, 0.5 * tr->duration());
  EXPECT_NEAR(log_ref(m.R).norm(), 0.5 * (std::numbers::pi - 1e-7), 1e-6);
}

TEST(WaypointTrajectory, RejectsBadInput) {
  auto field_of = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const InputError& e) {
      return e.field();
    }
    return "<no error>";
  };
  std::vector<Waypoint> two(2);
  two[1].p = Vector3(0.1, 0, 0);
  EXPECT_EQ(field_of([&] { make_waypoint_trajectory({}, 0.1, 0.1); }), "waypoints");
  EXPECT_EQ(field_of([&] { make_waypoint_trajectory({two[0]}, 0.1, 0.1); }), "waypoints");
  EXPECT_EQ(field_of([&] {
              make_waypoint_trajectory({two[0], two[0]}, 0.1, 0.1);
            }),
            "waypoints[1]");
  EXPECT_EQ(field_of([&] { make_waypoint_trajectory(two, 0.0, 0.1); }), "max_velocity");
  EXPECT_EQ(field_of([&] { make_waypoint_trajectory(two, 0.1, -1.0); }), "max_acceleration");
  EXPECT_EQ(field_of([&] { make_waypoint_trajectory(two, NAN, 0.1); }), "max_velocity");
  auto bad = two;
  bad[1].p.y() = INFINITY;
  EXPECT_EQ(field_of([&] { make_waypoint_trajectory(bad, 0.1, 0.1); }), "waypoints[1]");
  bad = two;
  bad[0].R(0, 0) = 2.0;
  EXPECT_EQ(field_of([&] { make_waypoint_trajectory(bad, 0.1, 0.1); }), "waypoints[0]");
  SpiralSpec sp;
  sp.axis.setZero();
  EXPECT_EQ(field_of([&] { make_spiral_trajectory(sp); }), "spiral.axis");
  sp = SpiralSpec{};
  sp.duration = 0;
  EXPECT_EQ(field_of([&] { make_spiral_trajectory(sp); }), "spiral.duration");
}

// --- spiral ----------------------------------------------------------------

TEST(Spiral, GeometryAboutZ) {
  const SpiralSpec spec;  // radius 0.08, pitch 0.04, turns 2, z, 30 s
  const auto tr = make_spiral_trajectory(spec);
  EXPECT_DOUBLE_EQ(tr->duration(), 30.0);
  const Vector3 c(-spec.radius, 0, 0);  // documented centre for axis z
  const TaskSample s0 = at(*tr, 0.0), s1 = at(*tr, 30.0);
  EXPECT_LT(s0.p.norm(), 1e-15);
  EXPECT_LT((s1.p - Vector3(0, 0, spec.pitch * spec.turns)).norm(), 1e-12);
  EXPECT_LT(s0.v.norm() + s0.a.norm() + s1.v.norm() + s1.a.norm(), 1e-15);
  double prev_angle = 0, unwrapped = 0, prev_z = 0;
  for (int j = 0; j <= 3000; ++j) {
    const double t = 30.0 * j / 3000;
    const TaskSample s = at(*tr, t);
    const Vector3 d = s.p - c;
    EXPECT_NEAR(std::hypot(d.x(), d.y()), spec.radius, 1e-12);
    // Rise proportional to the swept angle: z = pitch * angle / (2 pi).
    const double ang = std::atan2(d.y(), d.x());
    double da = ang - prev_angle;
    if (da > std::numbers::pi) da -= 2 * std::numbers::pi;
    if (da < -std::numbers::pi) da += 2 * std::numbers::pi;
    EXPECT_GE(da, -1e-12);  // winds one way (counter-clockwise about +z)
    unwrapped += da;
    prev_angle = ang;
    EXPECT_NEAR(s.p.z(), spec.pitch * unwrapped / (2 * std::numbers::pi), 1e-12);
    EXPECT_GE(s.p.z(), prev_z - 1e-15);
    prev_z = s.p.z();
    EXPECT_LT((s.R - Matrix3::Identity()).norm(), 1e-15);
    EXPECT_EQ(s.w.norm() + s.dw.norm(), 0.0);
  }
  EXPECT_NEAR(unwrapped, 2 * std::numbers::pi * spec.turns, 1e-9);
}

TEST(Spiral, DerivativesAndAnyAxis) {
  SpiralSpec spec;
  spec.radius = 0.05;
  spec.pitch = -0.03;
  spec.turns = 1.5;
  spec.axis = Vector3(1, 2, 2);  // not unit: normalised
  spec.duration = 12;
  const auto tr = make_spiral_trajectory(spec);
  const Vector3 ax = spec.axis.normalized();
  // Circumcentre of three points of the projected path; then every point is
  // on that circle, and the rise along the axis is pitch * turns.
  auto proj = [&](double t) {
    const Vector3 p = at(*tr, t).p;
    return Vector3(p - p.dot(ax) * ax);
  };
  const Vector3 A = proj(0.0), B = proj(4.0), C = proj(7.0);
  const Vector3 ab = B - A, ac = C - A, n = ab.cross(ac);
  const Vector3 centre =
      A + (ac.squaredNorm() * n.cross(ab) + ab.squaredNorm() * ac.cross(n)) / (2 * n.squaredNorm());
  EXPECT_NEAR(n.normalized().cross(ax).norm(), 0.0, 1e-9);  // circle plane perpendicular to axis
  EXPECT_NEAR((A - centre).norm(), spec.radius, 1e-12);
  EXPECT_NEAR(at(*tr, 12.0).p.dot(ax), spec.pitch * spec.turns, 1e-12);
  const double h = 1e-5;
  for (int j = 1; j < 500; ++j) {
    const double t = 12.0 * j / 500;
    EXPECT_NEAR((proj(t) - centre).norm(), spec.radius, 1e-12);
    const TaskSample s = at(*tr, t), sp = at(*tr, t + h), sm = at(*tr, t - h);
    EXPECT_LT((s.v - (sp.p - sm.p) / (2 * h)).norm(), 1e-9);
    EXPECT_LT((s.a - (sp.v - sm.v) / (2 * h)).norm(), 1e-8);
  }
}

// --- anchoring ---------------------------------------------------------------

TaskSpec spec_of(std::shared_ptr<const Trajectory> path, TaskFrame frame) {
  TaskSpec s;
  s.name = "t";
  s.frame = frame;
  s.path = std::move(path);
  TaskPhase ph;
  ph.t_end = s.path->duration();
  s.phases.push_back(ph);
  return s;
}

TEST(TaskReference, AnchorsAtTheStartPose) {
  const auto path = make(random_waypoints(12));
  const Vector3 p0(0.4, -0.2, 0.6);
  const Matrix3 R0 = exp_ref(Vector3(0.3, -1.0, 2.0));
  const TaskReference ref(spec_of(path, TaskFrame::Start), p0, R0);
  const TaskReference ref_world(spec_of(path, TaskFrame::World), p0, R0);
  const double h = 1e-5;
  for (int j = 0; j <= 200; ++j) {
    const double t = path->duration() * j / 200;
    TaskSample rel, s, sw, sp, sm;
    path->sample(t, rel);
    ref.sample(t, s);
    ref_world.sample(t, sw);
    EXPECT_LT((s.p - (p0 + rel.p)).norm(), 1e-15);
    EXPECT_LT((s.R - rel.R * R0).norm(), 1e-15);
    EXPECT_LT((s.v - rel.v).norm() + (s.a - rel.a).norm(), 1e-15);
    EXPECT_EQ(s.phase, 0);
    EXPECT_LT((sw.p - rel.p).norm() + (sw.R - rel.R).norm(), 1e-15);
    if (j > 0 && j < 200) {
      // The anchored rotation's world angular velocity is still s.w.
      ref.sample(t + h, sp);
      ref.sample(t - h, sm);
      EXPECT_LT((s.w - log_ref(sp.R * sm.R.transpose()) / (2 * h)).norm(), 1e-8);
    }
  }
  EXPECT_EQ(ref.phase_at(-1.0).name, "main");
  EXPECT_EQ(ref.phase_at(1e9).name, "main");
}

TEST(TaskReference, PhaseAtPicksTheWindow) {
  auto spec = spec_of(make_spiral_trajectory(SpiralSpec{}), TaskFrame::Start);
  spec.phases[0].t_end = 10;
  TaskPhase b;
  b.name = "second";
  b.t_begin = 10;
  b.t_end = 30;
  spec.phases.push_back(b);
  const TaskReference ref(spec, Vector3::Zero(), Matrix3::Identity());
  EXPECT_EQ(ref.phase_at(9.999).name, "main");
  EXPECT_EQ(ref.phase_at(10.0).name, "second");
  TaskSample s;
  ref.sample(20, s);
  EXPECT_EQ(s.phase, 1);
  ref.sample(5, s);
  EXPECT_EQ(s.phase, 0);
  spec.phases[1].t_begin = 11;  // gap
  EXPECT_THROW(TaskReference(spec, Vector3::Zero(), Matrix3::Identity()), InputError);
  spec.path = nullptr;
  EXPECT_THROW(TaskReference(spec, Vector3::Zero(), Matrix3::Identity()), InputError);
}

TEST(Trajectory, SampleDoesNotAllocate) {
  const auto wp = make(random_waypoints(13));
  const auto sp = make_spiral_trajectory(SpiralSpec{});
  const TaskReference ref(spec_of(wp, TaskFrame::Start), Vector3(1, 2, 3),
                          exp_ref(Vector3(1, 0, 0)));
  TaskSample s;
  double sink = 0;
  const long before = g_allocations.load();
  for (int j = -10; j <= 1010; ++j) {
    wp->sample(wp->duration() * j / 1000, s);
    sink += s.p.sum();
    sp->sample(30.0 * j / 1000, s);
    sink += s.p.sum();
    ref.sample(wp->duration() * j / 1000, s);
    sink += s.R.sum() + ref.phase_at(j).t_end;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
  // The counter works: a vector allocates.
  const long b2 = g_allocations.load();
  std::vector<double>* v = new std::vector<double>(10);
  delete v;
  EXPECT_GE(g_allocations.load() - b2, 1);
}

// The sweep's task: the default spiral scaled by reach / 1.3 m, so an arm of
// reach 1.3 m gets exactly the default spiral and every displacement scales
// linearly with the reach.
TEST(SpiralForReach, ScalesTheDefaultSpiralLinearlyWithTheReach) {
  const auto ref = make_spiral_trajectory(SpiralSpec{});
  const TaskSpec full = make_spiral_task_for_reach(1.3), half = make_spiral_task_for_reach(0.65);
  ASSERT_EQ(full.phases.size(), 1u);
  EXPECT_EQ(full.frame, TaskFrame::Start);
  EXPECT_DOUBLE_EQ(full.path->duration(), ref->duration());
  EXPECT_DOUBLE_EQ(full.phases[0].t_end, ref->duration());
  TaskSample a, b, c, a0, b0;
  ref->sample(0.0, a0);
  half.path->sample(0.0, b0);
  for (double t : {0.0, 3.7, 11.2, 29.9}) {
    ref->sample(t, a);
    full.path->sample(t, b);
    half.path->sample(t, c);
    EXPECT_LT((a.p - b.p).norm(), 1e-12) << t;
    EXPECT_LT(((c.p - b0.p) - 0.5 * (a.p - a0.p)).norm(), 1e-12) << t;
    EXPECT_LT((c.v - 0.5 * a.v).norm(), 1e-12) << t;
  }
  EXPECT_THROW(make_spiral_task_for_reach(0.0), std::invalid_argument);
  EXPECT_THROW(make_spiral_task_for_reach(std::nan("")), std::invalid_argument);
}

}  // namespace
// time_scaled: p_s(t) = p(S t), so the scaled velocity and acceleration are
// the base's times S and S^2, checked against finite differences of the
// scaled path itself; phases shrink with it; speeds compose; out-of-range
// speeds are refused naming `speed`.
TEST(TimeScaled, DerivativesMatchFiniteDifferencesAndPhasesShrink) {
  const TaskSpec base = load_task("tasks/pick_place_side.yaml");
  for (const double speed : {0.5, 2.0, 3.7}) {
    SCOPED_TRACE(speed);
    const TaskSpec s = time_scaled(base, speed);
    EXPECT_DOUBLE_EQ(s.duration(), base.duration() / speed);
    EXPECT_DOUBLE_EQ(s.speed, speed);
    ASSERT_EQ(s.phases.size(), base.phases.size());
    for (std::size_t i = 0; i < s.phases.size(); ++i) {
      EXPECT_DOUBLE_EQ(s.phases[i].t_begin, base.phases[i].t_begin / speed);
      EXPECT_DOUBLE_EQ(s.phases[i].t_end, base.phases[i].t_end / speed);
    }
    const double h = 1e-6;
    for (double t = 0.01; t < s.duration(); t += s.duration() / 37) {
      TaskSample a, b, c, ref;
      s.path->sample(t - h, a);
      s.path->sample(t, b);
      s.path->sample(t + h, c);
      base.path->sample(speed * t, ref);
      EXPECT_LT((b.p - ref.p).norm(), 1e-12);
      EXPECT_LT(((c.p - a.p) / (2 * h) - b.v).norm(), 1e-5 * (1 + b.v.norm()));
      EXPECT_LT(((c.v - a.v) / (2 * h) - b.a).norm(), 1e-4 * (1 + b.a.norm()));
      EXPECT_LT((b.v - speed * ref.v).norm(), 1e-12);
      EXPECT_LT((b.w - speed * ref.w).norm(), 1e-12);
      EXPECT_LT((b.dw - speed * speed * ref.dw).norm(), 1e-9);
      EXPECT_EQ(b.phase, ref.phase);
    }
  }
  EXPECT_DOUBLE_EQ(time_scaled(time_scaled(base, 2.0), 1.5).speed, 3.0);
  for (const double bad : {0.0, -1.0, 101.0, std::nan(""), HUGE_VAL}) {
    try {
      time_scaled(base, bad);
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "speed");
    }
  }
  // The product of the speeds stays in (0, kMaxTaskSpeed].
  EXPECT_THROW(time_scaled(time_scaled(base, 10.0), 11.0), InputError);
  // A speed that leaves less than TaskBounds::min_duration is refused.
  SpiralSpec short_spiral;
  short_spiral.duration = 0.05;
  TaskSpec quick;
  quick.path = make_spiral_trajectory(short_spiral);
  quick.phases.resize(1);
  EXPECT_NO_THROW(time_scaled(quick, 50.0));
  EXPECT_THROW(time_scaled(quick, 51.0), InputError);
}

}  // namespace hmpc
