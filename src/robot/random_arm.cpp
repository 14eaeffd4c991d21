#include "hmpc/robot/random_arm.hpp"

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "hmpc/robot/kinematics.hpp"

namespace hmpc {

namespace {

// Twists that keep module axes on the lab's 90-degree grid (the module
// library's connectors are square): drawn with these weights.
constexpr double kTwists[] = {0.0, 90.0, -90.0, 180.0};
constexpr double kTwistWeights[] = {0.5, 0.2, 0.2, 0.1};

std::vector<Module> draw_chain(std::mt19937_64& rng, const RandomArmOptions& o) {
  std::uniform_int_distribution<int> dof(o.dof_min, o.dof_max);
  std::bernoulli_distribution is_elbow(0.5), passive(o.passive_probability), is_bend(0.25);
  std::discrete_distribution<int> twist(std::begin(kTwistWeights), std::end(kTwistWeights));
  const int n_links = static_cast<int>(std::round((o.link_max - o.link_min) / 0.05)) + 1;
  std::uniform_int_distribution<int> link(0, std::max(0, n_links - 1));
  const int n = dof(rng);
  std::vector<Module> chain;
  for (int i = 0; i < n; ++i) {
    Module m;
    m.type = is_elbow(rng) ? ModuleType::Elbow : ModuleType::Yaw;
    // The first module's twist only turns the whole arm about the base axis.
    m.twist_deg = i == 0 ? 0.0 : kTwists[twist(rng)];
    chain.push_back(m);
    if (i + 1 < n && passive(rng)) {
      Module p;
      if (is_bend(rng)) {
        p.type = ModuleType::Bend;
        p.angle_deg = 45.0;
      } else {
        p.type = ModuleType::Link;
        p.length = o.link_min + 0.05 * link(rng);
      }
      p.twist_deg = kTwists[twist(rng)];
      chain.push_back(p);
    }
  }
  Module ee;
  ee.type = ModuleType::EndEffector;
  ee.length = o.end_effector_length;
  chain.push_back(ee);
  return chain;
}

void validate(const RandomArmOptions& o) {
  if (o.dof_min < 1 || o.dof_max < o.dof_min || o.dof_max > 12)
    throw std::invalid_argument("random arm: need 1 <= dof_min <= dof_max <= 12");
  if (!(o.passive_probability >= 0 && o.passive_probability <= 1))
    throw std::invalid_argument("random arm: passive_probability must be in [0, 1]");
  if (!(o.link_min > 0 && o.link_max >= o.link_min && std::isfinite(o.link_max)))
    throw std::invalid_argument("random arm: need 0 < link_min <= link_max");
  if (!(o.home_range > 0 && o.home_range < DefaultLimits::position))
    throw std::invalid_argument("random arm: home_range must be in (0, 2.75)");
  if (o.random_limits &&
      !(o.limit_width_min > 0 && o.limit_width_min <= 2 * DefaultLimits::position))
    throw std::invalid_argument("random arm: limit_width_min must be in (0, 5.5] rad");
  if (o.home_samples < 1 || o.max_attempts < 1 || !(o.min_sigma >= 0))
    throw std::invalid_argument("random arm: home_samples, max_attempts >= 1, min_sigma >= 0");
}

}  // namespace

RandomArm make_random_arm(std::uint64_t seed, std::uint64_t index, const RandomArmOptions& o,
                          const std::string& name) {
  validate(o);
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(index >> 32)};
  std::mt19937_64 rng(seq);
  std::uniform_real_distribution<double> angle(-o.home_range, o.home_range);
  for (int attempt = 1; attempt <= o.max_attempts; ++attempt) {
    const std::vector<Module> chain = draw_chain(rng, o);
    int n = 0;
    for (const auto& m : chain) n += m.is_active() ? 1 : 0;
    std::vector<std::array<double, 2>> limits;
    Vector lo = Vector::Constant(n, -o.home_range), hi = Vector::Constant(n, o.home_range);
    if (o.random_limits) {
      constexpr double P = DefaultLimits::position;
      std::uniform_real_distribution<double> width(o.limit_width_min, 2 * P), unit(0.0, 1.0);
      for (int j = 0; j < n; ++j) {
        const double w = width(rng);
        const double lower = -P + unit(rng) * (2 * P - w);
        limits.push_back({lower, lower + w});
        lo[j] = lower + 0.25 * w;  // homes in the middle half of the range
        hi[j] = lower + 0.75 * w;
      }
    }
    const auto describe = [&](const Vector& home) {
      RobotDescription d = describe_modular_robot(name, chain, home);
      d.limit_position_each = limits;
      return d;
    };
    // Model at the middle of the home box (inside the limits) to search homes on.
    RobotModel probe(describe(0.5 * (lo + hi)));
    KinematicsData kin(probe);
    Vector best = 0.5 * (lo + hi), q(n);
    double best_sigma = -1;
    for (int s = 0; s < o.home_samples; ++s) {
      for (int j = 0; j < n; ++j)
        q[j] = o.random_limits ? lo[j] + (hi[j] - lo[j]) * (0.5 + angle(rng) / (2 * o.home_range))
                               : angle(rng);
      compute_pose_jacobian(probe, kin, q);
      const double sigma = smallest_singular_value(kin.J, 0, 3);
      if (sigma > best_sigma) {
        best_sigma = sigma;
        best = q;
      }
    }
    if (best_sigma / (probe.reach() / 1.3) < o.min_sigma) continue;
    return RandomArm{chain, best, best_sigma, attempt, limits, RobotModel(describe(best))};
  }
  throw std::runtime_error("random arm: no arm with a non-singular home in " +
                           std::to_string(o.max_attempts) + " attempts");
}

namespace {
std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}
}  // namespace

std::string describe_modules(const std::vector<Module>& modules) {
  std::string s;
  for (const auto& m : modules) {
    if (!s.empty()) s += ' ';
    // Appended piecewise: GCC 12 warns (-Wrestrict, a false positive) on
    // "literal" + std::string here.
    switch (m.type) {
      case ModuleType::Yaw:
        s.append("Y");
        break;
      case ModuleType::Elbow:
        s.append("E");
        break;
      case ModuleType::Link:
        s.append("L").append(fmt(m.length));
        break;
      case ModuleType::Bend:
        s.append("B").append(fmt(m.angle_deg));
        break;
      case ModuleType::EndEffector:
        s.append("EE").append(fmt(m.length));
        break;
    }
    if (m.twist_deg != 0) s.append("@").append(fmt(m.twist_deg));
  }
  return s;
}

std::string modules_to_yaml(const std::vector<Module>& modules) {
  std::string s = "[";
  for (size_t i = 0; i < modules.size(); ++i) {
    const Module& m = modules[i];
    if (i) s += ", ";
    s.append("{type: ").append(to_string(m.type));
    if (m.twist_deg != 0) s.append(", twist: ").append(fmt(m.twist_deg));
    if (m.type == ModuleType::Link || m.type == ModuleType::EndEffector)
      s.append(", length: ").append(fmt(m.length));
    if (m.type == ModuleType::Bend) s.append(", angle: ").append(fmt(m.angle_deg));
    s += "}";
  }
  return s + "]";
}

}  // namespace hmpc
