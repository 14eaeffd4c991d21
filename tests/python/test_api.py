"""The bindings' API: models, kinematics against finite differences, tasks,
settings validation, and how C++ errors map to Python exceptions."""

import errno

import numpy as np
import pytest

import hmpc


def test_models_from_file_modules_and_urdf(root, robot_d):
    assert robot_d.nv == 6 and robot_d.nq == 6
    assert robot_d.home.shape == (6,)
    assert robot_d.limits.q_max.shape == (6,)
    same = hmpc.load_robot(str(root / "robots/D.yaml"))
    np.testing.assert_array_equal(same.home, robot_d.home)
    assert same.joint_names == robot_d.joint_names
    mods = [
        hmpc.Module(hmpc.ModuleType.yaw),
        hmpc.Module(hmpc.ModuleType.link, length=0.3),
        hmpc.Module(hmpc.ModuleType.elbow),
        hmpc.Module(hmpc.ModuleType.end_effector, length=0.1),
    ]
    arm = hmpc.RobotModel.from_modules("two", mods, np.array([0.0, 0.5]))
    assert arm.nv == 2 and arm.joint_names == ["joint_1", "joint_2"]
    # The generated URDF, loaded again as URDF text, is the same arm.
    again = hmpc.RobotModel.from_urdf(arm.urdf, arm.ee_frame, arm.home, "again")
    q = np.array([0.3, -0.7])
    p1, R1, J1, _ = hmpc.kinematics(arm, q)
    p2, R2, J2, _ = hmpc.kinematics(again, q)
    np.testing.assert_allclose(p1, p2, atol=1e-12)
    np.testing.assert_allclose(J1, J2, atol=1e-12)


def test_jacobian_and_its_derivative_against_finite_differences(robot_d):
    rng = np.random.default_rng(3)
    q = robot_d.home + rng.uniform(-0.5, 0.5, robot_d.nv)
    v = rng.uniform(-1, 1, robot_d.nv)
    data = hmpc.KinematicsData(robot_d)
    hmpc.compute_kinematics(robot_d, data, q, v)
    J, Jdot, p = data.J.copy(), data.Jdot.copy(), data.p.copy()
    h = 1e-6
    for j in range(robot_d.nv):
        dq = np.zeros(robot_d.nv)
        dq[j] = h
        pp, _, _, _ = hmpc.kinematics(robot_d, q + dq)
        pm, _, _, _ = hmpc.kinematics(robot_d, q - dq)
        np.testing.assert_allclose((pp - pm) / (2 * h), J[:3, j], atol=1e-7)
    _, _, Jp, _ = hmpc.kinematics(robot_d, q + h * v)
    _, _, Jm, _ = hmpc.kinematics(robot_d, q - h * v)
    np.testing.assert_allclose((Jp - Jm) / (2 * h), Jdot, atol=1e-6)
    # The workspace's arrays are views, updated in place.
    view = data.p
    hmpc.compute_kinematics(robot_d, data, robot_d.home, np.zeros(robot_d.nv))
    assert not np.allclose(view, p)
    with pytest.raises(ValueError):
        view[0] = 1.0  # read-only


def test_task_reference_samples(robot_d, spiral):
    ref = hmpc.home_anchored_reference(robot_d, spiral)
    p0, _, _, _ = hmpc.kinematics(robot_d, robot_d.home)
    np.testing.assert_allclose(ref.sample(0.0).p, p0, atol=1e-12)
    assert ref.duration == pytest.approx(30.0)
    s = hmpc.TaskSample()
    ref.sample_into(15.0, s)
    assert np.linalg.norm(s.v) > 0
    assert spiral.phases[0].high == [True, True, True, False, False, False]


def test_input_errors_carry_file_field_and_line(root):
    bad = str(root / "tests/data/bad/robot_negative_link.yaml")
    with pytest.raises(hmpc.InputError) as e:
        hmpc.RobotModel.from_file(bad)
    assert e.value.file == bad
    assert e.value.field == "modules[1].link"
    assert e.value.line == 2
    assert "must be > 0" in e.value.message
    assert str(e.value).startswith(bad + ":2: modules[1].link:")
    assert isinstance(e.value, ValueError)
    with pytest.raises(hmpc.InputError) as e:
        hmpc.load_controller_settings(str(root / "tests/data/bad/settings_negative_dt.yaml"))
    assert (e.value.field, e.value.line) == ("dt", 1)
    with pytest.raises(hmpc.InputError) as e:
        hmpc.parse_task("spiral: {radius: -1}", "inline.yaml")
    assert e.value.file == "inline.yaml" and e.value.line == 1


def test_presets_and_hierarchy_mode():
    p = hmpc.preset_settings("paper")
    assert p.preset == hmpc.Preset.paper
    assert p.hierarchy_mode == hmpc.HierarchyMode.paper
    assert p.priority_mode == hmpc.PriorityMode.equality
    p.validate()
    forced = {name for name, _value, _why in hmpc.paper_preset_fields()}
    assert {"hierarchy_mode", "priority_mode", "error_saturation"} <= forced
    p.error_saturation = 3.0
    with pytest.raises(ValueError, match="error_saturation contradicts preset paper"):
        p.validate()
    s = hmpc.ControllerSettings(hierarchy_mode="refined")
    assert s.hierarchy_mode == hmpc.HierarchyMode.refined
    with pytest.raises(ValueError, match="hierarchy_mode"):
        hmpc.ControllerSettings(hierarchy_mode="sideways")
    with pytest.raises(ValueError, match="preset"):
        hmpc.preset_settings("papr")
    with pytest.raises(TypeError, match="plan_from_previous"):
        hmpc.ControllerSettings(plan_from_previous=False)
    with pytest.raises(hmpc.InputError) as e:
        hmpc.parse_controller_settings("refine_priority: false\n", "old.yaml")
    assert e.value.field == "refine_priority" and "hierarchy_mode" in e.value.message


def test_settings_fields_and_validation():
    s = hmpc.ControllerSettings(N_h=12, N_l=12, priority_mode="equality")
    assert s.N_h == 12 and s.priority_mode == hmpc.PriorityMode.equality
    s.validate()
    assert s.as_dict()["N_h"] == 12
    with pytest.raises(ValueError, match="dt"):
        hmpc.ControllerSettings(dt=-1.0).validate()
    with pytest.raises(TypeError, match="unexpected field 'bogus'"):
        hmpc.ControllerSettings(bogus=1)
    with pytest.raises(ValueError, match="priority_mode"):
        hmpc.ControllerSettings(priority_mode="sideways")
    text = "N_h: 6\nN_l: 6\n"
    assert hmpc.parse_controller_settings(text).N_h == 6
    with pytest.raises(ValueError, match="dt"):
        hmpc.make_controller("hmpc", hmpc.RobotModel.from_file("robots/D.yaml"),
                             hmpc.ControllerSettings(dt=0))


def test_deadline_and_planner_mode_settings_round_trip(robot_d, spiral):
    s = hmpc.ControllerSettings(step_budget=0.25, planner_mode="in_step",
                                planner_start="prediction", planner_slice_work=3)
    s.validate()
    assert (s.step_budget, s.planner_mode, s.planner_start, s.planner_slice_work) == (
        0.25, "in_step", "prediction", 3)
    d = hmpc.ControllerSettings()
    assert (d.step_budget, d.step_degrade, d.planner_mode, d.planner_start) == (
        0.5, False, "in_step", "state")
    assert d.priority_mode == hmpc.PriorityMode.inequality  # untouched by the others
    back = hmpc.parse_controller_settings(
        "step_budget: 0.25\nplanner_mode: in_step\nplanner_start: prediction\n")
    assert (back.step_budget, back.planner_mode, back.planner_start) == (
        0.25, "in_step", "prediction")
    with pytest.raises(ValueError, match="planner_mode"):
        hmpc.ControllerSettings(planner_mode="threaded")
    with pytest.raises(TypeError, match="planner_start: expected str"):
        hmpc.ControllerSettings(planner_start=1)
    with pytest.raises(ValueError, match=r"step_budget must be in \[0, 1\]"):
        hmpc.ControllerSettings(step_budget=2.0).validate()
    # A budget no step keeps: the step degrades and says so.
    c = hmpc.make_controller("hmpc", robot_d, hmpc.ControllerSettings(step_budget=1e-6, step_degrade=True))
    ref = hmpc.home_anchored_reference(robot_d, spiral)
    statuses = []
    for k in range(5):
        _, status = c.step(0.01 * k, robot_d.home, np.zeros(6), ref)
        assert c.deadline_miss
        statuses.append((status, c.deadline))
    assert (hmpc.ControlStatus.degraded, hmpc.DeadlineAction.last_plan) in statuses


def test_names_or_enums_everywhere(robot_d):
    for kind in ("hmpc", "mpc", "hqp", hmpc.ControllerKind.mpc):
        c = hmpc.make_controller(kind, robot_d)
        assert c.kind in (hmpc.ControllerKind.hmpc, hmpc.ControllerKind.mpc,
                          hmpc.ControllerKind.hqp)
    with pytest.raises(ValueError):
        hmpc.make_controller("pid", robot_d)
    with pytest.raises(ValueError):
        hmpc.make_controller("hmpc", robot_d, backend="cplex")
    o = hmpc.RunOptions(controller="hqp", plant="mujoco", backend="qpoases")
    assert (o.controller, o.plant, o.backend) == (
        hmpc.ControllerKind.hqp, hmpc.PlantKind.mujoco, hmpc.QpBackend.qpoases)
    with pytest.raises(ValueError):
        hmpc.make_plant("gazebo", robot_d, 0.01)


def test_step_reports_bad_state_as_a_status(robot_d, spiral):
    c = hmpc.make_controller("hmpc", robot_d)
    ref = hmpc.home_anchored_reference(robot_d, spiral)
    a, status = c.step(0.0, np.zeros(3), np.zeros(3), ref)
    assert status == hmpc.ControlStatus.rejected_state
    a, status = c.step(0.0, np.full(6, np.nan), np.zeros(6), ref)
    assert status == hmpc.ControlStatus.rejected_state
    assert np.all(a == 0)
    # Integer or strided input is converted, not refused.
    a, status = c.step(0.0, robot_d.home[::1].astype(np.float32), np.zeros(6, dtype=int), ref)
    assert status == hmpc.ControlStatus.ok


def test_run_options_errors_name_the_field(robot_d, spiral):
    opt = hmpc.RunOptions(disturbances=hmpc.PlantOptions(payload=1.0))
    with pytest.raises(ValueError, match="payload"):
        hmpc.run_closed_loop(robot_d, spiral, opt)
    with pytest.raises(ValueError, match="payload"):
        hmpc.check_run(robot_d, spiral, opt)


def test_type_stubs_ship_with_the_module():
    import pathlib
    stub = pathlib.Path(hmpc._hmpc.__file__).with_name("_hmpc.pyi")
    text = stub.read_text()
    for name in ("def make_controller", "class RobotModel", "def run_closed_loop",
                 "class ControllerSettings", "def step"):
        assert name in text, name
    assert pathlib.Path(hmpc.__file__).with_name("py.typed").exists()


def test_a_workspace_refuses_another_model(root, robot_d):
    other = hmpc.RobotModel.from_file(str(root / "robots/E.yaml"))
    data = hmpc.KinematicsData(robot_d)
    with pytest.raises(ValueError, match="built for robot 'morphology_D'"):
        hmpc.compute_kinematics(other, data, other.home, np.zeros(other.nv))
    with pytest.raises(ValueError, match="built for robot"):
        hmpc.compute_pose_jacobian(other, data, other.home)
    # A copy of the model is the same model.
    hmpc.compute_pose_jacobian(data.model, data, robot_d.home)


@pytest.mark.parametrize("plant", ["kinematic", "mujoco"])
def test_plant_views_survive_reset(robot_d, plant):
    p = hmpc.make_plant(plant, robot_d, 0.01)
    q, v, mq = p.q, p.v, p.measured_q
    p.step(np.full(robot_d.nv, 0.1))
    target = robot_d.home + 0.05
    p.reset(target, np.zeros(robot_d.nv))
    np.testing.assert_array_equal(q, target)
    np.testing.assert_array_equal(mq, target)
    np.testing.assert_array_equal(v, np.zeros(robot_d.nv))


def test_module_servo_measures_through_its_encoder(robot_d):
    s = hmpc.ServoSettings(profile="module")
    assert s.profile == hmpc.ServoProfile.module
    assert s.module.kp == 1000.0 and s.module.comm_delay_ticks == 1
    s.module = hmpc.ModuleServoSettings(encoder_bits=12)
    p = hmpc.make_plant("mujoco", robot_d, 0.01, servo=s)
    for _ in range(20):
        p.step(np.full(robot_d.nv, 0.3))
    counts = np.asarray(p.measured_q) / (2 * np.pi / 4096)
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-6)
    assert not np.array_equal(p.measured_q, p.q)
    assert not np.array_equal(p.measured_v, p.v)
    with pytest.raises(ValueError, match="profile"):
        hmpc.ServoSettings(profile="perfect")
    with pytest.raises(ValueError, match="module.comm_delay_ticks"):
        hmpc.make_plant("mujoco", robot_d, 0.01,
                        servo=hmpc.ServoSettings(profile="module",
                                                 module=hmpc.ModuleServoSettings(comm_delay_ticks=0)))


def test_wrong_types_name_the_field(robot_d):
    with pytest.raises(TypeError, match="dt: expected float, got str"):
        hmpc.ControllerSettings(dt="x")
    with pytest.raises(TypeError, match="N_h: expected int, got float"):
        hmpc.ControllerSettings(N_h=1.5)
    s = hmpc.ControllerSettings()
    with pytest.raises(TypeError, match="dt: expected float"):
        s.dt = "fast"
    with pytest.raises(TypeError):
        s.dt = None
    with pytest.raises(TypeError, match="controller: expected"):
        hmpc.make_controller(99, robot_d)
    with pytest.raises(TypeError, match="backend: expected"):
        hmpc.make_controller("hmpc", robot_d, backend=5)
    with pytest.raises(TypeError, match="settle_time"):
        hmpc.RunOptions(settle_time="1")


def test_run_options_are_validated_before_anything_runs(robot_d, spiral):
    for field, value in [("settle_time", -0.5), ("settle_time", float("inf")),
                         ("completion_position_tolerance", float("nan")),
                         ("completion_orientation_tolerance", -1.0),
                         ("violation_tolerance", float("nan"))]:
        opt = hmpc.RunOptions(**{field: value})
        with pytest.raises(ValueError, match=field):
            hmpc.check_run(robot_d, spiral, opt)
        with pytest.raises(ValueError, match=field):
            hmpc.run_closed_loop(robot_d, spiral, opt)
    nan_dt = hmpc.RunOptions(settings=hmpc.ControllerSettings(dt=float("nan")))
    with pytest.raises(ValueError, match="dt"):
        hmpc.check_run(robot_d, spiral, nan_dt)


def test_numbers_out_of_their_domain(robot_d, spiral):
    c = hmpc.make_controller("hmpc", robot_d)
    ref = hmpc.home_anchored_reference(robot_d, spiral)
    for t in (float("nan"), float("inf")):
        _, status = c.step(t, robot_d.home, np.zeros(6), ref)
        assert status == hmpc.ControlStatus.rejected_state
    for dt in (float("inf"), 0.0, -0.01, 1e300):
        with pytest.raises(ValueError, match="dt"):
            hmpc.make_plant("kinematic", robot_d, dt)
        with pytest.raises(ValueError, match="dt"):
            hmpc.make_plant("mujoco", robot_d, dt)
    p0, R0, _, _ = hmpc.kinematics(robot_d, robot_d.home)
    with pytest.raises(hmpc.InputError, match="not a rotation"):
        hmpc.TaskReference(spiral, p0, 5 * R0)


def test_modules_in_code_are_checked_like_a_file():
    yaw, elbow = hmpc.Module(hmpc.ModuleType.yaw), hmpc.Module(hmpc.ModuleType.elbow)
    for bad, field in [(hmpc.Module(hmpc.ModuleType.link, length=-1), "modules[1].length"),
                       (hmpc.Module(hmpc.ModuleType.link, length=1e6), "modules[1].length"),
                       (hmpc.Module(hmpc.ModuleType.link, twist_deg=float("nan"), length=0.3),
                        "modules[1].twist"),
                       (hmpc.Module(hmpc.ModuleType.bend, angle_deg=1e300), "modules[1].angle")]:
        with pytest.raises(hmpc.InputError) as e:
            hmpc.RobotModel.from_modules("bad", [yaw, bad, elbow], np.zeros(2))
        assert e.value.field == field


def test_urdf_text_errors_name_its_source(robot_d):
    with pytest.raises(hmpc.InputError, match="my_arm.urdf"):
        hmpc.RobotModel.from_urdf(robot_d.urdf, "nope", robot_d.home, source="my_arm.urdf")
    # A refusal of the model itself (here the home's size) names it too.
    with pytest.raises(hmpc.InputError, match=r"^my_arm.urdf: home: has 2 values"):
        hmpc.RobotModel.from_urdf(robot_d.urdf, robot_d.ee_frame, np.zeros(2),
                                  source="my_arm.urdf")


def test_absurd_settings_are_refused_naming_the_field():
    # An int too large for the field is a range error, not "expected int, got int".
    with pytest.raises(ValueError, match=r"^N_h must be in \[1, 200\], got 10{20}$"):
        hmpc.ControllerSettings(N_h=10**20)
    with pytest.raises(TypeError, match="N_h: expected int, got bool"):
        hmpc.ControllerSettings(N_h=True)
    for field, value, message in [
        ("velocity_weight", 1e308, r"velocity_weight must be in \[0, 1e\+06\], got 1e\+308"),
        ("position_tolerance", 1e-300, r"position_tolerance must be in \[1e-06, 1\] m"),
        ("regularisation_accel_fraction", 1e-300, r"regularisation_accel_fraction must be in"),
        ("servo_position_error", 1e308, r"servo_position_error must be in \[0, 1\] rad"),
    ]:
        s = hmpc.ControllerSettings(**{field: value})
        with pytest.raises(ValueError, match=message):
            s.validate()


def test_settings_fields_are_the_settings_file_keys():
    s = hmpc.ControllerSettings(planner_horizon=3.0, hierarchy_mode="refined", qp_hot_start=False)
    d = s.as_dict()
    assert d["planner_horizon"] == 3.0 and d["qp_hot_start"] is False
    assert d["hierarchy_mode"] == hmpc.HierarchyMode.refined
    again = hmpc.parse_controller_settings(
        "planner_horizon: 3\nhierarchy_mode: refined\nqp_hot_start: false\n")
    assert again.as_dict() == d


def test_settings_copy_and_pickle():
    import copy
    import pickle
    s = hmpc.ControllerSettings(N_h=7, N_l=7, priority_mode="equality")
    for t in (copy.copy(s), copy.deepcopy(s), pickle.loads(pickle.dumps(s))):
        assert t.as_dict() == s.as_dict()
    o = hmpc.RunOptions(plant="mujoco", settings=s, disturbances=hmpc.PlantOptions(payload=1.0))
    o2 = pickle.loads(pickle.dumps(o))
    assert o2.plant == hmpc.PlantKind.mujoco and o2.settings.N_h == 7
    assert o2.disturbances.payload == 1.0


def test_the_command_is_a_view_of_the_controller(robot_d, spiral):
    c = hmpc.make_controller("hmpc", robot_d)
    ref = hmpc.home_anchored_reference(robot_d, spiral)
    a, _ = c.step(0.0, robot_d.home, np.zeros(6), ref)
    assert np.shares_memory(a, c.command)
    first = a.copy()
    c.step(0.5, robot_d.home + 0.01, np.zeros(6), ref)
    assert not np.array_equal(a, first)  # overwritten in place, as documented


def test_shipped_data_is_found_from_anywhere(tmp_path, monkeypatch):
    import os
    monkeypatch.chdir(tmp_path)
    assert (hmpc.data_dir() / "robots" / "D.yaml").exists()
    robot = hmpc.RobotModel.from_file(hmpc.shipped_path("robots/D.yaml"))
    assert robot.nv == 6
    monkeypatch.setenv("HMPC_DATA_DIR", str(tmp_path))
    assert os.fspath(hmpc.data_dir()) == str(tmp_path)


def test_oracle_is_a_run_not_a_controller(robot_d):
    with pytest.raises(ValueError, match="not a feedback controller"):
        hmpc.make_controller("oracle", robot_d)


def test_write_errors_carry_the_file_and_errno(robot_d, tmp_path):
    task_file = tmp_path / "short.yaml"
    task_file.write_text("spiral: {radius: 0.02, pitch: 0.01, turns: 1, duration: 0.5}\n")
    run = hmpc.run_closed_loop(robot_d, hmpc.load_task(str(task_file)),
                               hmpc.RunOptions(controller="hqp"))
    blocker = tmp_path / "a_file"
    blocker.write_text("in the way\n")
    target = blocker / "run"
    with pytest.raises(hmpc.WriteError) as info:
        run.write(str(target))
    e = info.value
    assert isinstance(e, OSError)
    assert e.file == str(target) and e.filename == str(target)
    assert e.errno == errno.ENOTDIR
    assert e.strerror and e.strerror in str(e)
    assert not target.exists()
