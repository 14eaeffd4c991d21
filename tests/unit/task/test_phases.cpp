// Multi-phase tasks: phases chain without a jump in the reference (position,
// velocity, acceleration and orientation continuous across every boundary,
// at rest there), the phase index switches exactly at the window boundary,
// holds dwell at rest, programmatic errors, and sample() does not allocate.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <new>

#include "hmpc/io/task_file.hpp"
#include "hmpc/task/trajectory.hpp"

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

const std::filesystem::path kRoot = HMPC_SOURCE_DIR;

Waypoint pose(double x, double y, double z, double r = 0, double p = 0, double yaw = 0) {
  return {Vector3(x, y, z), rpy_to_matrix(Vector3(r, p, yaw))};
}

// Three phases: a move with rotation and a hold, a pure hold, a two-waypoint
// move with its own (faster) limits.
std::vector<PhaseMotion> three_phases() {
  std::vector<PhaseMotion> ph(3);
  ph[0].name = "a";
  ph[0].waypoints = {pose(0.1, 0.05, -0.1, 0.2, -0.3, 0.4)};
  ph[0].limits = WaypointLimits::from_linear(0.05, 0.05);
  ph[0].hold = 0.3;
  ph[0].gripper_event = "close";
  ph[1].name = "b";
  ph[1].hold = 0.5;
  ph[2].name = "c";
  ph[2].waypoints = {pose(0.1, -0.1, 0.0, 0.2, -0.3, 0.4), pose(0.0, 0.0, 0.0)};
  ph[2].limits = WaypointLimits::from_linear(0.1, 0.2);
  ph[2].priorities.high = {true, true, true, true, true, false};
  ph[2].priorities.low = {};
  ph[2].gripper_event = "open";
  return ph;
}

double rot_dist(const Matrix3& A, const Matrix3& B) {
  const Eigen::AngleAxisd aa(A.transpose() * B);
  return std::abs(aa.angle());
}

// The reference just before and just after t: no jump in p, v, a, R, w, dw.
void expect_continuous_at(const TaskReference& ref, double t, const char* what) {
  SCOPED_TRACE(std::string(what) + " at t = " + std::to_string(t));
  const double eps = 1e-7;
  TaskSample lo, hi;
  ref.sample(t - eps, lo);
  ref.sample(t + eps, hi);
  EXPECT_LT((hi.p - lo.p).norm(), 1e-9);
  EXPECT_LT((hi.v - lo.v).norm(), 1e-6);
  EXPECT_LT((hi.a - lo.a).norm(), 1e-5);
  EXPECT_LT(rot_dist(lo.R, hi.R), 1e-9);
  EXPECT_LT((hi.w - lo.w).norm(), 1e-6);
  EXPECT_LT((hi.dw - lo.dw).norm(), 1e-5);
  // Boundaries are rest points of the rest-to-rest segments.
  EXPECT_LT(hi.v.norm() + lo.v.norm() + hi.w.norm() + lo.w.norm(), 1e-6);
}

TEST(Phases, WindowsChainAndTheReferenceHasNoJump) {
  const TaskSpec spec = make_phased_task("t", three_phases());
  ASSERT_EQ(spec.phases.size(), 3u);
  const TaskReference ref(spec, Vector3(0.4, 0.1, 0.3), rpy_to_matrix(Vector3(3.1, 0.05, 1.0)));
  for (std::size_t i = 0; i < 3; ++i) {
    const TaskPhase& ph = spec.phases[i];
    EXPECT_EQ(ph.t_begin, i == 0 ? 0.0 : spec.phases[i - 1].t_end);
    EXPECT_LE(ph.t_motion_end, ph.t_end);
    if (i > 0) expect_continuous_at(ref, ph.t_begin, "phase boundary");
    if (ph.t_motion_end > ph.t_begin && ph.t_motion_end < ph.t_end)
      expect_continuous_at(ref, ph.t_motion_end, "start of hold");
    // The phase index switches exactly at t_begin.
    TaskSample s;
    ref.sample(ph.t_begin + 1e-9, s);
    EXPECT_EQ(s.phase, static_cast<int>(i));
    if (i > 0) {
      ref.sample(ph.t_begin - 1e-9, s);
      EXPECT_EQ(s.phase, static_cast<int>(i) - 1);
    }
  }
  EXPECT_NEAR(spec.phases[0].t_end - spec.phases[0].t_motion_end, 0.3, 1e-12);
  EXPECT_NEAR(spec.phases[1].t_end - spec.phases[1].t_begin, 0.5, 1e-12);
  EXPECT_EQ(spec.phases[0].gripper_event, "close");
  EXPECT_EQ(spec.phases[2].gripper_event, "open");
  EXPECT_EQ(spec.phases[2].priorities.high, (DirectionMask{true, true, true, true, true, false}));
}

TEST(Phases, HoldsAtRestAndEachPhaseStartsWhereTheLastEnded) {
  const TaskSpec spec = make_phased_task("t", three_phases());
  const auto tr = std::dynamic_pointer_cast<const PhasedTrajectory>(spec.path);
  ASSERT_TRUE(tr);
  TaskSample s;
  // During a's hold and all of b: a's end pose, at rest.
  for (double t : {spec.phases[0].t_motion_end + 0.01, spec.phases[1].t_begin + 0.25}) {
    tr->sample(t, s);
    EXPECT_LT((s.p - Vector3(0.1, 0.05, -0.1)).norm(), 1e-12) << t;
    EXPECT_LT(rot_dist(s.R, rpy_to_matrix(Vector3(0.2, -0.3, 0.4))), 1e-9) << t;
    EXPECT_EQ(s.v.norm() + s.a.norm() + s.w.norm() + s.dw.norm(), 0.0) << t;
  }
  EXPECT_LT((tr->phase_start(2).p - Vector3(0.1, 0.05, -0.1)).norm(), 1e-15);
  // After the end: c's end pose.
  tr->sample(spec.duration() + 5, s);
  EXPECT_LT(s.p.norm(), 1e-12);
  EXPECT_LT(rot_dist(s.R, Matrix3::Identity()), 1e-9);
  EXPECT_EQ(s.phase, 2);
  // Phase c is timed by its own limits: |v| reaches but does not exceed 0.1 m/s.
  double vmax = 0;
  for (int j = 0; j <= 4000; ++j) {
    const double t =
        spec.phases[2].t_begin + (spec.phases[2].t_end - spec.phases[2].t_begin) * j / 4000.0;
    tr->sample(t, s);
    vmax = std::max(vmax, s.v.norm());
  }
  EXPECT_LE(vmax, 0.1 + 1e-12);
  EXPECT_GT(vmax, 0.099);
}

TEST(Phases, ShippedPickPlaceReferencesAreContinuous) {
  for (const char* f : {"tasks/pick_place_top.yaml", "tasks/pick_place_side.yaml"}) {
    SCOPED_TRACE(f);
    const TaskSpec spec = load_task(kRoot / f);
    const TaskReference ref(spec, Vector3(0.3, 0.2, 0.4), rpy_to_matrix(Vector3(3.14, 0, 0.7)));
    for (std::size_t i = 1; i < spec.phases.size(); ++i)
      expect_continuous_at(ref, spec.phases[i].t_begin, spec.phases[i].name.c_str());
    // Dense scan: consecutive samples 1 ms apart never differ by more than
    // the speed limit allows (no jump anywhere, not only at boundaries).
    TaskSample a, b;
    ref.sample(0, a);
    for (int k = 1; k <= static_cast<int>(spec.duration() * 1000); ++k) {
      ref.sample(k * 1e-3, b);
      ASSERT_LT((b.p - a.p).norm(), 0.05 * 1e-3 + 1e-9) << k;
      ASSERT_LT(rot_dist(a.R, b.R), 0.3 * 1e-3 + 1e-9) << k;
      a = b;
    }
  }
}

TEST(Phases, RejectsBadProgrammaticInput) {
  auto ph = three_phases();
  EXPECT_THROW(make_phased_task("t", {}), InputError);
  ph[1].hold = 0;  // no motion, no hold
  try {
    make_phased_task("t", ph);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "phases[1]");
  }
  ph = three_phases();
  ph[2].name = "a";
  try {
    make_phased_task("t", ph);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "phases[2].name");
  }
  ph = three_phases();
  ph[0].gripper_event = "grab";
  EXPECT_THROW(make_phased_task("t", ph), InputError);
  ph = three_phases();
  ph[2].waypoints[0] = pose(0.1, 0.05, -0.1, 0.2, -0.3, 0.4);  // = the phase's start
  try {
    make_phased_task("t", ph);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "phases[2].waypoints[0]");
    EXPECT_NE(std::string(e.what()).find("phase's start"), std::string::npos) << e.what();
  }
  ph = three_phases();
  ph[2].limits.max_velocity = -1;
  try {
    make_phased_task("t", ph);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "phases[2].max_velocity");
  }
  ph = three_phases();
  ph[0].hold = std::nan("");
  EXPECT_THROW(make_phased_task("t", ph), InputError);
}

TEST(Phases, SampleDoesNotAllocate) {
  const TaskSpec spec = make_phased_task("t", three_phases());
  const TaskReference ref(spec, Vector3(1, 2, 3), Matrix3::Identity());
  TaskSample s;
  double sink = 0;
  const long before = g_allocations.load();
  for (int j = -10; j <= 1010; ++j) {
    ref.sample(spec.duration() * j / 1000, s);
    sink += s.p.sum() + s.phase;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace hmpc
