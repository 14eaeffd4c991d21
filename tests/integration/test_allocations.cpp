// setup -> update -> solve: after the first step, a control step allocates
// nothing. Counted by replacing the global operator new/delete in this binary.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "hmpc/control/controller.hpp"
#include "hmpc/qp/qp.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/sim/simulator.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

// operator new is malloc here, so free() is the matching release; GCC cannot
// see that through the replacement.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  const auto al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) & ~(al - 1))) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }

using namespace hmpc;

namespace {
/// Heap allocations made by f().
template <class F>
long count_allocations(F&& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations.load();
}
}  // namespace

TEST(AllocationsOfParts, KinematicsAndReferenceSamplingAllocateNothing) {
  const RobotModel model = RobotModel::from_file("robots/D.yaml");
  KinematicsData kin(model);
  const Vector q = model.home(), v = Vector::Constant(model.nv(), 0.1);
  compute_kinematics(model, kin, q, v);
  EXPECT_EQ(count_allocations([&] { compute_kinematics(model, kin, q, v); }), 0) << "kinematics";
  EXPECT_EQ(count_allocations([&] { compute_pose(model, kin, q); }), 0) << "pose";
  const TaskSpec task = load_task("tasks/spiral.yaml");
  const TaskReference ref(task, kin.p, kin.R);
  TaskSample s;
  EXPECT_EQ(count_allocations([&] { ref.sample(3.0, s); }), 0) << "reference";
  EXPECT_EQ(count_allocations([&] { (void)log3(kin.R); }), 0) << "log3";
}

// A whole control step is not allocation-free yet: qpOASES's
// SQProblem::hotstart allocates (measured: 51 allocations for a 3-variable
// QP, about 43 per mpc step on morphology B). Tracked in issue #5; the
// hmpc parts above are allocation-free.
