/// \file bind_model.cpp
/// hmpc._hmpc: input errors, enums, robot models, kinematics and tasks.
#include <csignal>
#include <stdexcept>

#include "bindings.hpp"
#include "hmpc/control/controller.hpp"
#include "hmpc/eval/run.hpp"
#include "hmpc/io/data.hpp"
#include "hmpc/io/output.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "hmpc/robot/modules.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/sim/plant.hpp"
#include "hmpc/task/trajectory.hpp"

namespace hmpc::python {
namespace {

using ConstRef = Eigen::Ref<const Vector>;

/// The Python classes of the C++ errors (set by bind_errors).
nb::handle g_input_error, g_write_error;

void bind_errors(nb::module_& m) {
  // hmpc.InputError(ValueError): misuse at the API boundary, with the
  // C++ error's file, field, line (-1 when unknown) and message.
  static nb::object input = nb::steal(PyErr_NewExceptionWithDoc(
      "hmpc._hmpc.InputError",
      "Bad input (a file, a field, a size). str() reads 'FILE:LINE: FIELD: MESSAGE'; "
      "attributes file, field, line (1-based, -1 when unknown) and message.",
      PyExc_ValueError, nullptr));
  static nb::object write = nb::steal(PyErr_NewExceptionWithDoc(
      "hmpc._hmpc.WriteError",
      "An output file could not be written; attributes file, and errno and strerror "
      "(the system error, e.g. errno.ENOSPC; None when no system call failed).",
      PyExc_OSError, nullptr));
  m.attr("InputError") = input;
  m.attr("WriteError") = write;
  g_input_error = input;
  g_write_error = write;
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const InputError& e) {
      nb::object err = nb::handle(g_input_error)(e.what());
      err.attr("file") = e.file();
      err.attr("field") = e.field();
      err.attr("line") = e.line();
      err.attr("message") = e.message();
      PyErr_SetObject(g_input_error.ptr(), err.ptr());
    } catch (const WriteError& e) {
      nb::object err = nb::handle(g_write_error)(e.what());
      err.attr("file") = e.file().string();
      err.attr("filename") = e.file().string();
      if (e.code()) {
        err.attr("errno") = e.code().value();
        err.attr("strerror") = e.code().message();
      }
      PyErr_SetObject(g_write_error.ptr(), err.ptr());
    } catch (const Interrupted&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    }
  });
}

void bind_enums(nb::module_& m) {
  nb::enum_<ControllerKind>(m, "ControllerKind", "The three controllers.")
      .value("hmpc", ControllerKind::Hmpc, "hierarchical MPC")
      .value("mpc", ControllerKind::Mpc, "weighted single-level MPC")
      .value("hqp", ControllerKind::Hqp, "hierarchical QP, horizon 1");
  nb::enum_<PriorityMode>(m, "PriorityMode")
      .value("inequality", PriorityMode::Inequality)
      .value("equality", PriorityMode::Equality);
  nb::enum_<HierarchyMode>(m, "HierarchyMode")
      .value("shifted_plan", HierarchyMode::ShiftedPlan)
      .value("refined", HierarchyMode::Refined)
      .value("paper", HierarchyMode::Paper)
      .value("high_level_only", HierarchyMode::HighLevelOnly);
  nb::enum_<Preset>(m, "Preset").value("default", Preset::Default).value("paper", Preset::Paper);
  nb::enum_<QpBackend>(m, "QpBackend", "QP solver of the controllers' levels.")
      .value("dual_active_set", QpBackend::DualActiveSet)
      .value("qpoases", QpBackend::QpOases)
      .value("proxsuite", QpBackend::ProxSuite);
  nb::enum_<QpStatus>(m, "QpStatus")
      .value("solved", QpStatus::Solved)
      .value("max_iterations", QpStatus::MaxIterations)
      .value("infeasible", QpStatus::Infeasible)
      .value("numerical_error", QpStatus::NumericalError)
      .value("not_setup", QpStatus::NotSetup);
  nb::enum_<ControlStatus>(m, "ControlStatus", "Outcome of Controller.step().")
      .value("ok", ControlStatus::Ok, "the QP answer was applied")
      .value("fallback", ControlStatus::Fallback, "a fallback command was applied")
      .value("rejected_state", ControlStatus::RejectedState,
             "the measured state was non-finite or wrong-sized: zero command")
      .value("degraded", ControlStatus::Degraded,
             "the step's time budget would have been exceeded: a reduced command was applied "
             "(Controller.deadline says which)");
  nb::enum_<DeadlineAction>(m, "DeadlineAction", "What a step left out to keep its budget.")
      .value("none", DeadlineAction::None)
      .value("skipped_low_level", DeadlineAction::SkippedLowLevel,
             "the low level was not solved: the high-priority answer's command")
      .value("last_plan", DeadlineAction::LastPlan,
             "no level was solved: the last solved step's plan, or braking");
  nb::enum_<FallbackReason>(m, "FallbackReason")
      .value("none", FallbackReason::None)
      .value("qp_max_iterations", FallbackReason::QpMaxIterations)
      .value("qp_infeasible", FallbackReason::QpInfeasible)
      .value("qp_numerical_error", FallbackReason::QpNumericalError)
      .value("non_finite_command", FallbackReason::NonFiniteCommand)
      .value("state_out_of_limits", FallbackReason::StateOutOfLimits);
  nb::enum_<PlantKind>(m, "PlantKind")
      .value("kinematic", PlantKind::Kinematic, "joint double integrator")
      .value("mujoco", PlantKind::Mujoco, "MuJoCo physics with 1 kHz joint servos");
  nb::enum_<ServoProfile>(m, "ServoProfile", "The mujoco plant's joint servo (docs/plant.md).")
      .value("ideal", ServoProfile::Ideal, "reads the true state, knows the physics")
      .value("module", ServoProfile::Module,
             "the modules' position loop: their gains, encoder, estimated velocity, bus delay");
  nb::enum_<PlantStatus>(m, "PlantStatus", "Outcome of Plant.step().")
      .value("ok", PlantStatus::Ok)
      .value("saturated", PlantStatus::Saturated, "a servo torque was clamped at its limit")
      .value("rejected_command", PlantStatus::RejectedCommand,
             "non-finite or wrong-sized command: zero acceleration used")
      .value("diverged", PlantStatus::Diverged, "non-finite physics: reset the plant");
  nb::enum_<ModuleType>(m, "ModuleType", "Modules of a modular arm (docs/modules.md).")
      .value("yaw", ModuleType::Yaw)
      .value("elbow", ModuleType::Elbow)
      .value("link", ModuleType::Link)
      .value("bend", ModuleType::Bend)
      .value("end_effector", ModuleType::EndEffector);
}

/// A kinematics workspace with the model it was sized for: compute_* refuse
/// another model (Pinocchio's Data of one model used with another corrupts
/// memory).
struct PyKinematicsData {
  explicit PyKinematicsData(const RobotModel& m) : model(m), data(m) {}
  RobotModel model;
  KinematicsData data;
};

void check_model(const RobotModel& model, const PyKinematicsData& d) {
  if (&model.impl() != &d.model.impl())
    throw std::invalid_argument("data: this KinematicsData was built for robot '" + d.model.name() +
                                "', not for '" + model.name() +
                                "'; make one per model: KinematicsData(model)");
}

void check_size(const char* field, Eigen::Index got, int want) {
  if (got != want)
    throw std::invalid_argument(std::string(field) + ": expected size " + std::to_string(want) +
                                ", got " + std::to_string(got));
}

void bind_robot(nb::module_& m) {
  nb::class_<Module>(m, "Module", "One module of a modular chain, as in a robot file's modules:.")
      .def(nb::init<>())
      .def(
          "__init__",
          [](Module* self, ModuleType type, double twist_deg, double length, double angle_deg) {
            new (self) Module{type, twist_deg, length, angle_deg};
          },
          nb::arg("type"), nb::arg("twist_deg") = 0.0, nb::arg("length") = 0.0,
          nb::arg("angle_deg") = 45.0)
      .def_rw("type", &Module::type)
      .def_rw("twist_deg", &Module::twist_deg, "rotation about the chain axis at the input, deg")
      .def_rw("length", &Module::length, "link / end_effector length, m")
      .def_rw("angle_deg", &Module::angle_deg, "bend angle, deg")
      .def_prop_ro("is_active", &Module::is_active)
      .def("__repr__", [](const Module& mo) {
        return std::string("Module(") + to_string(mo.type) +
               ", twist_deg=" + std::to_string(mo.twist_deg) +
               ", length=" + std::to_string(mo.length) + ")";
      });

  nb::class_<JointLimits>(m, "JointLimits", "Per-joint limits (size nv each).")
      .def_prop_ro(
          "q_min", [](nb::handle s) { return view(nb::cast<JointLimits&>(s).q_min, s); }, "rad")
      .def_prop_ro(
          "q_max", [](nb::handle s) { return view(nb::cast<JointLimits&>(s).q_max, s); }, "rad")
      .def_prop_ro(
          "v_max", [](nb::handle s) { return view(nb::cast<JointLimits&>(s).v_max, s); },
          "rad/s, |qdot| <= v_max")
      .def_prop_ro(
          "a_max", [](nb::handle s) { return view(nb::cast<JointLimits&>(s).a_max, s); },
          "rad/s^2, |qddot| <= a_max");

  nb::class_<RobotModel>(m, "RobotModel",
                         "The constant kinematic model of a serial arm (shared, read-only).")
      .def_static("from_file", &load_robot, nb::arg("path"),
                  "Load a robot YAML (urdf: + ee_frame:, or modules:). Raises InputError "
                  "naming the file, field and line.")
      .def_static(
          "from_modules",
          [](const std::string& name, const std::vector<Module>& modules, const ConstRef& home) {
            return RobotModel(describe_modular_robot(name, modules, home));
          },
          nb::arg("name"), nb::arg("modules"), nb::arg("home"),
          "A modular arm built in code: modules in chain order, home (rad, one per active "
          "module).")
      .def_static(
          "from_urdf",
          [](const std::string& urdf_xml, const std::string& ee_frame, const ConstRef& home,
             const std::string& name, const std::string& source) {
            RobotDescription d;
            d.name = name;
            d.source = source;  // errors name the text's source, not "<input>"
            d.urdf_path = source;
            d.urdf_xml = urdf_xml;
            d.ee_frame = ee_frame;
            d.home = home;
            return RobotModel(d);
          },
          nb::arg("urdf_xml"), nb::arg("ee_frame"), nb::arg("home"), nb::arg("name") = "urdf",
          nb::arg("source") = "<urdf text>",
          "A serial arm from URDF text: the chain from the root to ee_frame, home (rad, size "
          "nv). Limits come from the URDF; source names the text in errors.")
      .def_prop_ro("name", &RobotModel::name)
      .def_prop_ro("nq", &RobotModel::nq)
      .def_prop_ro("nv", &RobotModel::nv)
      .def_prop_ro("limits", &RobotModel::limits, nb::rv_policy::copy)
      .def_prop_ro(
          "home", [](const RobotModel& r) { return Vector(r.home()); }, "rad, size nq")
      .def_prop_ro("ee_frame", &RobotModel::ee_frame)
      .def_prop_ro("joint_names", &RobotModel::joint_names)
      .def_prop_ro("locked_joints", &RobotModel::locked_joints)
      .def_prop_ro("locked_positions", &RobotModel::locked_positions,
                   "where each of locked_joints is held, rad or m")
      .def_prop_ro(
          "source", [](const RobotModel& r) { return r.description().source.string(); },
          "the robot file it was loaded from ('' when built in code)")
      .def_prop_ro(
          "urdf_path", [](const RobotModel& r) { return r.description().urdf_path.string(); },
          "the URDF file read ('' when generated from modules)")
      .def_prop_ro("reach", &RobotModel::reach, "m, sum of the chain's segment lengths")
      .def_prop_ro(
          "urdf", [](const RobotModel& r) { return r.description().urdf_xml; }, "the URDF text")
      .def("__repr__", [](const RobotModel& r) {
        return "RobotModel('" + r.name() + "', nv=" + std::to_string(r.nv()) + ")";
      });

  nb::class_<PyKinematicsData>(
      m, "KinematicsData",
      "Workspace of compute_kinematics for one model (sized once, written without "
      "allocation). Arrays are read-only views, updated in place by each compute_* call.")
      .def(nb::init<const RobotModel&>(), nb::arg("model"))
      .def_prop_ro("model", [](const PyKinematicsData& d) { return d.model; })
      .def_prop_ro(
          "p", [](nb::handle s) { return view(nb::cast<PyKinematicsData&>(s).data.p, s); },
          "oMee translation, world frame, m (3)")
      .def_prop_ro(
          "R", [](nb::handle s) { return view(nb::cast<PyKinematicsData&>(s).data.R, s); },
          "oMee rotation, ee axes in world (3 x 3)")
      .def_prop_ro(
          "J", [](nb::handle s) { return view(nb::cast<PyKinematicsData&>(s).data.J, s); },
          "6 x nv, rows [linear; angular], LOCAL_WORLD_ALIGNED at the ee")
      .def_prop_ro(
          "Jdot", [](nb::handle s) { return view(nb::cast<PyKinematicsData&>(s).data.Jdot, s); },
          "6 x nv, d/dt J along qdot");

  m.def(
      "compute_kinematics",
      [](const RobotModel& model, PyKinematicsData& data, const ConstRef& q, const ConstRef& v) {
        check_model(model, data);
        check_size("q", q.size(), model.nq());
        check_size("v", v.size(), model.nv());
        compute_kinematics(model, data.data, q, v);
      },
      nb::arg("model"), nb::arg("data"), nb::arg("q"), nb::arg("v"),
      "Pose, J and Jdot at (q, v) into data (no allocation).");
  m.def(
      "compute_pose_jacobian",
      [](const RobotModel& model, PyKinematicsData& data, const ConstRef& q) {
        check_model(model, data);
        check_size("q", q.size(), model.nq());
        compute_pose_jacobian(model, data.data, q);
      },
      nb::arg("model"), nb::arg("data"), nb::arg("q"), "Pose and J at q into data.");
  m.def(
      "kinematics",
      [](const RobotModel& model, const ConstRef& q, nb::handle v_in) {
        check_size("q", q.size(), model.nq());
        Vector v = Vector::Zero(model.nv());
        if (!v_in.is_none()) {
          v = nb::cast<Vector>(v_in);
          check_size("v", v.size(), model.nv());
        }
        KinematicsData d(model);
        compute_kinematics(model, d, q, v);
        return nb::make_tuple(Vector3(d.p), Matrix3(d.R), Matrix6x(d.J), Matrix6x(d.Jdot));
      },
      nb::arg("model"), nb::arg("q"), nb::arg("v") = nb::none(),
      "(p, R, J, Jdot) at (q, v) as new arrays (v = 0 when omitted). Allocates: for the "
      "loop, use KinematicsData and compute_kinematics.");
}

void bind_data(nb::module_& m) {
  m.def("data_dir", &data_dir,
        "The folder of the shipped robots/ and tasks/: $HMPC_DATA_DIR, else beside the "
        "library (in the wheel: hmpc/share/hmpc). docs/install.md.");
  m.def("shipped_path", &shipped_path, nb::arg("rel"),
        "A shipped file such as 'robots/D.yaml': the path itself when it exists (relative to "
        "the working directory), else data_dir() / rel.");
  m.def("package_roots", &package_roots,
        "The folders a package://PKG/PATH URI is looked up in, as ROOT/PKG/PATH, in order: "
        "$HMPC_PACKAGE_PATH's, then the share/ folders beside the loaded Pinocchio.");
}

void bind_tasks(nb::module_& m) {
  nb::class_<TaskSample>(m, "TaskSample", "A reference sample, world frame.")
      .def(nb::init<>())
      .def_prop_ro(
          "p", [](const TaskSample& s) { return s.p; }, "position, m")
      .def_prop_ro(
          "v", [](const TaskSample& s) { return s.v; }, "linear velocity, m/s")
      .def_prop_ro(
          "a", [](const TaskSample& s) { return s.a; }, "linear acceleration, m/s^2")
      .def_prop_ro(
          "R", [](const TaskSample& s) { return s.R; }, "orientation")
      .def_prop_ro(
          "w", [](const TaskSample& s) { return s.w; }, "angular velocity, rad/s")
      .def_prop_ro(
          "dw", [](const TaskSample& s) { return s.dw; }, "angular acceleration")
      .def_ro("phase", &TaskSample::phase, "index into TaskSpec.phases");

  nb::class_<TaskPhase>(m, "TaskPhase", "One phase of a task: a window with its priorities.")
      .def_ro("name", &TaskPhase::name)
      .def_ro("t_begin", &TaskPhase::t_begin, "s")
      .def_ro("t_end", &TaskPhase::t_end, "s")
      .def_ro("t_motion_end", &TaskPhase::t_motion_end, "s")
      .def_prop_ro(
          "high", [](const TaskPhase& p) { return p.priorities.high; },
          "directions [x y z rx ry rz] of the high level")
      .def_prop_ro(
          "low", [](const TaskPhase& p) { return p.priorities.low; }, "directions of the low level")
      .def_ro("gripper_event", &TaskPhase::gripper_event);

  nb::class_<TaskSpec>(m, "TaskSpec", "A task, parsed (relative to the start pose by default).")
      .def_ro("name", &TaskSpec::name)
      .def_prop_ro("source", [](const TaskSpec& t) { return t.source.string(); })
      .def_prop_ro("duration", &TaskSpec::duration, "s")
      .def_prop_ro("relative_to_start",
                   [](const TaskSpec& t) { return t.frame == TaskFrame::Start; })
      .def_ro("phases", &TaskSpec::phases)
      .def("__repr__", [](const TaskSpec& t) {
        return "TaskSpec('" + t.name + "', duration=" + std::to_string(t.duration()) + ")";
      });

  m.def("load_robot", &load_robot, nb::arg("path"),
        "Load a robot YAML (urdf: + ee_frame:, or modules:), as RobotModel.from_file. Raises "
        "InputError naming the file, field and line.");
  m.def("load_task", nb::overload_cast<const std::filesystem::path&>(&load_task), nb::arg("path"),
        "Parse a task YAML (spiral:, waypoints: or phases:). Raises InputError.");
  m.def("parse_task", &parse_task, nb::arg("yaml_text"), nb::arg("source") = "<string>",
        "The same from YAML text; source names it in errors.");
  m.def("make_spiral_task_for_reach", &make_spiral_task_for_reach, nb::arg("reach"),
        "The default spiral scaled to an arm of reach (m): the task of hmpc sweep.");

  nb::class_<TaskReference>(m, "TaskReference", "A task anchored at a start pose (world frame).")
      .def(
          "__init__",
          [](TaskReference* self, const TaskSpec& spec, const Vector3& p, const Matrix3& R) {
            new (self) TaskReference(spec, p, R);
          },
          nb::arg("task"), nb::arg("p_start"), nb::arg("R_start"))
      .def_prop_ro("duration", &TaskReference::duration, "s")
      .def_prop_ro("task", &TaskReference::spec, nb::rv_policy::copy)
      .def(
          "sample",
          [](const TaskReference& r, double t) {
            TaskSample s;
            r.sample(t, s);
            return s;
          },
          nb::arg("t"), "World-frame sample at t (s).")
      .def(
          "sample_into",
          [](const TaskReference& r, double t, TaskSample& out) { r.sample(t, out); }, nb::arg("t"),
          nb::arg("out"), "The same into an existing TaskSample.");
  m.def("home_anchored_reference", &home_anchored_reference, nb::arg("model"), nb::arg("task"),
        "The task anchored at the model's home pose, as run_closed_loop runs it.");
}

}  // namespace

void bind_model(nb::module_& m) {
  bind_errors(m);
  bind_enums(m);
  bind_robot(m);
  bind_tasks(m);
  bind_data(m);
}

}  // namespace hmpc::python
