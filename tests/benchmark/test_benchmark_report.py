"""The benchmark report's tables on made-up summaries whose answers are
counted by hand (python/benchmark_report.py)."""
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

import benchmark_report as br  # noqa: E402


def entry(by_seed, worst_mm, carried=False):
    """A runner's entry: completed per seed (None: the run failed) and the
    run maxima of the position error, mm."""
    ok = [b for b in by_seed if b is not None]
    e = {"seeds": list(range(1, len(by_seed) + 1)), "completed": sum(ok), "runs": len(ok),
         "completed_by_seed": by_seed, "errors": ["x"] * (len(by_seed) - len(ok)),
         "values": {"e_high_max": [w * 1e-3 for w in worst_mm]},
         "stats": {"e_high_max": [br.median(worst_mm) * 1e-3] * 3} if worst_mm else {}}
    if carried:
        e["carried_over"] = {"summary": "old/summary.json", "hmpc_commit": "abc"}
    return e


def case(arm, oracle_at_edge, hmpc_edge, mpc_carried=False):
    """A case with an edge (k 2) and one step slower (k 1)."""
    def speed(k, roles, oracle_ok, h):
        return {"k": k, "roles": roles, "speed": 2 ** (k / 2), "runners": {
            "oracle": entry([oracle_ok], [5.0]),
            "hmpc": entry(*h),
            "mpc": entry([True, True, True], [1.0, 2.0, 3.0], carried=mpc_carried),
            "hqp": entry([False, False, False], [50.0, 60.0, 70.0])}}
    return {"split": "training", "arm": arm, "task": "t", "edge_k": 2,
            "speeds": [speed(1, ["slower"], True, ([True, True, True], [1.0, 1.0, 1.0])),
                       speed(2, ["edge"], oracle_at_edge, hmpc_edge)]}


SUMMARY = {"conditions": {"seeds": 3}, "cases": [
    case("a", True, ([True, False, None], [4.0, 20.0])),
    case("b", True, ([True, True, False], [3.0, 6.0, 30.0])),
    # The oracle fails at c's edge: c's edge runs are not counted.
    case("c", False, ([False, False, False], [90.0, 90.0, 90.0]), mpc_carried=True),
]}


def rows(text):
    return [[c.strip() for c in l.strip("|").split("|")] for l in text.splitlines()[2:]]


def test_feasible_summary_counts_only_the_cases_the_oracle_completes():
    r = {(x[0], x[2]): x for x in rows(br.feasible_summary(SUMMARY, "training"))}
    edge = "at the edge speed"
    # a: 1 of 3 runs (one without a summary: not completed), b: 2 of 3;
    # per seed 2, 1, 0.
    assert r[(edge, "hmpc")][1:] == ["2", "hmpc", "3 of 6", "0-2", "9.00", "30.0"]
    # Medians over the cases a and b of their seeds' medians: 12 and 6 -> 9.
    assert r[(edge, "hqp")][3:] == ["0 of 6", "0", "60.0", "70.0"]
    assert r[(edge, "oracle")][3:] == ["2 of 2", "-", "5.00", "5.00"]
    # c's slower speed is counted, and its mpc entry is marked carried over.
    slower = "one ladder step slower"
    assert r[(slower, "hmpc")][1:] == ["3", "hmpc", "9 of 9", "3", "1.00", "1.00"]
    assert (slower, "mpc*") in r and (edge, "mpc") in r
    assert "old/summary.json (commit abc)" in br.carried_note(SUMMARY)


def test_feasible_summary_without_per_seed_completion_says_so():
    s = {"conditions": {"seeds": 3}, "cases": [case("a", True, ([True, True, True], [1.0, 1.0, 1.0]))]}
    for sp in s["cases"][0]["speeds"]:
        for e in sp["runners"].values():
            del e["completed_by_seed"]
    r = rows(br.feasible_summary(s, "training"))
    assert r[0][2] == "hmpc" and r[0][4] == "-"
    assert br.carried_note(s) == ""


def test_a_source_is_recorded_as_named_and_resolved(tmp_path, monkeypatch):
    import json
    import benchmark_source as bs
    monkeypatch.setattr(bs, "validate", lambda s, f: None)
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "summary.json").write_text(json.dumps({"benchmark": "hmpc benchmark"}))
    monkeypatch.chdir(tmp_path)
    s = bs.load("b")
    assert s["_shown"] == "b/summary.json" and s["_path"] == str(tmp_path / "b" / "summary.json")
    assert bs.load("b/summary.json")["_shown"] == "b/summary.json"
    (tmp_path / "link").symlink_to(tmp_path / "b")
    s = bs.load("link")
    assert s["_shown"] == "link/summary.json" and s["_path"] == str(tmp_path / "b" / "summary.json")


def test_the_servo_stability_figure_separates_the_gain_rules():
    # docs/plant.md, "The joint layer": on rand101_03 the servo's gains
    # (effective inertia) keep the damping eigenvalue under explicit Euler's
    # bound of 2 at home and over the sampled configurations, gains on
    # M_jj(home) do not; on D both do.
    import os
    import subprocess
    hmpc = os.environ.get("HMPC_CLI", str(ROOT / "build" / "apps" / "hmpc"))
    p = subprocess.run([sys.executable, str(ROOT / "scripts/servo_stability.py"), "--hmpc", hmpc,
                        "--samples", "20", str(ROOT / "results/benchmark/arms/rand101_03.yaml"),
                        str(ROOT / "robots/D.yaml")], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    ev = {line.split()[0]: [float(x) for x in line.split()[1:]] for line in p.stdout.splitlines()}
    servo_home, servo_worst, diagonal_home, _ = ev["rand101_03"]
    assert max(servo_home, servo_worst) < 2.0 < diagonal_home, ev
    assert max(ev["D"]) < 2.0, ev


def test_the_servo_stability_script_refuses_an_unreadable_arm_in_one_line(tmp_path):
    import os
    import subprocess
    hmpc = os.environ.get("HMPC_CLI", str(ROOT / "build" / "apps" / "hmpc"))
    bad = tmp_path / "bad 'arm.yaml"
    bad.write_text("home: [0\n")
    p = subprocess.run([sys.executable, str(ROOT / "scripts/servo_stability.py"), "--hmpc", hmpc,
                        str(bad)], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and p.stdout == ""
    assert len(p.stderr.strip().splitlines()) == 1 and str(bad) in p.stderr
