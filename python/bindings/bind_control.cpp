/// \file bind_control.cpp
/// hmpc._hmpc: controller settings, controllers, plants and closed loops.
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>

#include "bindings.hpp"
#include "hmpc/control/controller.hpp"
#include "hmpc/eval/run.hpp"
#include "hmpc/io/run_files.hpp"
#include "hmpc/io/settings_file.hpp"
#include "hmpc/sim/plant.hpp"
#include "summary_records.hpp"

namespace hmpc::python {
namespace {

using ConstRef = Eigen::Ref<const Vector>;

/// A controller with its output workspace: step() writes into `out`, whose
/// command the caller reads through a view (no copy, no allocation).
struct PyController {
  std::unique_ptr<Controller> controller;
  ControllerKind kind = ControllerKind::Hmpc;  ///< what make_controller built
  ControlOutput out;
};

ControllerKind kind_of(nb::handle h) {
  if (nb::isinstance<nb::str>(h)) return controller_kind_from_string(nb::cast<std::string>(h));
  return cast_field<ControllerKind>(h, "controller", "'hmpc' | 'mpc' | 'hqp' or a ControllerKind");
}
QpBackend backend_of(nb::handle h) {
  if (nb::isinstance<nb::str>(h)) return qp_backend_from_string(nb::cast<std::string>(h));
  return cast_field<QpBackend>(h, "backend",
                               "'dual_active_set' | 'qpoases' | 'proxsuite' or a QpBackend");
}
PlantKind plant_of(nb::handle h) {
  if (nb::isinstance<nb::str>(h)) return plant_kind_from_string(nb::cast<std::string>(h));
  return cast_field<PlantKind>(h, "plant", "'kinematic' | 'mujoco' or a PlantKind");
}

/// The Python type name of `h`, for messages.
std::string type_of(nb::handle h) {
  return nb::cast<std::string>(nb::str(nb::handle(h.type()).attr("__name__")));
}

// An enum field given as its name or as the enum; from_string's refusal
// names the expected values.
template <class E>
E enum_of(nb::handle h, const char* field, E (*from_string)(const std::string&),
          const char* expected) {
  if (nb::isinstance<nb::str>(h)) {
    try {
      return from_string(nb::cast<std::string>(h));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string(field) + ": " + e.what());
    }
  }
  return cast_field<E>(h, field, expected);
}
PriorityMode mode_of(nb::handle h) {
  return enum_of(h, "priority_mode", priority_mode_from_string,
                 "'inequality' | 'equality' or a PriorityMode");
}
HierarchyMode hierarchy_of(nb::handle h) {
  return enum_of(h, "hierarchy_mode", hierarchy_mode_from_string,
                 "'shifted_plan' | 'refined' | 'paper' | 'high_level_only' or a HierarchyMode");
}
Preset preset_of(nb::handle h) {
  return enum_of(h, "preset", preset_from_string, "'default' | 'paper' or a Preset");
}

void bind_settings(nb::module_& m) {
  nb::class_<ControllerSettings> cls(
      m, "ControllerSettings",
      "The controller parameters shared by every robot (include/hmpc/control/settings.hpp "
      "documents each field, its unit and range). ControllerSettings(**fields).");
  // Every field from the one description of them (setting_fields()): the
  // settings-file keys are the attribute names.
  Fields<ControllerSettings> fields(cls);
  fields.rw_fn(
      "preset", [](const ControllerSettings& o) { return nb::cast(o.preset); },
      [](ControllerSettings& o, nb::handle h) { o.preset = preset_of(h); },
      "Preset these settings started from; paper: validate() checks its forced fields");
  for (const SettingField& f : setting_fields()) {
    const std::string key = f.key;
    const SettingField* field = &f;
    const std::string doc = std::string(f.summary) + "; " + f.range_text();
    using T = SettingField::Type;
    std::function<nb::object(const ControllerSettings&)> get;
    std::function<void(ControllerSettings&, nb::handle)> set;
    switch (f.type) {
      case T::Real:
        get = [field](const ControllerSettings& o) { return nb::cast(field->number(o)); };
        set = [field, key](ControllerSettings& o, nb::handle h) {
          if (nb::isinstance<nb::bool_>(h) ||
              !(nb::isinstance<nb::float_>(h) || nb::isinstance<nb::int_>(h)))
            throw nb::type_error((key + ": expected float, got " + type_of(h)).c_str());
          field->set_number(o, nb::cast<double>(h));
        };
        break;
      case T::Integer:
        get = [field](const ControllerSettings& o) {
          return nb::cast(static_cast<int>(field->number(o)));
        };
        set = [field, key](ControllerSettings& o, nb::handle h) {
          if (nb::isinstance<nb::bool_>(h) || !nb::isinstance<nb::int_>(h))
            throw nb::type_error((key + ": expected int, got " + type_of(h)).c_str());
          long long v = 0;
          if (!nb::try_cast<long long>(h, v) || v < std::numeric_limits<int>::min() ||
              v > std::numeric_limits<int>::max())
            throw std::invalid_argument(key + " must be in " + field->range_text() + ", got " +
                                        nb::cast<std::string>(nb::str(h)));
          field->set_number(o, static_cast<double>(v));
        };
        break;
      case T::Boolean:
        get = [field](const ControllerSettings& o) { return nb::cast(field->number(o) != 0); };
        set = [field, key](ControllerSettings& o, nb::handle h) {
          if (!nb::isinstance<nb::bool_>(h))
            throw nb::type_error((key + ": expected bool, got " + type_of(h)).c_str());
          field->set_number(o, nb::cast<bool>(h) ? 1.0 : 0.0);
        };
        break;
      case T::Choice:
        if (key == "hierarchy_mode") {
          get = [](const ControllerSettings& o) { return nb::cast(o.hierarchy.mode); };
          set = [](ControllerSettings& o, nb::handle h) { o.hierarchy.mode = hierarchy_of(h); };
        } else if (key == "priority_mode") {
          get = [](const ControllerSettings& o) { return nb::cast(o.hierarchy.priority); };
          set = [](ControllerSettings& o, nb::handle h) { o.hierarchy.priority = mode_of(h); };
        } else {
          // The others by name (str), as in the settings file.
          get = [field](const ControllerSettings& o) { return nb::cast(field->text(o)); };
          set = [field, key](ControllerSettings& o, nb::handle h) {
            if (!nb::isinstance<nb::str>(h))
              throw nb::type_error((key + ": expected str, got " + type_of(h)).c_str());
            try {
              field->set_choice(o, nb::cast<std::string>(h));
            } catch (const std::invalid_argument& e) {
              throw std::invalid_argument(key + ": " + e.what());
            }
          };
        }
        break;
    }
    fields.rw_fn(key, get, set, doc);
  }
  fields.finish("ControllerSettings");
  cls.def("validate", &ControllerSettings::validate,
          "Raises ValueError naming the field when one is out of range or contradicts the "
          "paper preset.");
  m.def(
      "preset_settings", [](nb::handle p) { return preset_settings(preset_of(p)); },
      nb::arg("preset"),
      "The settings of a preset ('default' | 'paper' or a Preset): the defaults, or the "
      "defaults with the paper preset's forced fields.");
  m.def(
      "paper_preset_fields",
      [] {
        nb::list out;
        for (const PresetField& f : paper_preset_fields())
          out.append(nb::make_tuple(f.name, f.value, f.why));
        return out;
      },
      "The fields the paper preset forces: a list of (name, value, why).");

  m.def(
      "load_controller_settings",
      [](const std::filesystem::path& path, const ControllerSettings& base) {
        return load_controller_settings(path, base);
      },
      nb::arg("path"), nb::arg("base") = ControllerSettings{},
      "base overridden by a settings YAML, validated. Raises InputError.");
  m.def(
      "parse_controller_settings",
      [](const std::string& text, const std::string& source, const ControllerSettings& base) {
        return parse_controller_settings(text, source, base);
      },
      nb::arg("yaml_text"), nb::arg("source") = "<string>", nb::arg("base") = ControllerSettings{},
      "The same from YAML text.");
}

void bind_controller(nb::module_& m) {
  nb::class_<StepTimings>(m, "StepTimings", "Wall time of one step by stage, us.")
      .def_ro("planning", &StepTimings::planning)
      .def_ro("nominal", &StepTimings::nominal)
      .def_ro("linearisation", &StepTimings::linearisation)
      .def_ro("priority", &StepTimings::priority)
      .def_ro("low_level", &StepTimings::low_level)
      .def_ro("command", &StepTimings::command)
      .def_ro("total", &StepTimings::total);

  nb::class_<PyController>(
      m, "Controller",
      "A controller (make_controller). step() allocates nothing and never raises on "
      "numbers: what happened is its status.")
      .def(
          "step",
          [](nb::handle self, double t, const ConstRef& q, const ConstRef& v,
             const TaskReference& reference) {
            PyController& c = nb::cast<PyController&>(self);
            const ControlStatus s = c.controller->step(t, q, v, reference, c.out);
            return nb::make_tuple(view(c.out.qddot, self), s);
          },
          nb::arg("t"), nb::arg("q"), nb::arg("v"), nb::arg("reference"),
          "One control period at time t (s) from the measured state (q, v) (size nv, rad, "
          "rad/s; float64 arrays are read without a copy). Returns (qddot, status): the joint "
          "acceleration to apply (rad/s^2, a read-only view of the controller's output, "
          "overwritten by the next step: copy it to keep it) and a ControlStatus.")
      .def_prop_ro(
          "command",
          [](nb::handle self) { return view(nb::cast<PyController&>(self).out.qddot, self); },
          "The last command (read-only view, rad/s^2).")
      .def_prop_ro("status", [](const PyController& c) { return c.out.status; })
      .def_prop_ro(
          "reason", [](const PyController& c) { return c.out.reason; },
          "FallbackReason of the last step")
      .def_prop_ro("qp_iterations", [](const PyController& c) { return c.out.qp_iterations; })
      .def_prop_ro(
          "deadline", [](const PyController& c) { return c.out.deadline; },
          "DeadlineAction of the last step")
      .def_prop_ro(
          "deadline_miss", [](const PyController& c) { return c.out.deadline_miss; },
          "the last step took longer than its budget (step_budget)")
      .def_prop_ro("high_status", [](const PyController& c) { return c.out.high_status; })
      .def_prop_ro("low_status", [](const PyController& c) { return c.out.low_status; })
      .def_prop_ro(
          "timings", [](const PyController& c) { return c.out.timings; },
          "StepTimings of the last step")
      .def_prop_ro("kind", [](const PyController& c) { return c.kind; })
      .def_prop_ro("settings", [](const PyController& c) { return c.controller->settings(); })
      .def(
          "reset", [](PyController& c) { c.controller->reset(); }, "Forget the warm starts.")
      .def_prop_ro(
          "prediction",
          [](const PyController& c) {
            const Prediction& p = c.controller->prediction();
            return nb::make_tuple(Matrix(p.q), Matrix(p.qdot), Matrix(p.qddot));
          },
          "(q, qdot, qddot) the applied level predicted at the last step: columns are steps "
          "(copies).");

  m.def(
      "make_controller",
      [](nb::handle kind, const RobotModel& model, const ControllerSettings& settings,
         nb::handle backend) {
        auto c = std::make_unique<PyController>();
        c->kind = kind_of(kind);
        c->controller = make_controller(c->kind, model, settings, backend_of(backend));
        c->out.qddot = Vector::Zero(model.nv());
        return c;
      },
      nb::arg("kind"), nb::arg("model"), nb::arg("settings") = ControllerSettings{},
      nb::arg("backend") = QpBackend::DualActiveSet,
      "A controller: kind 'hmpc' | 'mpc' | 'hqp' (or ControllerKind), backend "
      "'dual_active_set' | 'qpoases' | 'proxsuite'. Settings are validated (ValueError).");
}

void bind_plant(nb::module_& m) {
  nb::class_<PlantOptions> po(m, "PlantOptions",
                              "Disturbances of a plant, combinable. PlantOptions(**fields).");
  Fields<PlantOptions>(po)
      .rw("position_noise", &PlantOptions::position_noise, "std of measured q noise, rad")
      .rw("velocity_noise", &PlantOptions::velocity_noise, "std of measured qdot noise, rad/s")
      .rw("command_delay", &PlantOptions::command_delay, "apply each command one period late")
      .rw("seed", &PlantOptions::seed, "noise and model-error seed")
      .rw("model_error", &PlantOptions::model_error, "mass/inertia factors in [1-F, 1+F]")
      .rw("payload", &PlantOptions::payload, "kg at the ee (mujoco)")
      .finish("PlantOptions");
  po.def("validate", &PlantOptions::validate);

  nb::class_<ModuleServoSettings> ms(
      m, "ModuleServoSettings",
      "The module servo's parameters (docs/plant.md, \"The module servo\").");
  Fields<ModuleServoSettings>(ms)
      .rw("kp", &ModuleServoSettings::kp, "N m/rad at rated_effort")
      .rw("kd", &ModuleServoSettings::kd, "N m s/rad at rated_effort")
      .rw("rated_effort", &ModuleServoSettings::rated_effort, "N m")
      .rw("encoder_bits", &ModuleServoSettings::encoder_bits, "counts per turn = 2^bits")
      .rw("velocity_filter", &ModuleServoSettings::velocity_filter, "Hz")
      .rw("comm_delay_ticks", &ModuleServoSettings::comm_delay_ticks, "servo ticks")
      .finish("ModuleServoSettings");
  ms.def("validate", &ModuleServoSettings::validate);

  nb::class_<ServoSettings> ss(m, "ServoSettings",
                               "The mujoco plant's joint layer (docs/plant.md).");
  Fields<ServoSettings>(ss)
      .rw(
          "profile", &ServoSettings::profile,
          [](nb::handle h) {
            return enum_of(h, "profile", servo_profile_from_string,
                           "'ideal' | 'module' or a ServoProfile");
          },
          "ServoProfile or its name")
      .rw("rate", &ServoSettings::rate, "Hz")
      .rw("bandwidth", &ServoSettings::bandwidth, "rad/s")
      .rw("damping_ratio", &ServoSettings::damping_ratio, "")
      .rw("armature", &ServoSettings::armature, "kg m^2")
      .rw("joint_damping", &ServoSettings::joint_damping, "N m s/rad")
      .rw("joint_friction", &ServoSettings::joint_friction, "N m")
      .rw("friction_compensation", &ServoSettings::friction_compensation, "")
      .rw("module", &ServoSettings::module, "ModuleServoSettings (module profile)")
      .finish("ServoSettings");
  ss.def("validate", &ServoSettings::validate);

  nb::class_<Plant>(m, "Plant",
                    "The arm a loop drives (make_plant). Arrays are read-only views, "
                    "updated in place by step() and reset().")
      .def_prop_ro("kind", &Plant::kind)
      .def_prop_ro("nv", &Plant::nv)
      .def_prop_ro("dt", &Plant::dt, "s")
      .def_prop_ro("time", &Plant::time, "s since reset")
      .def_prop_ro(
          "q", [](nb::handle s) { return view(nb::cast<Plant&>(s).q(), s); },
          "true joint positions, rad")
      .def_prop_ro(
          "v", [](nb::handle s) { return view(nb::cast<Plant&>(s).v(), s); },
          "true joint velocities, rad/s")
      .def_prop_ro(
          "measured_q", [](nb::handle s) { return view(nb::cast<Plant&>(s).measured_q(), s); },
          "what a controller is given, rad")
      .def_prop_ro(
          "measured_v", [](nb::handle s) { return view(nb::cast<Plant&>(s).measured_v(), s); },
          "rad/s")
      .def_prop_ro(
          "applied", [](nb::handle s) { return view(nb::cast<Plant&>(s).applied(), s); },
          "acceleration applied over the last period, rad/s^2")
      .def_prop_ro(
          "torque", [](nb::handle s) { return view(nb::cast<Plant&>(s).torque(), s); },
          "N m at the last servo tick (zeros without dynamics)")
      .def_prop_ro(
          "effort_limit", [](nb::handle s) { return view(nb::cast<Plant&>(s).effort_limit(), s); },
          "N m (+inf without dynamics)")
      .def(
          "step", [](Plant& p, const ConstRef& qddot) { return p.step(qddot); }, nb::arg("qddot"),
          "Advance one period with the acceleration command (rad/s^2).")
      .def("reset", &Plant::reset, nb::arg("q0"), nb::arg("v0"), "Back to time 0 at (q0, v0).")
      .def_prop_ro("has_dynamics", &Plant::has_dynamics)
      .def_prop_ro("torque_ratio", &Plant::torque_ratio, "largest |tau|/limit, last period")
      .def_prop_ro("clamp_count", &Plant::clamp_count)
      .def_prop_ro("saturated_steps", &Plant::saturated_steps)
      .def_prop_ro("stated_position_error", &Plant::stated_position_error, "rad")
      .def_prop_ro("stated_velocity_error", &Plant::stated_velocity_error, "rad/s")
      .def_prop_ro("options", &Plant::options, nb::rv_policy::copy);

  m.def(
      "make_plant",
      [](nb::handle kind, const RobotModel& model, double dt, const PlantOptions& options,
         const ServoSettings& servo) {
        return make_plant(plant_of(kind), model, dt, options, servo);
      },
      nb::arg("kind"), nb::arg("model"), nb::arg("dt"), nb::arg("options") = PlantOptions{},
      nb::arg("servo") = ServoSettings{},
      "A plant 'kinematic' | 'mujoco' for model, at home at rest, control period dt (s).");
}

/// SIGINT during a run sets the loop's stop flag (main thread only): the
/// run ends at the next period and the caller raises KeyboardInterrupt.
std::atomic<int>* g_stop = nullptr;
extern "C" void on_sigint(int sig) {
  if (g_stop) g_stop->store(sig);
}
class SigintToStop {
 public:
  explicit SigintToStop(std::atomic<int>* stop) {
    const nb::module_ threading = nb::module_::import_("threading");
    if (!threading.attr("current_thread")().is(threading.attr("main_thread")())) return;
    if (g_stop != nullptr) return;  // a run of this thread is already stopping on SIGINT
    g_stop = stop;
    struct sigaction sa {};
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    installed_ = sigaction(SIGINT, &sa, &old_) == 0;
  }
  ~SigintToStop() {
    if (installed_) sigaction(SIGINT, &old_, nullptr);
    if (installed_) g_stop = nullptr;
  }
  SigintToStop(const SigintToStop&) = delete;
  SigintToStop& operator=(const SigintToStop&) = delete;

 private:
  struct sigaction old_ {};
  bool installed_ = false;
};

void bind_run(nb::module_& m) {
  nb::class_<RunOptions> ro(m, "RunOptions", "How run_closed_loop runs. RunOptions(**fields).");
  Fields<RunOptions>(ro)
      .rw("settings", &RunOptions::settings, "ControllerSettings")
      .rw("disturbances", &RunOptions::disturbances, "PlantOptions")
      .rw("servo", &RunOptions::servo, "ServoSettings (mujoco)")
      .rw("inform_controller", &RunOptions::inform_controller,
          "tell the controller the plant's delay, noise and servo error")
      .rw("completion_position_tolerance", &RunOptions::completion_position_tolerance, "m")
      .rw("completion_orientation_tolerance", &RunOptions::completion_orientation_tolerance, "rad")
      .rw("settle_time", &RunOptions::settle_time, "s after the task's end")
      .rw("violation_tolerance", &RunOptions::violation_tolerance, "")
      .rw_fn(
          "controller", [](const RunOptions& o) { return nb::cast(o.controller); },
          [](RunOptions& o, nb::handle h) {
            if (nb::isinstance<nb::str>(h)) {
              set_runner(o, nb::cast<std::string>(h));  // "oracle": replay_oracle
            } else {
              o.controller = kind_of(h);
              o.replay_oracle = false;
            }
          },
          "ControllerKind or its name; 'oracle' sets replay_oracle")
      .rw("replay_oracle", &RunOptions::replay_oracle,
          "replay the oracle's plan (docs/oracle.md) instead of running the controller")
      .rw("plant", &RunOptions::plant, plant_of, "PlantKind or its name")
      .rw("backend", &RunOptions::backend, backend_of, "QpBackend or its name")
      .finish("RunOptions");

  nb::class_<RunResult>(m, "RunResult", "A finished closed-loop run.")
      .def_prop_ro(
          "log", [](nb::handle s) { return view(nb::cast<RunResult&>(s).log.data, s); },
          "steps x columns (read-only view; columns as `columns`)")
      .def_prop_ro("columns", [](const RunResult& r) { return r.log.columns; })
      .def(
          "column",
          [](nb::handle self, const std::string& name) {
            const RunResult& r = nb::cast<const RunResult&>(self);
            for (std::size_t c = 0; c < r.log.columns.size(); ++c)
              if (r.log.columns[c] == name) {
                const std::size_t shape[1] = {static_cast<std::size_t>(r.log.data.rows())};
                return nb::cast(nb::ndarray<nb::numpy, const double, nb::ndim<1>>(
                                    r.log.data.data() + c * r.log.data.rows(), 1, shape, self),
                                nb::rv_policy::reference);
              }
            throw nb::key_error(("no log column '" + name + "'").c_str());
          },
          nb::arg("name"), "One log column (read-only view), e.g. 'q_0' or 'ep_x'.")
      .def_prop_ro(
          "summary", [](const RunResult& r) { return record::summary_of(r.summary); },
          "summary.json's figures as a RunSummary (attributes named as the file's keys; "
          "as_dict() is the file's dict); a new copy at each access")
      .def_prop_ro("steps", [](const RunResult& r) { return r.log.steps; })
      .def(
          "summary_json", [](const RunResult& r) { return summary_json(r.summary); },
          "summary.json's text, as the CLI writes it")
      .def_prop_ro("completed", [](const RunResult& r) { return r.summary.completed; })
      .def(
          "write", [](const RunResult& r, const std::filesystem::path& dir) { write_run(r, dir); },
          nb::arg("dir"), "log.csv and summary.json into dir, atomically (WriteError).");

  m.def(
      "run_closed_loop",
      [](const RobotModel& model, const TaskSpec& task, RunOptions options) {
        std::atomic<int> stop{0};
        options.stop = &stop;
        auto result = std::make_unique<RunResult>();
        {
          SigintToStop sigint(&stop);
          nb::gil_scoped_release release;
          *result = run_closed_loop(model, task, options);
        }
        if (stop.load() != 0) {
          PyErr_SetNone(PyExc_KeyboardInterrupt);
          throw nb::python_error();
        }
        return result;
      },
      nb::arg("model"), nb::arg("task"), nb::arg("options") = RunOptions{},
      "Run task on model in closed loop (the GIL released; Ctrl-C stops it with "
      "KeyboardInterrupt). Raises InputError / ValueError on bad input.");
  m.def("check_run", &check_run, nb::arg("model"), nb::arg("task"),
        nb::arg("options") = RunOptions{},
        "Raise what run_closed_loop would raise before its first step, without running it.");
}

}  // namespace

void bind_control(nb::module_& m) {
  bind_settings(m);
  bind_controller(m);
  bind_plant(m);
  bind_run(m);
}

}  // namespace hmpc::python
