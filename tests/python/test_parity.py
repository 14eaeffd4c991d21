"""The bindings against the C++ program: the CLI's summary.json figures are
reproduced exactly, and a loop written in Python (controller + plant
stepped by hand) is the C++ closed loop, bit for bit."""

import json
import subprocess

import numpy as np
import pytest

import hmpc
from summary_checks import SHORT_SPIRAL, assert_mirrors

# Wall-clock figures: the only ones two runs of the same loop may differ in
# (the steps over the budget too; with step_degrade false, the default, what
# the steps do is not).
TIMING_KEYS = {"solve_time_us", "stage_time_us", "deadline_misses"}


def without_timings(summary):
    out = {k: v for k, v in summary.items() if k not in TIMING_KEYS}
    if "deadline" in out:
        out["deadline"] = {k: v for k, v in out["deadline"].items() if k != "misses"}
    return out


@pytest.mark.parametrize("plant, flags, options", [
    ("kinematic", [], {}),
    ("mujoco", ["--delay", "--noise-q", "1e-4", "--payload", "0.5"],
     {"disturbances": {"command_delay": True, "position_noise": 1e-4, "payload": 0.5}}),
])
def test_summary_equals_the_cli(tmp_path, root, cli, robot_d, spiral, plant, flags, options):
    out = tmp_path / "run"
    subprocess.run([cli, "run", "--robot", str(root / "robots/D.yaml"), "--task",
                    str(root / "tasks/spiral.yaml"), "--plant", plant, *flags, "--out",
                    str(out)], check=True, capture_output=True)
    from_cli = json.loads((out / "summary.json").read_text())
    d = options.get("disturbances", {})
    opt = hmpc.RunOptions(plant=plant, disturbances=hmpc.PlantOptions(**d))
    run = hmpc.run_closed_loop(robot_d, spiral, opt)
    ours = run.summary.as_dict()
    assert set(ours) == set(from_cli)
    assert without_timings(ours) == without_timings(from_cli)
    # Every key of the CLI's file is an attribute with its value (the
    # deadline's miss count is a wall-clock figure).
    assert_mirrors(run.summary, from_cli, skip=TIMING_KEYS | {"deadline"})
    deadline = dict(from_cli["deadline"], misses=run.summary.deadline.misses)
    assert_mirrors(run.summary.deadline, deadline, "summary.deadline")
    # The log too: the CLI writes it with 9 significant digits.
    cli_log = np.loadtxt(out / "log.csv", delimiter=",", skiprows=1)
    cols = (out / "log.csv").read_text().splitlines()[0].split(",")
    assert cols == run.columns
    keep = [i for i, c in enumerate(cols) if c != "solve_us"]
    np.testing.assert_allclose(run.log[:, keep], cli_log[:, keep], rtol=1e-8, atol=1e-300)


def test_oracle_summary_equals_the_cli(tmp_path, root, cli, robot_d):
    task = tmp_path / "short.yaml"
    task.write_text(SHORT_SPIRAL)
    out = tmp_path / "run"
    subprocess.run([cli, "run", "--robot", str(root / "robots/D.yaml"), "--task", str(task),
                    "--controller", "oracle", "--out", str(out)], check=True, capture_output=True)
    from_cli = json.loads((out / "summary.json").read_text())
    run = hmpc.run_closed_loop(robot_d, hmpc.load_task(str(task)),
                               hmpc.RunOptions(controller="oracle"))
    # The plan's wall time differs between two plannings, as the step times do.
    skip = TIMING_KEYS | {"oracle", "deadline"}
    assert without_timings(run.summary.as_dict()).keys() == without_timings(from_cli).keys()
    assert_mirrors(run.summary, from_cli, skip=skip)
    oracle = dict(from_cli["oracle"], plan_seconds=run.summary.oracle.plan_seconds)
    assert_mirrors(run.summary.oracle, oracle, "summary.oracle")


@pytest.mark.parametrize("plant", ["kinematic", "mujoco"])
def test_python_loop_is_the_cpp_loop(robot_d, spiral, plant):
    run = hmpc.run_closed_loop(robot_d, spiral, hmpc.RunOptions(plant=plant))
    settings = hmpc.ControllerSettings()
    controller = hmpc.make_controller("hmpc", robot_d, settings)
    p = hmpc.make_plant(plant, robot_d, settings.dt)
    if p.has_dynamics:
        # What run_closed_loop tells the controller: the servo's stated error.
        settings.servo_position_error = p.stated_position_error
        settings.servo_velocity_error = p.stated_velocity_error
        controller = hmpc.make_controller("hmpc", robot_d, settings)
    ref = hmpc.home_anchored_reference(robot_d, spiral)
    nv = robot_d.nv
    q_log = np.empty((run.steps, nv))
    qdd_log = np.empty((run.steps, nv))
    for k in range(run.steps):
        q_log[k] = p.q
        a, status = controller.step(k * settings.dt, p.measured_q, p.measured_v, ref)
        assert status != hmpc.ControlStatus.rejected_state
        qdd_log[k] = a
        p.step(a)
    q_cpp = np.column_stack([run.column(f"q_{j}") for j in range(nv)])
    qdd_cpp = np.column_stack([run.column(f"qdd_{j}") for j in range(nv)])
    np.testing.assert_array_equal(q_log, q_cpp)
    np.testing.assert_array_equal(qdd_log, qdd_cpp)
