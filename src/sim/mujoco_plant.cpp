// MujocoPlant: the robot's URDF in MuJoCo, driven by the 1 kHz joint layer
// (plant.hpp). MuJoCo stays in this file.
#include <console_bridge/console.h>
#include <mujoco/mujoco.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <stdexcept>

#include "hmpc/log.hpp"
#include "hmpc/robot/dynamics.hpp"
#include "hmpc/sim/plant.hpp"

namespace hmpc {
namespace {

// Friction compensation: tanh(v / kFrictionVelocity) stands in for sign(v).
constexpr double kFrictionVelocity = 0.01;  // rad/s
// Payload: a solid sphere of this radius, m.
constexpr double kPayloadRadius = 0.05;

[[noreturn]] void fail(const std::string& field, const std::string& message) {
  throw std::invalid_argument(field + ": " + message);
}

/// MuJoCo's multi-line messages on one line: each line trimmed, joined by
/// "; " (InputError escapes what control bytes remain).
std::string flatten(const std::string& text) {
  std::string out, line;
  const auto flush = [&] {
    const auto b = line.find_first_not_of(" \t\r");
    const auto e = line.find_last_not_of(" \t\r");
    if (b != std::string::npos) {
      if (!out.empty()) out += "; ";
      out += line.substr(b, e - b + 1);
    }
    line.clear();
  };
  for (const char c : text) {
    if (c == '\n')
      flush();
    else
      line += c;
  }
  flush();
  return out;
}

/// A refusal of the robot itself (its URDF, its ee frame, its effort
/// limits): an InputError naming the robot file, the field and its line.
[[noreturn]] void robot_fail(const RobotModel& model, const std::string& field,
                             const std::string& message) {
  const RobotDescription& d = model.description();
  const int line = field == "ee_frame"              ? d.ee_frame_line
                   : field.rfind("limits.", 0) == 0 ? d.limit_lines[3]
                                                    : d.urdf_line;
  throw InputError(d.source.string(), field, flatten(message), line);
}

/// The bodies the plant simulates (RobotModel::moving_bodies) within
/// PhysicsBounds, before MuJoCo sees them: a moving body without mass (no
/// <inertial>, or one urdfdom could not read) or with an absurd one is
/// refused with its link and joint named, not left to MuJoCo's compiler or
/// to a simulation that diverges at its first tick.
void check_bodies(const RobotModel& model) {
  const std::vector<BodyInertia> bodies = model.moving_bodies();
  for (std::size_t j = 0; j < bodies.size(); ++j) {
    const BodyInertia& b = bodies[j];
    const std::string who = "link '" + b.link + "' (moved by joint '" + model.joint_names()[j] +
                            "', with the links fixed to it)";
    using B = PhysicsBounds;
    if (!(b.mass >= B::min_mass && b.mass <= B::max_mass))
      robot_fail(model, "urdf",
                 who + " has a mass of " + number_text(b.mass) + " kg" +
                     (b.mass > 0 ? std::string()
                                 : std::string(" (a link without <inertial>, or with one whose "
                                               "values cannot be read, has none)")) +
                     "; the physics plant needs each moving body's mass in [" +
                     number_text(B::min_mass) + ", " + number_text(B::max_mass) + "] kg");
    if (!(b.inertia.allFinite() && b.inertia.cwiseAbs().maxCoeff() <= B::max_inertia))
      robot_fail(model, "urdf",
                 who + " has an inertia entry outside [-" + number_text(B::max_inertia) + ", " +
                     number_text(B::max_inertia) + "] kg m^2 (or not finite)");
    if (!(b.com.allFinite() && b.com.norm() <= RobotBounds::max_segment_length))
      robot_fail(model, "urdf",
                 who + " has its centre of mass more than " +
                     number_text(RobotBounds::max_segment_length) + " m from its joint");
  }
}

struct SpecDeleter {
  void operator()(mjSpec* s) const { mj_deleteSpec(s); }
};
struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

// Deletes every element of `type` from the spec.
void delete_all(mjSpec* spec, mjtObj type) {
  while (mjsElement* e = mjs_firstElement(spec, type)) mjs_delete(spec, e);
}

std::string name_of(mjsElement* e) { return mjs_getString(mjs_getName(e)); }

// The URDF link whose frame is `frame`: the link itself, or the child link of
// a URDF joint of that name (a joint's frame is its child link's frame).
/// MuJoCo's warnings (a URDF quirk, an unstable simulation) go to hmpc's log
/// instead of MuJoCo's default, a MUJOCO_LOG.TXT in the working directory;
/// an application's own handler, when it set one, is kept.
void log_mujoco_warning(const char* msg) {
  log_message(LogLevel::Warning, std::string("MuJoCo: ") + msg);
}
void route_mujoco_warnings() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (mju_user_warning == nullptr) mju_user_warning = log_mujoco_warning;
  });
}

std::string ee_link_name(const RobotModel& model) {
  const std::string& frame = model.description().ee_frame;
  std::shared_ptr<urdf::ModelInterface> tree;
  {
    // The robot loader has reported urdfdom's messages on this URDF once;
    // a second parse says nothing (console_bridge would print them raw).
    console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
    console_bridge::noOutputHandler();
    tree = urdf::parseURDF(model.description().urdf_xml);
    console_bridge::useOutputHandler(previous);
  }
  if (!tree) robot_fail(model, "urdf", "malformed URDF");
  if (tree->getLink(frame)) return frame;
  if (const auto joint = tree->getJoint(frame)) return joint->child_link_name;
  robot_fail(model, "ee_frame", "'" + frame + "' is neither a link nor a joint of the URDF");
}

}  // namespace

const char* to_string(ServoProfile p) {
  switch (p) {
    case ServoProfile::Ideal:
      return "ideal";
    case ServoProfile::Module:
      return "module";
  }
  return "?";
}

ServoProfile servo_profile_from_string(const std::string& s) {
  if (s == "ideal") return ServoProfile::Ideal;
  if (s == "module") return ServoProfile::Module;
  throw std::invalid_argument("servo: unknown servo profile '" + s + "'; expected ideal or module");
}

const char* servo_name(PlantKind plant, const ServoSettings& servo) {
  return plant == PlantKind::Kinematic ? "none" : to_string(servo.profile);
}

void ModuleServoSettings::validate() const {
  if (!(std::isfinite(kp) && kp > 0))
    fail("module.kp", "must be finite and > 0 N m/rad, got " + number_text(kp));
  if (!(std::isfinite(kd) && kd > 0))
    fail("module.kd", "must be finite and > 0 N m s/rad, got " + number_text(kd));
  if (!(std::isfinite(rated_effort) && rated_effort > 0))
    fail("module.rated_effort", "must be finite and > 0 N m, got " + number_text(rated_effort));
  if (!(encoder_bits >= 8 && encoder_bits <= 32))
    fail("module.encoder_bits", "must be in [8, 32], got " + std::to_string(encoder_bits));
  if (!(std::isfinite(velocity_filter) && velocity_filter > 0))
    fail("module.velocity_filter",
         "must be finite and > 0 Hz, got " + number_text(velocity_filter));
  if (comm_delay_ticks < 1)
    fail("module.comm_delay_ticks",
         "the bus delay must be at least one servo tick, got " + std::to_string(comm_delay_ticks));
}

void ServoSettings::validate() const {
  if (!(profile == ServoProfile::Ideal || profile == ServoProfile::Module))
    fail("profile", "must be ideal or module");
  if (!(std::isfinite(rate) && rate >= 100 && rate <= 20000))
    fail("rate", "servo rate must be in [100, 20000] Hz, got " + number_text(rate));
  if (!(std::isfinite(bandwidth) && bandwidth > 0 && bandwidth / rate <= 0.2))
    fail("bandwidth", "must be > 0 and <= 0.2 * rate rad/s, got " + number_text(bandwidth));
  if (!(std::isfinite(damping_ratio) && damping_ratio > 0 && damping_ratio <= 2))
    fail("damping_ratio", "must be in (0, 2], got " + number_text(damping_ratio));
  if (!(std::isfinite(joint_damping) && joint_damping >= 0))
    fail("joint_damping", "must be finite and >= 0, got " + number_text(joint_damping));
  if (!(std::isfinite(armature) && armature >= 0))
    fail("armature", "must be finite and >= 0, got " + number_text(armature));
  if (!(std::isfinite(joint_friction) && joint_friction >= 0))
    fail("joint_friction", "must be finite and >= 0, got " + number_text(joint_friction));
  module.validate();
  if (!(module.velocity_filter <= rate / 2))
    fail("module.velocity_filter", "must be <= rate / 2 = " + number_text(rate / 2) + " Hz, got " +
                                       number_text(module.velocity_filter));
}

struct MujocoPlant::Impl {
  PlantOptions options;
  ServoSettings servo;
  RobotModel nominal;  // the controller's model: the feed-forward's
  DynamicsData dyn;
  std::unique_ptr<mjModel, ModelDeleter> m;
  std::unique_ptr<mjData, DataDeleter> d;
  std::unique_ptr<mjData, DataDeleter> scratch;  // ee_pose()'s kinematics
  int ee_site_id = -1;
  std::vector<int> qpos_adr, dof_adr;  // hmpc joint j -> MuJoCo addresses
  std::vector<double> factors;
  std::vector<std::string> factor_bodies;
  double mass = 0;  // kg, every body of the spec (bodies welded to the world included)

  int nv = 0, ticks = 0;  // servo ticks per control period
  double dt = 0, h = 0, t = 0;
  Vector q, v, mq, mv, pending, applied, qr, vr;  // true, measured, delay, reference
  Vector qs, vs, tau, limit, kp, kd;              // per-tick scratch, gains
  // Ideal profile: the Cholesky factor of M + armature and its inverse at
  // the reference (effective_inertia()), sized at setup.
  Matrix inertia_inv;
  Eigen::LLT<Matrix> inertia_llt;
  // Module profile: the encoder's position and the estimated velocity (the
  // servo's, refreshed each tick), the last tick's encoder position, and the
  // bus: references (position, velocity, feed-forward) due over the last n
  // ticks, column (tick mod n).
  bool module = false;
  int delay_ticks = 0;  // n
  long tick = 0;        // servo ticks since reset
  double resolution = 0, alpha = 0;
  Vector q_enc, v_est, q_enc_last;
  Matrix bus_q, bus_v, bus_tau;
  double ratio = 0, demanded = 0;
  long clamps = 0, saturated = 0;
  double stated_q = 0, stated_v = 0;  // stated tracking-error bounds (plant.hpp)
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};

  Impl(const RobotModel& model, double dt_, const PlantOptions& o, const ServoSettings& s)
      : options(o), servo(s), nominal(model), dyn(model) {
    o.validate();
    s.validate();
    if (!(std::isfinite(dt_) && dt_ > 0 && dt_ <= 1e3))
      fail("dt", "must be finite, > 0 and <= 1000 s");
    const double n = dt_ * s.rate;
    if (std::abs(n - std::round(n)) > 1e-9 * std::max(1.0, n) || std::round(n) < 1)
      fail("dt", "the control period " + number_text(dt_) +
                     " s must be a whole number of servo periods 1/" + number_text(s.rate) + " s");
    ticks = static_cast<int>(std::round(n));
    dt = dt_;
    h = 1.0 / s.rate;
    nv = model.nv();
    module = s.profile == ServoProfile::Module;
    if (module && s.module.comm_delay_ticks > ticks)
      fail("module.comm_delay_ticks", "the bus delay of " +
                                          std::to_string(s.module.comm_delay_ticks) +
                                          " servo ticks must be at most the " +
                                          std::to_string(ticks) + " ticks of a control period");
    build(model);
    size_and_gains(model);
    reset(model.home(), Vector::Zero(nv));
  }

  /// Every body's inertia made positive definite for MuJoCo: eigenvalues
  /// below 1e-6 of the largest (at least 1e-9 kg m^2) are raised to it, axes
  /// kept, and the body named in a warning.
  static void raise_small_inertias(mjSpec* sp) {
    for (mjsElement* e = mjs_firstElement(sp, mjOBJ_BODY); e; e = mjs_nextElement(sp, e)) {
      mjsBody* b = mjs_asBody(e);
      if (std::isnan(b->fullinertia[0])) {  // diagonal: principal moments
        const double top = std::max({b->inertia[0], b->inertia[1], b->inertia[2]});
        const double floor = std::max(1e-9, 1e-6 * top);
        if (b->mass > 0 && std::min({b->inertia[0], b->inertia[1], b->inertia[2]}) < floor) {
          for (double& x : b->inertia) x = std::max(x, floor);
          log_message(LogLevel::Warning, "MuJoCo plant: body '" + name_of(e) +
                                             "' has a principal inertia below " +
                                             number_text(floor) + " kg m^2; raised to it");
        }
        continue;
      }
      const double* f = b->fullinertia;  // ixx iyy izz ixy ixz iyz
      Eigen::Matrix3d I;
      I << f[0], f[3], f[4], f[3], f[1], f[5], f[4], f[5], f[2];
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
      const double floor = std::max(1e-9, 1e-6 * eig.eigenvalues().maxCoeff());
      if (!(b->mass > 0) || eig.eigenvalues().minCoeff() >= floor) continue;
      const Eigen::Matrix3d R = eig.eigenvectors();
      const Eigen::Matrix3d J = R * eig.eigenvalues().cwiseMax(floor).asDiagonal() * R.transpose();
      b->fullinertia[0] = J(0, 0), b->fullinertia[1] = J(1, 1), b->fullinertia[2] = J(2, 2);
      b->fullinertia[3] = J(0, 1), b->fullinertia[4] = J(0, 2), b->fullinertia[5] = J(1, 2);
      log_message(LogLevel::Warning, "MuJoCo plant: body '" + name_of(e) +
                                         "' has an inertia that is not positive definite in the "
                                         "URDF; its eigenvalues are raised to " +
                                         number_text(floor) + " kg m^2");
    }
  }

  void build(const RobotModel& model) {
    route_mujoco_warnings();
    check_bodies(model);
    const RobotDescription& desc = model.description();
    char err[1024] = "";
    std::unique_ptr<mjSpec, SpecDeleter> spec(
        mj_parseXMLString(desc.urdf_xml.c_str(), nullptr, err, sizeof err));
    if (!spec) robot_fail(model, "urdf", std::string("MuJoCo cannot parse the URDF: ") + err);
    mjSpec* sp = spec.get();
    // Kinematics and inertia only: geometry (and its package:// meshes) goes;
    // bodies without a joint are fused into their parent (fewer bodies per
    // step), the ee frame survives as a site.
    sp->compiler.fusestatic = 1;
    sp->compiler.discardvisual = 1;
    delete_all(sp, mjOBJ_GEOM);
    delete_all(sp, mjOBJ_MESH);
    delete_all(sp, mjOBJ_EQUALITY);  // mimic joints of locked fingers
    sp->option.timestep = h;
    sp->option.gravity[0] = 0, sp->option.gravity[1] = 0, sp->option.gravity[2] = -9.81;
    sp->option.disableflags |= mjDSBL_CONTACT | mjDSBL_AUTORESET;

    // Joints: the controlled chain keeps its joints (no range stops, the
    // documented damping and friction); every other one is welded at 0.
    const std::set<std::string> chain(model.joint_names().begin(), model.joint_names().end());
    std::vector<mjsElement*> off_chain;
    for (mjsElement* e = mjs_firstElement(sp, mjOBJ_JOINT); e; e = mjs_nextElement(sp, e)) {
      if (chain.count(name_of(e)) == 0) {
        off_chain.push_back(e);
        continue;
      }
      mjsJoint* j = mjs_asJoint(e);
      j->limited = mjLIMITED_FALSE;
      j->actfrclimited = mjLIMITED_FALSE;
      for (double& c : j->damping) c = 0.0;
      j->damping[0] = servo.joint_damping;
      j->frictionloss = servo.joint_friction;
      j->armature = servo.armature;
    }
    // A joint the model locks away from 0 (lower == upper in the URDF) is
    // welded there: its body's frame turns (or slides) by that value about
    // the joint's axis before the joint goes.
    std::map<std::string, double> locked_at;
    for (std::size_t i = 0; i < model.locked_joints().size(); ++i)
      locked_at[model.locked_joints()[i]] = model.locked_positions()[i];
    for (mjsElement* e : off_chain) {
      const auto it = locked_at.find(name_of(e));
      if (it != locked_at.end() && it->second != 0.0) weld_at(mjs_asJoint(e), it->second);
      mjs_delete(sp, e);
    }

    // A URDF inertia that is not positive definite (TIAGo's antenna links)
    // MuJoCo refuses: raise_small_inertias.
    sp->compiler.balanceinertia = 1;
    raise_small_inertias(sp);

    // Model error: one factor per body with mass, on its own seeded stream.
    std::seed_seq seeds{static_cast<unsigned long long>(options.seed), 0x6d6fULL};
    std::mt19937_64 gen(seeds);
    std::uniform_real_distribution<double> uni(1.0 - options.model_error,
                                               1.0 + options.model_error);
    for (mjsElement* e = mjs_firstElement(sp, mjOBJ_BODY); e; e = mjs_nextElement(sp, e)) {
      mjsBody* b = mjs_asBody(e);
      if (!(b->mass > 0)) continue;
      const double f = options.model_error > 0 ? uni(gen) : 1.0;
      b->mass *= f;
      for (double& x : b->inertia) x *= f;
      if (!std::isnan(b->fullinertia[0]))
        for (double& x : b->fullinertia) x *= f;
      factors.push_back(f);
      factor_bodies.push_back(name_of(e));
    }

    const std::string ee = ee_link_name(model);
    mjsBody* ee_b = mjs_findBody(sp, ee.c_str());
    if (!ee_b)
      robot_fail(model, "ee_frame", "no MuJoCo body '" + ee + "' after importing the URDF");
    mjsSite* ee_site = mjs_addSite(ee_b, nullptr);
    mjs_setName(ee_site->element, "hmpc_ee");
    if (options.payload > 0) {
      mjsBody* p = mjs_addBody(ee_b, nullptr);
      mjs_setName(p->element, "hmpc_payload");
      p->mass = options.payload;
      const double i = 0.4 * options.payload * kPayloadRadius * kPayloadRadius;
      p->inertia[0] = p->inertia[1] = p->inertia[2] = i;
      p->fullinertia[0] = std::numeric_limits<double>::quiet_NaN();
      p->explicitinertial = 1;
    }

    for (mjsElement* e = mjs_firstElement(sp, mjOBJ_BODY); e; e = mjs_nextElement(sp, e))
      mass += mjs_asBody(e)->mass;

    m.reset(mj_compile(sp, nullptr));
    if (!m)
      robot_fail(model, "urdf", std::string("MuJoCo cannot compile the URDF: ") + mjs_getError(sp));
    d.reset(mj_makeData(m.get()));
    scratch.reset(mj_makeData(m.get()));
    if (!d || !scratch) fail("urdf", "MuJoCo could not allocate its data");
    ee_site_id = mj_name2id(m.get(), mjOBJ_SITE, "hmpc_ee");
    if (m->nv != nv || m->nq != nv)
      fail("urdf", "MuJoCo model has nq = " + std::to_string(m->nq) + ", nv = " +
                       std::to_string(m->nv) + "; the controller's has " + std::to_string(nv));
    for (const std::string& name : model.joint_names()) {
      const int j = mj_name2id(m.get(), mjOBJ_JOINT, name.c_str());
      if (j < 0) fail("urdf", "joint '" + name + "' missing from the MuJoCo model");
      qpos_adr.push_back(m->jnt_qposadr[j]);
      dof_adr.push_back(m->jnt_dofadr[j]);
    }
  }

  /// Move joint j's body to where the joint at `value` (rad or m, relative
  /// to the URDF's zero) would put it.
  void weld_at(mjsJoint* j, double value) {
    mjsBody* b = mjs_getParent(j->element);
    if (!b) fail("urdf", "joint '" + name_of(j->element) + "' has no body in the MuJoCo model");
    Eigen::Quaterniond qb(b->quat[0], b->quat[1], b->quat[2], b->quat[3]);
    qb.normalize();
    const Eigen::Vector3d axis = Eigen::Vector3d(j->axis[0], j->axis[1], j->axis[2]).normalized();
    const Eigen::Vector3d anchor(j->pos[0], j->pos[1], j->pos[2]);
    Eigen::Vector3d dp = Eigen::Vector3d::Zero();
    if (j->type == mjJNT_HINGE) {
      const Eigen::AngleAxisd turn(value, axis);
      dp = qb * (anchor - turn * anchor);
      qb = qb * Eigen::Quaterniond(turn);
    } else if (j->type == mjJNT_SLIDE) {
      dp = qb * (value * axis);
    } else {
      fail("urdf", "joint '" + name_of(j->element) + "' is locked but neither hinge nor slide");
    }
    for (int r = 0; r < 3; ++r) b->pos[r] += dp[r];
    b->quat[0] = qb.w(), b->quat[1] = qb.x(), b->quat[2] = qb.y(), b->quat[3] = qb.z();
  }

  void size_and_gains(const RobotModel& model) {
    for (Vector* x : {&q, &v, &mq, &mv, &pending, &applied, &qr, &vr, &qs, &vs, &tau, &q_enc,
                      &v_est, &q_enc_last})
      *x = Vector::Zero(nv);
    limit = effort_limits(model);
    for (int j = 0; j < nv; ++j)
      if (!(std::isfinite(limit[j]) && limit[j] > 0))
        robot_fail(model, "limits.effort",
                   "joint '" + model.joint_names()[static_cast<std::size_t>(j)] +
                       "' has no positive effort limit in the URDF; give limits.effort");
    // The nominal inertia at home: the module's stated error reads its
    // diagonal; the ideal servo's gains are its effective inertia, at home
    // here (kp(), kd() before the first period, the stated bounds), at the
    // reference every period after.
    const Matrix& M = mass_matrix(model, dyn, model.home());
    kp.setZero(nv), kd.setZero(nv);
    if (module) {
      module_gains(model, M);
      return;
    }
    inertia_inv.setZero(nv, nv);
    inertia_llt = Eigen::LLT<Matrix>(nv);
    if (!effective_inertia(model.home()))
      robot_fail(model, "home",
                 "the joint-space inertia plus the servo's armature (" +
                     number_text(servo.armature) +
                     " kg m^2) is not positive definite at home: give every moving link a "
                     "mass and inertia, or an armature > 0");
    // Every mode lambda of M^-1 diag(I) is in (0, nv]; semi-implicit Euler
    // keeps e'' + 2 zeta w lambda e' + w^2 lambda e = 0 stable while h w
    // lambda (2 zeta + h w / 2) < 2.
    const double wh = servo.bandwidth / servo.rate;
    if (nv * wh * (servo.damping_ratio + wh / 4.0) >= 1.0)
      log_message(LogLevel::Warning,
                  "MuJoCo plant: the ideal servo's stability is not guaranteed on " +
                      std::to_string(nv) + " joints at bandwidth " + number_text(servo.bandwidth) +
                      " rad/s, damping ratio " + number_text(servo.damping_ratio) + " and rate " +
                      number_text(servo.rate) +
                      " Hz (it needs nv w h (zeta + w h / 4) < 1); lower the bandwidth");
    const double w = servo.bandwidth;
    for (int j = 0; j < nv; ++j) {
      const double inertia = 1.0 / inertia_inv(j, j);
      const double d_unforeseen =
          servo.joint_friction +
          (servo.friction_compensation ? 0.0 : servo.joint_damping * model.limits().v_max[j]);
      const double wt = w * dt, decay = std::exp(-wt);
      stated_v = std::max(stated_v, d_unforeseen / inertia * dt * decay);
      stated_q = std::max(stated_q, d_unforeseen / (inertia * w * w) * (1.0 - (1.0 + wt) * decay));
    }
  }

  /// The ideal servo's gains at configuration q (size nv, rad): Kp_j = I_j
  /// w^2, Kd_j = 2 zeta I_j w with I_j = 1 / ((M(q) + armature)^-1)_jj, the
  /// inertia joint j moves with when the others are free (M the nominal
  /// model's). h M^-1 Kd then has its eigenvalues in (0, 2 zeta w h nv]
  /// whatever the arm (M^-1 diag(I) is similar to a positive definite matrix
  /// with a unit diagonal). Into inertia_inv, kp and kd; no allocation.
  /// false, the gains kept as they were, where M + armature is not
  /// positive definite or not finite (a diagonal of its inverse not > 0).
  bool effective_inertia(const Eigen::Ref<const Vector>& at) noexcept {
    inertia_llt.compute(mass_matrix(nominal, dyn, at) + servo.armature * Matrix::Identity(nv, nv));
    if (inertia_llt.info() != Eigen::Success) return false;
    inertia_inv.setIdentity();
    inertia_llt.solveInPlace(inertia_inv);
    if (!(inertia_inv.diagonal().array() > 0.0).all()) return false;
    const double w = servo.bandwidth, z = servo.damping_ratio;
    for (int j = 0; j < nv; ++j) {
      const double inertia = 1.0 / inertia_inv(j, j);
      kp[j] = inertia * w * w;
      kd[j] = 2.0 * z * inertia * w;
    }
    return true;
  }

  /// The module's gains per joint (scaled by its effort limit), the encoder,
  /// the estimator, the bus, and the stated tracking error (plant.hpp,
  /// docs/plant.md "The module servo"): from the settings, the robot's
  /// limits, its nominal inertia and the drive's rotor inertia alone.
  void module_gains(const RobotModel& model, const Matrix& M) {
    const ModuleServoSettings& ms = servo.module;
    delay_ticks = ms.comm_delay_ticks;
    resolution = 2.0 * M_PI / std::ldexp(1.0, ms.encoder_bits);
    alpha = 1.0 - std::exp(-2.0 * M_PI * ms.velocity_filter * h);
    bus_q = Matrix::Zero(nv, delay_ticks);
    bus_v = Matrix::Zero(nv, delay_ticks);
    bus_tau = Matrix::Zero(nv, delay_ticks);
    const double n_h = delay_ticks * h;
    // The estimate's lag behind the true velocity, s: the difference
    // quotient's half tick, the low-pass's (1 - alpha) / alpha ticks, and the
    // sample's age of n ticks.
    const double lag = h * (0.5 + (1.0 - alpha) / alpha) + n_h;
    for (int j = 0; j < nv; ++j) {
      const double scale = limit[j] / ms.rated_effort;
      kp[j] = ms.kp * scale;
      kd[j] = ms.kd * scale;
      const double v_max = model.limits().v_max[j], a_max = model.limits().a_max[j];
      // Unforeseen torque: the module compensates neither friction nor
      // damping. Its response after one period, e'' = (d - kp e - kd e') / I
      // from rest (semi-implicit Euler in 1000 steps: a setup computation).
      const double unforeseen = servo.joint_friction + servo.joint_damping * v_max;
      const double inertia = M(j, j) + servo.armature;
      double e = 0, ev = 0;
      const int sub = 1000;
      const double ds = dt / sub;
      for (int i = 0; i < sub; ++i) {
        ev += ds * (unforeseen - kp[j] * e - kd[j] * ev) / inertia;
        e += ds * ev;
      }
      // Plus the measurement: half a count and the sample's age (position),
      // the estimate's quantisation (at most alpha counts per tick) and lag
      // (velocity, and over the period the position); plus the bus: the
      // first n ticks of a period follow the previous command (|a - a_prev|
      // <= 2 a_max).
      const double estimate_v = alpha * resolution / h + a_max * lag;
      const double err_v = std::abs(ev) + estimate_v + 2.0 * a_max * n_h;
      const double err_q =
          std::abs(e) + 0.5 * resolution + v_max * n_h + estimate_v * dt + 2.0 * a_max * n_h * dt;
      stated_v = std::max(stated_v, err_v);
      stated_q = std::max(stated_q, err_q);
    }
  }

  void reset(const Vector& q0, const Vector& v0) {
    if (q0.size() != nv || v0.size() != nv)
      fail("reset", "q0 and v0 must have size nv = " + std::to_string(nv));
    if (!q0.allFinite() || !v0.allFinite()) fail("reset", "q0 and v0 must be finite");
    mj_resetData(m.get(), d.get());
    for (int j = 0; j < nv; ++j) {
      d->qpos[qpos_adr[j]] = q0[j];
      d->qvel[dof_adr[j]] = v0[j];
    }
    mj_forward(m.get(), d.get());
    q = q0, v = v0, qr = q0, vr = v0;
    if (!module) effective_inertia(qr);  // kp(), kd() at q0 until the first period
    pending.setZero(), applied.setZero(), tau.setZero();
    t = 0, ratio = 0, demanded = 0, clamps = 0, saturated = 0;
    rng.seed(options.seed);
    normal.reset();
    if (module) {
      // The encoder reads q0; the estimator starts at v0, as if the last
      // tick's sample had been at q0 - v0 h; the bus holds the reference at
      // rest there with its feed-forward.
      tick = 0;
      for (int j = 0; j < nv; ++j) {
        q_enc[j] = quantise(q0[j]);
        q_enc_last[j] = quantise(q0[j] - v0[j] * h);
      }
      v_est = v0;
      const Vector& ff = inverse_dynamics(nominal, dyn, q0, v0, applied);
      for (int c = 0; c < delay_ticks; ++c)
        bus_q.col(c) = q0, bus_v.col(c) = v0, bus_tau.col(c) = ff;
      mq = q_enc;
      mv = v_est;
    } else {
      mq = q;
      mv = v;
    }
    add_noise();
  }

  double quantise(double x) const { return std::round(x / resolution) * resolution; }

  /// Clamps joint j's torque u at its limit, counts the clamp, records the
  /// torque ratios, applies it for the next physics step.
  void apply_torque(int j, double u, bool& clamped) noexcept {
    const double r = std::abs(u) / limit[j];
    demanded = std::max(demanded, r);
    if (r > 1.0) {
      u = std::copysign(limit[j], u);
      ++clamps;
      clamped = true;
    }
    ratio = std::max(ratio, std::min(r, 1.0));
    tau[j] = u;
    d->qfrc_applied[dof_adr[j]] = u;
  }

  /// The noise of PlantOptions on the measurement in mq, mv.
  void add_noise() {
    if (options.position_noise > 0)
      for (int j = 0; j < nv; ++j) mq[j] += options.position_noise * normal(rng);
    if (options.velocity_noise > 0)
      for (int j = 0; j < nv; ++j) mv[j] += options.velocity_noise * normal(rng);
  }

  PlantStatus step(const Eigen::Ref<const Vector>& qddot) noexcept {
    PlantStatus status = PlantStatus::Ok;
    const bool ok = qddot.size() == nv && qddot.allFinite();
    if (!ok) status = PlantStatus::RejectedCommand;
    if (options.command_delay) {
      applied = pending;
      if (ok)
        pending = qddot;
      else
        pending.setZero();
    } else if (ok) {
      applied = qddot;
    } else {
      applied.setZero();
    }
    ratio = 0, demanded = 0;
    bool clamped = false;
    if (module)
      module_ticks(clamped);
    else
      ideal_ticks(clamped);
    qr += dt * vr + (0.5 * dt * dt) * applied;
    vr += dt * applied;
    t += dt;
    for (int j = 0; j < nv; ++j) {
      q[j] = d->qpos[qpos_adr[j]];
      v[j] = d->qvel[dof_adr[j]];
    }
    if (!module) {  // the module's measurement was sampled in module_ticks()
      mq = q;
      mv = v;
    }
    add_noise();
    if (clamped) {
      ++saturated;
      if (status == PlantStatus::Ok) status = PlantStatus::Saturated;
    }
    if (!q.allFinite() || !v.allFinite() || d->warning[mjWARN_BADQACC].number > 0)
      status = PlantStatus::Diverged;
    return status;
  }

  /// The ideal servo over one period: it reads the true state.
  void ideal_ticks(bool& clamped) noexcept {
    effective_inertia(qr);
    for (int k = 0; k < ticks; ++k) {
      const double s = k * h;
      qs = qr + s * vr + (0.5 * s * s) * applied;
      vs = vr + s * applied;
      const Vector& ff = inverse_dynamics(nominal, dyn, qs, vs, applied);
      for (int j = 0; j < nv; ++j) {
        double u = ff[j] + servo.armature * applied[j] + kp[j] * (qs[j] - d->qpos[qpos_adr[j]]) +
                   kd[j] * (vs[j] - d->qvel[dof_adr[j]]);
        if (servo.friction_compensation)
          u += servo.joint_damping * vs[j] +
               servo.joint_friction * std::tanh(vs[j] / kFrictionVelocity);
        apply_torque(j, u, clamped);
      }
      mj_step(m.get(), d.get());
    }
  }

  /// The module servo over one period: at each tick the encoder sample and
  /// the velocity estimate (the only state it reads), the reference due n
  /// ticks ago off the bus, the PD on them; the controller's measurement is
  /// the sample n ticks before the period's end.
  void module_ticks(bool& clamped) noexcept {
    const int n = delay_ticks;
    for (int k = 0; k < ticks; ++k) {
      for (int j = 0; j < nv; ++j) {
        const double qe = quantise(d->qpos[qpos_adr[j]]);
        v_est[j] += alpha * ((qe - q_enc_last[j]) / h - v_est[j]);
        q_enc_last[j] = qe;
        q_enc[j] = qe;
      }
      if (k == ticks - n) {
        mq = q_enc;
        mv = v_est;
      }
      // The reference due now goes on the bus; the one due n ticks ago
      // (the same column) arrives.
      const double s = k * h;
      qs = qr + s * vr + (0.5 * s * s) * applied;
      vs = vr + s * applied;
      const Vector& ff = inverse_dynamics(nominal, dyn, qs, vs, applied);
      const Eigen::Index c = static_cast<Eigen::Index>(tick % n);
      for (int j = 0; j < nv; ++j)
        apply_torque(
            j, bus_tau(j, c) + kp[j] * (bus_q(j, c) - q_enc[j]) + kd[j] * (bus_v(j, c) - v_est[j]),
            clamped);
      bus_q.col(c) = qs;
      bus_v.col(c) = vs;
      bus_tau.col(c) = ff;
      mj_step(m.get(), d.get());
      ++tick;
    }
  }

  Eigen::Isometry3d ee_pose(const Eigen::Ref<const Vector>& q_in) const {
    if (q_in.size() != nv) fail("q", "must have size nv = " + std::to_string(nv));
    mjData* s = scratch.get();
    for (int j = 0; j < nv; ++j) s->qpos[qpos_adr[j]] = q_in[j];
    mj_kinematics(m.get(), s);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      T.translation()[r] = s->site_xpos[3 * ee_site_id + r];
      for (int c = 0; c < 3; ++c) T.linear()(r, c) = s->site_xmat[9 * ee_site_id + 3 * r + c];
    }
    return T;
  }
};

MujocoPlant::MujocoPlant(const RobotModel& model, double dt, const PlantOptions& options,
                         const ServoSettings& servo)
    : impl_(std::make_unique<Impl>(model, dt, options, servo)) {}
MujocoPlant::~MujocoPlant() = default;

int MujocoPlant::nv() const noexcept { return impl_->nv; }
double MujocoPlant::dt() const noexcept { return impl_->dt; }
double MujocoPlant::time() const noexcept { return impl_->t; }
const Vector& MujocoPlant::q() const noexcept { return impl_->q; }
const Vector& MujocoPlant::v() const noexcept { return impl_->v; }
const Vector& MujocoPlant::measured_q() const noexcept { return impl_->mq; }
const Vector& MujocoPlant::measured_v() const noexcept { return impl_->mv; }
const Vector& MujocoPlant::applied() const noexcept { return impl_->applied; }
PlantStatus MujocoPlant::step(const Eigen::Ref<const Vector>& qddot) noexcept {
  return impl_->step(qddot);
}
void MujocoPlant::reset(const Vector& q0, const Vector& v0) { impl_->reset(q0, v0); }
const Vector& MujocoPlant::torque() const noexcept { return impl_->tau; }
const Vector& MujocoPlant::effort_limit() const noexcept { return impl_->limit; }
double MujocoPlant::torque_ratio() const noexcept { return impl_->ratio; }
double MujocoPlant::demanded_torque_ratio() const noexcept { return impl_->demanded; }
long MujocoPlant::clamp_count() const noexcept { return impl_->clamps; }
long MujocoPlant::saturated_steps() const noexcept { return impl_->saturated; }
double MujocoPlant::stated_position_error() const noexcept { return impl_->stated_q; }
double MujocoPlant::stated_velocity_error() const noexcept { return impl_->stated_v; }
const PlantOptions& MujocoPlant::options() const noexcept { return impl_->options; }
const ServoSettings& MujocoPlant::servo() const noexcept { return impl_->servo; }
const Vector& MujocoPlant::kp() const noexcept { return impl_->kp; }
const Vector& MujocoPlant::kd() const noexcept { return impl_->kd; }
double MujocoPlant::encoder_resolution() const noexcept { return impl_->resolution; }
const Vector& MujocoPlant::reference_q() const noexcept { return impl_->qr; }
const Vector& MujocoPlant::reference_v() const noexcept { return impl_->vr; }
const std::vector<double>& MujocoPlant::mass_factors() const noexcept { return impl_->factors; }
const std::vector<std::string>& MujocoPlant::mass_factor_bodies() const noexcept {
  return impl_->factor_bodies;
}
double MujocoPlant::total_mass() const noexcept { return impl_->mass; }
Eigen::Isometry3d MujocoPlant::ee_pose(const Eigen::Ref<const Vector>& q) const {
  return impl_->ee_pose(q);
}
std::string MujocoPlant::mujoco_version() { return mj_versionString(); }

}  // namespace hmpc
