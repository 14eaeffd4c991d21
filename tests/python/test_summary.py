"""RunSummary: summary.json's figures as typed, read-only records. Every key
of the file is an attribute path with the file's value, as_dict() is the
file's dict, and the records copy and pickle."""

import copy
import json
import pickle

import pytest

import hmpc
from summary_checks import SHORT_SPIRAL, assert_mirrors, record_attributes

# Two phases with a gripper event each: phases, gripper_events, the grasp and
# place errors and the carried object all have entries.
SHORT_PICK = """\
name: short_pick
frame: start
max_velocity: 0.1
max_acceleration: 0.5
phases:
  - name: grasp
    target: {position: [0.01, 0.0, 0.0]}
    priorities: {high: [x, y, z], low: [rx, ry, rz]}
    gripper: close
  - name: carry
    target: {position: [0.01, 0.01, 0.0]}
    priorities: {high: [x, y, z, rx, ry], low: [rz]}
    gripper: open
"""

# name -> (task text, RunOptions fields)
RUNS = {
    "kinematic": (SHORT_SPIRAL, {}),
    "mujoco": (SHORT_SPIRAL, {"plant": "mujoco", "disturbances": hmpc.PlantOptions(
        command_delay=True, position_noise=1e-4, payload=0.5)}),
    "oracle": (SHORT_SPIRAL, {"controller": "oracle"}),
    "pick": (SHORT_PICK, {}),
}


@pytest.fixture(scope="module", params=sorted(RUNS))
def run(request, tmp_path_factory, robot_d):
    text, fields = RUNS[request.param]
    task_file = tmp_path_factory.mktemp("task") / "task.yaml"
    task_file.write_text(text)
    return hmpc.run_closed_loop(robot_d, hmpc.load_task(str(task_file)),
                                hmpc.RunOptions(**fields))


def test_as_dict_is_the_summary_json(run):
    s = run.summary
    assert isinstance(s, hmpc.RunSummary)
    assert json.loads(run.summary_json()) == s.as_dict()


def test_every_key_is_an_attribute_with_its_value(run):
    s = run.summary
    assert_mirrors(s, json.loads(run.summary_json()))
    assert s.position_error_m.norm.median == s.as_dict()["position_error_m"]["norm"]["median"]
    assert isinstance(s.position_error_m, hmpc.AxisStats)
    assert isinstance(s.position_error_m.norm, hmpc.Stats)


def test_what_each_run_exercises(run):
    s = run.summary
    if s.controller == "oracle":
        assert isinstance(s.oracle, hmpc.PlanInfo) and s.oracle.iterations > 0
    else:
        assert s.oracle is None and "oracle" not in s.as_dict()
    if s.plant == "mujoco":
        assert s.torque.max_ratio > 0
        assert all(isinstance(x, float) for x in s.torque.effort_limit_Nm)
        assert s.disturbances.delay and s.disturbances.payload_kg == 0.5
    else:
        assert s.torque.effort_limit_Nm == [None] * s.dof  # unbounded
    if s.task == "short_pick":
        assert [p.name for p in s.phases] == ["grasp", "carry"]
        assert [e.event for e in s.gripper_events] == ["close", "open"]
        assert isinstance(s.grasp_position_error_m, float)
        assert s.object.held_steps > 0
    else:
        assert s.grasp_position_error_m is None and s.gripper_events == []
    assert isinstance(s.phases[0], hmpc.PhaseSummary)


def test_records_are_read_only(run):
    s = run.summary
    with pytest.raises(AttributeError):
        s.steps = 1
    with pytest.raises(AttributeError):
        s.position_error_m.norm.median = 0.0
    with pytest.raises(TypeError):
        hmpc.RunSummary()


def test_copy_deepcopy_and_pickle(run):
    s = run.summary
    for t in (copy.copy(s), copy.deepcopy(s), pickle.loads(pickle.dumps(s))):
        assert type(t) is hmpc.RunSummary
        assert t.as_dict() == s.as_dict()
    st = pickle.loads(pickle.dumps(s.position_error_m.x))
    assert st.as_dict() == s.position_error_m.x.as_dict()


def test_item_access_is_deprecated_but_works(run):
    s = run.summary
    with pytest.warns(DeprecationWarning, match="attribute"):
        assert s["position_error_m"]["norm"]["median"] == s.position_error_m.norm.median
    with pytest.warns(DeprecationWarning), pytest.raises(KeyError):
        s["no_such_key"]


def test_fallback_counts_by_reason(run):
    s = run.summary
    names = {r.name for r in hmpc.FallbackReason} - {"none"}
    assert record_attributes(s.fallback_reasons) == names
    listed = s.fallback_reasons.as_dict()
    assert listed == {k: getattr(s.fallback_reasons, k) for k in names
                      if getattr(s.fallback_reasons, k)}
    assert sum(listed.values()) <= s.fallbacks


def test_stubs_name_the_records():
    import pathlib
    text = pathlib.Path(hmpc._hmpc.__file__).with_name("_hmpc.pyi").read_text()
    for name in ("class RunSummary", "class Stats", "class AxisStats", "class PhaseSummary",
                 "def summary(self) -> RunSummary"):
        assert name in text, name
