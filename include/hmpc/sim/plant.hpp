#pragma once
/// \file plant.hpp
/// The plant a closed loop drives: the arm, as the controller does not see
/// it. One interface, two plants:
///  - KinematicPlant: the joint double integrator of simulator.hpp (the
///    controller's own model, integrated exactly);
///  - MujocoPlant: rigid-body physics (MuJoCo) of the robot's URDF with
///    gravity, joint damping and dry friction, driven by a joint layer that
///    turns each period's acceleration command into a joint reference and
///    tracks it with a 1 kHz servo (inverse-dynamics feed-forward + PD,
///    torques clamped at the joints' effort limits). docs/plant.md.
///
/// Per control period: read measured_q() / measured_v(), compute a command,
/// step(command). q() / v() are the true state (for errors and limit
/// checks, never for the controller). Setup (constructors, reset) allocates
/// and throws std::invalid_argument naming the field on misuse; step()
/// neither allocates nor throws: what happens in the loop is a PlantStatus.
#include <memory>
#include <string>
#include <vector>

#include "hmpc/common.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/sim/simulator.hpp"

namespace hmpc {

enum class PlantKind {
  Kinematic,  ///< joint double integrator (the default)
  Mujoco,     ///< MuJoCo physics with the joint layer
};
const char* to_string(PlantKind k);
/// "kinematic" | "mujoco"; throws std::invalid_argument otherwise.
PlantKind plant_kind_from_string(const std::string& s);

/// Disturbances, combinable. The first four are SimulatorOptions' (same
/// names, same meaning); model_error and payload need dynamics (MujocoPlant).
struct PlantOptions {
  double position_noise = 0.0;  ///< std of Gaussian noise on measured q, rad, >= 0
  double velocity_noise = 0.0;  ///< std of Gaussian noise on measured qdot, rad/s, >= 0
  /// One-period delay: the command given to step() at t is applied over
  /// [t + dt, t + 2 dt] (zero over the first period); equivalently, the
  /// command applied over each period was computed from the state measured
  /// one period earlier.
  bool command_delay = false;
  unsigned seed = 1;  ///< seeds the noise and, on its own stream, the model error
  /// F in [0, 0.9]: every body's mass and inertia tensor in the plant is
  /// scaled by its own factor drawn uniformly in [1 - F, 1 + F] (one factor
  /// per body, seeded). The feed-forward keeps the controller's model.
  double model_error = 0.0;
  /// Point-like mass at the end-effector frame's origin, kg, in [0, 100]
  /// (a solid sphere of radius 0.05 m); unknown to the feed-forward.
  double payload = 0.0;
  void validate() const;  ///< throws std::invalid_argument naming the field
  /// The part the kinematic simulator knows.
  SimulatorOptions simulator_options() const;
};

/// What happened in one step().
enum class PlantStatus {
  Ok,               ///< the period ran, no torque clamped
  Saturated,        ///< the period ran; at least one servo torque was clamped at its limit
  RejectedCommand,  ///< the command was non-finite or wrong-sized: zero acceleration used
  Diverged,         ///< the physics produced a non-finite state; the plant must be reset
};
const char* to_string(PlantStatus s);

class Plant {
 public:
  Plant() = default;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;
  virtual ~Plant() = default;

  virtual PlantKind kind() const noexcept = 0;
  virtual int nv() const noexcept = 0;
  virtual double dt() const noexcept = 0;    ///< control period, s
  virtual double time() const noexcept = 0;  ///< s since reset
  /// True joint state (rad, rad/s), size nv.
  virtual const Vector& q() const noexcept = 0;
  virtual const Vector& v() const noexcept = 0;
  /// Measured state: the true state plus noise, refreshed by step() and reset().
  virtual const Vector& measured_q() const noexcept = 0;
  virtual const Vector& measured_v() const noexcept = 0;
  /// Acceleration command (rad/s^2) applied over the last period, after the
  /// delay; zeros before the first step.
  virtual const Vector& applied() const noexcept = 0;
  /// Advance one period with the joint acceleration command `qddot` (size
  /// nv, rad/s^2). No allocation, no throw.
  virtual PlantStatus step(const Eigen::Ref<const Vector>& qddot) noexcept = 0;
  /// Back to time 0 at (q0, v0) (sizes nv), at rest in the servo reference,
  /// pending command zero, noise (and nothing else) re-seeded. Throws
  /// std::invalid_argument on wrong sizes or non-finite values.
  virtual void reset(const Vector& q0, const Vector& v0) = 0;

  // --- joint torques (zeros and 0 on a plant without dynamics) ---
  virtual bool has_dynamics() const noexcept = 0;
  /// Joint torques (N m, size nv) applied at the last servo tick of the last
  /// period, after the clamp.
  virtual const Vector& torque() const noexcept = 0;
  /// Effort limits (N m, size nv; +inf without dynamics).
  virtual const Vector& effort_limit() const noexcept = 0;
  /// Largest |tau_j| / limit_j over joints and servo ticks of the last
  /// period: of the applied torque (<= 1) and of the torque the servo asked
  /// for before the clamp.
  virtual double torque_ratio() const noexcept = 0;
  virtual double demanded_torque_ratio() const noexcept = 0;
  /// Clamped (joint, servo tick) pairs since reset.
  virtual long clamp_count() const noexcept = 0;
  /// Periods since reset in which at least one torque was clamped.
  virtual long saturated_steps() const noexcept = 0;

  /// Stated bound of how far the true state lands, after one period, from
  /// where the controller's joint double integrator puts it (the joint
  /// servo's tracking-error change over a period): position (rad) and
  /// velocity (rad/s); 0 on the kinematic plant. The controller's limit
  /// margins take it in (ArmInterfaceSettings::servo_position_error).
  virtual double stated_position_error() const noexcept = 0;
  virtual double stated_velocity_error() const noexcept = 0;

  virtual const PlantOptions& options() const noexcept = 0;
};

/// The joint double integrator of Simulator (simulator.hpp), behind Plant:
/// the same states, measurements and delay, bit for bit. model_error and
/// payload are refused (std::invalid_argument naming the field): it has no
/// dynamics.
class KinematicPlant final : public Plant {
 public:
  /// Starts at (q0, v0) (size nv), period dt (s, > 0).
  KinematicPlant(const Vector& q0, const Vector& v0, double dt, const PlantOptions& options = {});
  /// Starts at model.home() at rest.
  KinematicPlant(const RobotModel& model, double dt, const PlantOptions& options = {});

  PlantKind kind() const noexcept override { return PlantKind::Kinematic; }
  int nv() const noexcept override { return static_cast<int>(zero_.size()); }
  double dt() const noexcept override { return dt_; }
  double time() const noexcept override { return sim_->time(); }
  const Vector& q() const noexcept override { return sim_->q(); }
  const Vector& v() const noexcept override { return sim_->v(); }
  const Vector& measured_q() const noexcept override { return sim_->measured_q(); }
  const Vector& measured_v() const noexcept override { return sim_->measured_v(); }
  const Vector& applied() const noexcept override { return sim_->applied(); }
  PlantStatus step(const Eigen::Ref<const Vector>& qddot) noexcept override;
  void reset(const Vector& q0, const Vector& v0) override;

  bool has_dynamics() const noexcept override { return false; }
  const Vector& torque() const noexcept override { return zero_; }
  const Vector& effort_limit() const noexcept override { return inf_; }
  double torque_ratio() const noexcept override { return 0.0; }
  double demanded_torque_ratio() const noexcept override { return 0.0; }
  long clamp_count() const noexcept override { return 0; }
  long saturated_steps() const noexcept override { return 0; }
  double stated_position_error() const noexcept override { return 0.0; }
  double stated_velocity_error() const noexcept override { return 0.0; }
  const PlantOptions& options() const noexcept override { return options_; }

 private:
  std::unique_ptr<Simulator> sim_;
  Vector zero_, inf_;
  double dt_;
  PlantOptions options_;
};

/// The rigid bodies the physics plant takes (RobotModel::moving_bodies(),
/// checked when a MujocoPlant is built; InputError naming the robot file):
/// each moving body's mass in [min_mass, max_mass] kg, every entry of its
/// inertia within +-max_inertia kg m^2, its centre of mass within
/// RobotBounds::max_segment_length of its joint. Outside them MuJoCo
/// refuses the model or the simulation diverges at its first tick.
struct PhysicsBounds {
  static constexpr double min_mass = 1e-6;
  static constexpr double max_mass = 1e4;
  static constexpr double max_inertia = 1e4;
};

/// The joint layer of MujocoPlant. docs/plant.md, "The joint layer" and
/// "The module servo", has both with the source of every parameter.
enum class ServoProfile {
  /// An ideal servo (the default): it reads the true joint state, its PD
  /// gains are a bandwidth on each joint's effective inertia at the
  /// reference, its feed-forward has the rotor inertia and
  /// (friction_compensation) the friction of the physics, the controller gets
  /// the true state (plus noise).
  Ideal,
  /// A position-controlled modular joint as the hardware is: the module's
  /// own position-loop gains, a feed-forward from the controller's nominal
  /// model alone (no rotor inertia, friction or damping), the joint position
  /// from a quantising encoder, the velocity estimated from it, a bus delay
  /// of whole servo ticks each way; the controller gets the same encoder
  /// position and estimated velocity (plus noise). ModuleServoSettings.
  Module,
};
const char* to_string(ServoProfile p);
/// "ideal" | "module"; throws std::invalid_argument otherwise.
ServoProfile servo_profile_from_string(const std::string& s);

/// The module profile (ServoProfile::Module). Defaults: docs/plant.md, "The
/// module servo" (a source for each, or marked as an assumption).
struct ModuleServoSettings {
  /// Position-loop gains of the module the data is of, at its peak torque
  /// `rated_effort`: tau = kp (q_ref - q_enc) + kd (v_ref - v_est) + tau_ff.
  /// Joint j with effort limit E_j gets kp E_j / rated_effort and kd E_j /
  /// rated_effort (the same fraction of its peak torque per radian of
  /// error): exactly kp and kd on the generated modular arms (314 N m).
  double kp = 1000.0;           ///< N m/rad, finite, > 0
  double kd = 30.0;             ///< N m s/rad, finite, > 0
  double rated_effort = 314.0;  ///< N m, finite, > 0
  /// Link-side absolute encoder: 2^encoder_bits counts per turn, the
  /// measured position is the true one rounded to a count. In [8, 32].
  int encoder_bits = 19;
  /// Cutoff of the first-order low-pass on the encoder's difference
  /// quotient (q_enc,k - q_enc,k-1) / h that estimates the velocity, Hz, in
  /// (0, rate / 2].
  double velocity_filter = 100.0;
  /// Bus delay, servo ticks, >= 1 and at most the ticks of a control
  /// period: a reference (and its feed-forward) reaches the joint this many
  /// ticks after it was due, and the measurement the controller reads at
  /// the end of a period was sampled this many ticks before it.
  int comm_delay_ticks = 1;
  void validate() const;  ///< throws std::invalid_argument naming the field (module.*)
};

/// The joint layer and the physics of MujocoPlant. The ideal profile's
/// gains are a bandwidth: joint j's PD is Kp_j = I_j w^2, Kd_j = 2 zeta I_j w
/// with I_j = 1 / ((M(q_r) + armature I)^-1)_jj, the effective inertia of
/// joint j in the controller's joint-space inertia matrix plus the drive's
/// rotor inertia, at the period's reference configuration q_r (refreshed
/// every period). Each error mode lambda of M^-1 diag(I) then follows e'' +
/// 2 zeta w lambda e' + w^2 lambda e = 0, with lambda in (0, nv] and of mean
/// 1 whatever the arm, and the servo's explicit ticks are stable while nv w
/// h (zeta + w h / 4) < 1 (h = 1 / rate; up to 19 joints at the defaults; a
/// Warning is logged at construction otherwise). The module profile's are
/// the module's (ModuleServoSettings), fixed. docs/plant.md has the values
/// and why.
struct ServoSettings {
  ServoProfile profile = ServoProfile::Ideal;
  double rate = 1000.0;  ///< servo rate = physics rate, Hz, in [100, 20000]; dt * rate integer
  /// Ideal profile: w, rad/s, > 0, w / rate <= 0.2
  double bandwidth = 50.0;
  double damping_ratio = 1.0;  ///< Ideal profile: zeta, in (0, 2]
  /// Reflected rotor inertia of every joint's drive, kg m^2, >= 0: in the
  /// physics (MuJoCo armature); known to the ideal profile's feed-forward
  /// (armature * a), not to the module's.
  double armature = 0.1;
  double joint_damping = 0.5;   ///< viscous damping of every joint in the physics, N m s/rad, >= 0
  double joint_friction = 0.5;  ///< dry (Coulomb) friction of every joint in the physics, N m, >= 0
  /// Ideal profile: add the joint damping and friction of the physics to the
  /// feed-forward, as a drive's friction compensation: joint_damping * v_ref
  /// + joint_friction * tanh(v_ref / 0.01 rad/s). The module profile
  /// compensates neither.
  bool friction_compensation = true;
  ModuleServoSettings module;  ///< Module profile only
  void validate() const;       ///< throws std::invalid_argument naming the field
};

/// What summary.json records as "servo": "none" on the kinematic plant,
/// else to_string(servo.profile).
const char* servo_name(PlantKind plant, const ServoSettings& servo);

/// MuJoCo physics of `model`'s URDF (fixed base, gravity -9.81 m/s^2 along
/// world z, no contacts, no joint-limit stops: the limits are the
/// controller's to keep, counted on q()). The URDF's visual and collision
/// geometry (and its meshes) is dropped, joints off the controlled chain are
/// welded at 0 as in the RobotModel, inertias and masses are the URDF's
/// (times the model error), effort limits the URDF's.
///
/// Joint layer, per period with applied command a (after the delay):
/// the reference (q_r, v_r) advances exactly as the kinematic plant,
/// q_r(s) = q_r + v_r s + a s^2 / 2, v_r(s) = v_r + a s, and at each servo
/// tick s = 0, h, 2h, ... (h = 1 / rate) the torque
///   ideal:  tau = ID(q_r(s), v_r(s), a) + armature a [+ friction compensation]
///                 + Kp (q_r(s) - q) + Kd (v_r(s) - v),
///   module: tau = ID(q_r(s - n h), v_r(s - n h), a(s - n h))
///                 + Kp (q_r(s - n h) - q_enc) + Kd (v_r(s - n h) - v_est),
/// ID the inverse dynamics of the controller's model (dynamics.hpp; model
/// error and payload unknown to it), q_enc the encoder's position, v_est the
/// velocity estimated from it, n the bus delay in ticks, is clamped at
/// +-effort limit, counted, and held over one physics step of h. The
/// reference continues from itself, not from the measured state: a servo
/// tracks its integrated command, as a real joint interface does. The
/// module profile's controller measurement is (q_enc, v_est) sampled n ticks
/// before the period's end, plus the noise.
class MujocoPlant final : public Plant {
 public:
  /// Starts at model.home() at rest. dt: control period, s, a multiple of
  /// 1 / servo.rate. Throws std::invalid_argument (bad options, dt, a URDF
  /// MuJoCo cannot compile, a joint without effort limit) naming the field.
  MujocoPlant(const RobotModel& model, double dt, const PlantOptions& options = {},
              const ServoSettings& servo = {});
  ~MujocoPlant() override;

  PlantKind kind() const noexcept override { return PlantKind::Mujoco; }
  int nv() const noexcept override;
  double dt() const noexcept override;
  double time() const noexcept override;
  const Vector& q() const noexcept override;
  const Vector& v() const noexcept override;
  const Vector& measured_q() const noexcept override;
  const Vector& measured_v() const noexcept override;
  const Vector& applied() const noexcept override;
  PlantStatus step(const Eigen::Ref<const Vector>& qddot) noexcept override;
  void reset(const Vector& q0, const Vector& v0) override;

  bool has_dynamics() const noexcept override { return true; }
  const Vector& torque() const noexcept override;
  const Vector& effort_limit() const noexcept override;
  double torque_ratio() const noexcept override;
  double demanded_torque_ratio() const noexcept override;
  long clamp_count() const noexcept override;
  long saturated_steps() const noexcept override;
  /// From the servo's response to the torque it cannot foresee: a step of
  /// d = joint_friction (the dry friction at a velocity reversal, which the
  /// smooth compensation misses; plus joint_damping * v_max without
  /// friction_compensation) on the joint of least inertia I = Kp / w^2 at home,
  /// critically damped: after one period dt,
  ///   velocity error (d / I) dt exp(-w dt),
  ///   position error d / (I w^2) (1 - (1 + w dt) exp(-w dt)).
  /// Model error and payload are not in it (the controller does not know
  /// them). The module profile adds what its encoder, estimator and bus
  /// delay cost, from their settings and the robot's limits alone.
  /// docs/plant.md.
  double stated_position_error() const noexcept override;
  double stated_velocity_error() const noexcept override;
  const PlantOptions& options() const noexcept override;

  const ServoSettings& servo() const noexcept;
  /// The servo's gains, size nv: N m / rad and N m s / rad. Ideal profile:
  /// those of the last period (at its reference), before the first at the
  /// reset's q0 (home after construction).
  const Vector& kp() const noexcept;
  const Vector& kd() const noexcept;
  /// Module profile: one encoder count, rad (0 on the ideal profile).
  double encoder_resolution() const noexcept;
  /// The servo reference at the end of the last period (rad, rad/s).
  const Vector& reference_q() const noexcept;
  const Vector& reference_v() const noexcept;
  /// Model-error factor of each body of the MuJoCo model that carries mass
  /// (1 without model error), with the bodies' names (URDF link names).
  const std::vector<double>& mass_factors() const noexcept;
  const std::vector<std::string>& mass_factor_bodies() const noexcept;
  /// Total mass of the physics model (every body, with the model error and
  /// the payload), kg.
  double total_mass() const noexcept;
  /// End-effector pose (world frame) of the MuJoCo model at joint angles q
  /// (size nv), by MuJoCo's own forward kinematics; the plant's state is
  /// untouched. No allocation.
  Eigen::Isometry3d ee_pose(const Eigen::Ref<const Vector>& q) const;
  /// MuJoCo's version string (e.g. "4.1.0").
  static std::string mujoco_version();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// A plant of `kind` for `model`, starting at home at rest. `servo` is used
/// by the MuJoCo plant only.
std::unique_ptr<Plant> make_plant(PlantKind kind, const RobotModel& model, double dt,
                                  const PlantOptions& options = {},
                                  const ServoSettings& servo = {});

}  // namespace hmpc
