"""python/deadline_table.py against a stand-in hmpc (every command run as
documented, only the figures kept, the scratch folder removed), and the
met / not met of docs/performance.md's deadline-table block computed from
the figures (python/results_doc.py)."""
import json
import stat
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

import results_doc  # noqa: E402

# A stand-in hmpc: bench, sweep and run write what the real ones write, as
# far as deadline_table.py reads it (field names as in apps/cmd_bench.cpp,
# src/io/results.cpp, src/io/run_files.cpp); hmpc's step takes 100 us
# (in_step) or 120 us (sliced) at the median, mpc 40 us; sweep arm i has
# median 100 us, p99 250 us, max 100 * (i + 1) us; each call appends its
# arguments to calls.
FAKE = """import json, os, sys
a = sys.argv[1:]
with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "calls"), "a") as f:
    f.write(" ".join(a) + "\\n")
def arg(k):
    return a[a.index(k) + 1]
sliced = "--settings" in a and "sliced" in arg("--settings")
def stats(med, ratio_p99, ratio_max, steps=3001, misses=0):
    return {"median_us": med, "p99_us": med * ratio_p99, "p999_us": med * ratio_max * 0.9,
            "max_us": med * ratio_max, "steps": steps, "fallbacks": 0, "deadline_misses": misses}
if a[0] == "bench":
    h = 120.0 if sliced else 100.0
    res = {"hmpc": stats(h, 2.5, 5.0), "mpc": stats(40.0, 2.0, 4.0), "hqp": stats(8.0, 2.0, 3.0),
           "hmpc_reinit": stats(4000.0, 1.5, 2.0, steps=301)}
    json.dump({"robot": "morphology_D", "dof": 6, "task": "spiral", "qp_backend": "dual_active_set",
               "plant": "kinematic", "servo": "none", "reinit_stride": 10, "results": res,
               "stage_median_us": {}, "stage_us": {}}, open(arg("--json"), "w"))
elif a[0] == "sweep":
    n = int(arg("--count"))
    out = arg("--out")
    os.makedirs(out, exist_ok=True)
    arms = [{"index": i, "dof": 4 + i % 4, "completed": i != 1,
             "class": "completed" if i != 1 else "not_completed", "errors": {}} for i in range(n)]
    timing = [{"index": i, "solve_time_us": {"median": 100.0, "p99": 250.0, "max": 100.0 * (i + 1)}}
              for i in range(n)]
    json.dump({"arms": arms, "count": n, "seed": int(arg("--seed")), "task": "spiral_scaled",
               "plant": "kinematic", "controller": "hmpc", "completed": n - 1, "ran_to_end": n,
               "joint_limit_violations": 0, "fallbacks": 0,
               "timing": {"arms": timing, "deadline_misses": 2}},
              open(os.path.join(out, "summary.json"), "w"))
elif a[0] == "run":
    out = arg("--out")
    os.makedirs(out, exist_ok=True)
    open(os.path.join(out, "log.csv"), "w").write("big")
    panda = "panda" in arg("--robot")
    json.dump({"robot": "panda" if panda else "morphology_D", "steps": 30001, "dt": 0.001,
               "plant": "mujoco", "servo": "ideal", "completed": True, "ran_to_end": True,
               "joint_limit_violations": {"position": 0, "velocity": 0, "acceleration": 0,
                                          "worst_excess": {}},
               "deadline_misses": 3 if panda else 0,
               "deadline": {"budget_s": 0.0005, "misses": 3 if panda else 0,
                            "degraded": {"last_plan": 1, "skipped_low_level": 2},
                            "planner_deferred": 4},
               "fallbacks": 0,
               "solve_time_us": {"median": 90.0, "p99": 200.0, "p999": 300.0, "max": 400.0},
               "position_error_m": {"norm": {"median": 0.0005, "max": 0.002, "p95": 0.001}}},
              open(os.path.join(out, "summary.json"), "w"))
else:
    sys.exit(2)
"""


def fake_hmpc(tmp_path):
    (tmp_path / "fake.py").write_text(FAKE)
    fake = tmp_path / "hmpc"
    fake.write_text(f"#!/bin/sh\nexec '{sys.executable}' '{tmp_path / 'fake.py'}' \"$@\"\n")
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    return fake


def deadline_table(*args):
    return subprocess.run([sys.executable, str(ROOT / "python" / "deadline_table.py"), *args],
                          capture_output=True, text=True, timeout=60)


def test_deadline_table_runs_every_command_and_keeps_only_the_figures(tmp_path):
    fake = fake_hmpc(tmp_path)
    out, work = tmp_path / "res" / "deadline" / "summary.json", tmp_path / "work"
    p = deadline_table("--hmpc", str(fake), "--out", str(out), "--work", str(work))
    assert p.returncode == 0, p.stderr
    calls = (tmp_path / "calls").read_text().splitlines()
    S = "results/deadline/settings/sliced.yaml"
    assert calls == [
        f"bench --robot robots/D.yaml --json {work}/bench_in_step.json",
        f"bench --robot robots/D.yaml --settings {S} --json {work}/bench_sliced.json",
        f"sweep --count 100 --seed 21 --settings {S} --out {work}/sweep",
        f"run --robot robots/D.yaml --task tasks/spiral.yaml --settings settings/1khz.yaml "
        f"--plant mujoco --out {work}/khz_D",
        f"run --robot robots/panda.yaml --task tasks/spiral.yaml --settings settings/1khz.yaml "
        f"--plant mujoco --out {work}/khz_panda"]
    assert (ROOT / S).read_text() == "planner_mode: sliced\n"
    assert not work.exists()  # the runs' folders (logs) are not kept
    j = json.loads(out.read_text())
    assert list(j["parts"]) == ["bench", "sweep", "khz"]
    for part in j["parts"].values():
        assert {"date", "machine", "commit", "dirty", "load_average_end", "wall_seconds"} <= set(part)
        assert "load_average_at_start" in part["machine"] and part["smoke"] is False
    b = j["parts"]["bench"]
    assert [r["mode"] for r in b["runs"]] == ["in_step", "sliced"]
    assert b["runs"][1]["command"] == f"{fake} {calls[1]}"
    assert b["runs"][0]["results"]["hmpc"]["p999_us"] == pytest.approx(450.0)
    sw = j["parts"]["sweep"]
    assert sw["count"] == 100 and sw["completed"] == 99 and sw["deadline_misses"] == 2
    assert len(sw["arms"]) == 100 and sw["arms"][7] == {
        "index": 7, "dof": 7, "completed": True, "class": "completed",
        "median_us": 100.0, "p99_us": 250.0, "max_us": 800.0}
    d = sw["derived"]
    assert d["p99_over_median"]["median"] == pytest.approx(2.5)
    assert d["max_over_median"]["median"] == pytest.approx(50.5)  # arms 49 and 50: 50x, 51x
    assert d["arms_max_within"] == 20  # max 100..2000 us: arms 0-19
    assert d["worst_arm"]["index"] == 99 and d["worst_arm"]["max_over_median"] == pytest.approx(100)
    k = j["parts"]["khz"]["runs"]
    assert [r["robot"] for r in k] == ["robots/D.yaml", "robots/panda.yaml"]
    assert k[1]["deadline_misses"] == 3 and k[1]["degraded"] == {"last_plan": 1, "skipped_low_level": 2}
    assert k[0]["planner_deferred"] == 4 and k[0]["step_time_us"]["p999"] == 300.0
    assert k[0]["position_error_m"] == {"median": 0.0005, "max": 0.002}
    assert len(out.read_text()) < 50000  # the figures only: a 1 kHz run's log.csv is megabytes

    text = results_doc.performance_deadline_generated(tmp_path / "res")
    assert "| in_step | hmpc | 3001 | 100 | 250 | 450 | 500 | 2.50 | 5.00 | 0 | 0 |" in text
    assert "| D | 30001 | yes | 0 / 0 / 0 | 0 | 1 | 2 | 4 | 90.0 | 200 | 300 | 400 | 0.500 | 2.00 |" in text
    assert "| 1 kHz, the Panda: deadline misses = 0 | 3 | **not met** |" in text
    assert "every arm's max <= 20 x its median | 20 of 100 (worst: arm 99, 100x) | **not met** |" in text
    assert "Not measured yet" not in text

    # --only: that part re-run, the others carried over as they were
    (tmp_path / "calls").unlink()
    p = deadline_table("--hmpc", str(fake), "--out", str(out), "--work", str(work), "--only", "khz")
    assert p.returncode == 0, p.stderr
    assert all(c.startswith("run ") for c in (tmp_path / "calls").read_text().splitlines())
    j2 = json.loads(out.read_text())
    assert j2["parts"]["bench"] == j["parts"]["bench"] and j2["parts"]["sweep"] == j["parts"]["sweep"]


def test_deadline_table_refuses_a_smoke_run_into_the_committed_file(tmp_path):
    p = deadline_table("--hmpc", str(fake_hmpc(tmp_path)), "--smoke")
    assert p.returncode == 2 and "--smoke needs an --out" in p.stderr
    assert not (tmp_path / "calls").exists()


def synthetic(ok):
    """A results/deadline/summary.json whose figures meet every target of
    issue #32 (ok) or miss each one."""
    def st(med, p99, mx):
        return {"median_us": med, "p99_us": p99, "p999_us": mx, "max_us": mx, "steps": 3001,
                "fallbacks": 0, "deadline_misses": 0}
    cond = {"date": "2026-12-25 20:00 UTC", "commit": "0123456789ab", "dirty": not ok,
            "machine": {"cpu": "AMD EPYC", "cores": 2, "os": "Linux", "load_average_at_start": [0.1]},
            "load_average_end": [0.2], "wall_seconds": 10.0, "hmpc": "build/apps/hmpc",
            "smoke": False}
    # ok: p99/median 3 and max/median 6 exactly (the bound is met), hmpc/mpc 2.5
    hmpc = st(100.0, 300.0, 600.0) if ok else st(100.0, 301.0, 601.0)
    mpc = st(40.0, 80.0, 100.0) if ok else st(39.0, 80.0, 100.0)
    bench = {**cond, "runs": [{"mode": m, "command": f"build/apps/hmpc bench {m}",
                               "plant": "kinematic", "task": "spiral", "qp_backend": "dual_active_set",
                               "results": {"hmpc": hmpc, "mpc": mpc}} for m in ("in_step", "sliced")]}
    arms = [{"index": i, "dof": 6, "completed": True, "class": "completed", "median_us": 100.0,
             "p99_us": 300.0 if ok else 310.0, "max_us": 2000.0 if ok or i else 2001.0}
            for i in range(100)]
    sys.path.insert(0, str(ROOT / "python"))
    import deadline_table
    sweep = {**cond, "command": "build/apps/hmpc sweep", "count": 100, "seed": 21, "completed": 100,
             "deadline_misses": 0, "joint_limit_violations": 0, "fallbacks": 0, "arms": arms,
             "derived": deadline_table.sweep_derived(arms)}
    khz = {**cond, "runs": [{"robot": f"robots/{r}.yaml", "command": f"build/apps/hmpc run {r}",
                             "steps": 30001, "plant": "mujoco", "servo": "ideal",
                             "completed": ok, "deadline_misses": 0 if ok else 1,
                             "joint_limit_violations": {"position": 0, "velocity": 0 if ok else 2,
                                                        "acceleration": 0},
                             "degraded": {"last_plan": 0, "skipped_low_level": 0},
                             "planner_deferred": 0,
                             "step_time_us": {"median": 90, "p99": 200, "p999": 300, "max": 400},
                             "position_error_m": {"median": 5e-4, "max": 2e-3}}
                            for r in ("D", "panda")]}
    return {"script": "python/deadline_table.py",
            "settings_sliced": "results/deadline/settings/sliced.yaml",
            "parts": {"bench": bench, "sweep": sweep, "khz": khz}}


@pytest.mark.parametrize("ok", [True, False])
def test_the_deadline_block_s_met_or_not_met_follow_from_the_figures(tmp_path, ok):
    (tmp_path / "deadline").mkdir()
    (tmp_path / "deadline" / "summary.json").write_text(json.dumps(synthetic(ok)))
    checks = results_doc.deadline_checks(synthetic(ok))
    assert len(checks) == 3 * 2 + 2 + 3 * 2
    assert all(v is ok for _, _, v in checks), [c for c in checks if c[2] is not ok]
    text = results_doc.performance_deadline_generated(tmp_path)
    verdict = "met" if ok else "**not met**"
    for target in ("D, `planner_mode: in_step`: hmpc p99 / median <= 3",
                   "D, `planner_mode: sliced`: hmpc max / median <= 6",
                   "D, `planner_mode: sliced`: hmpc median / mpc median <= 2.5",
                   "100 random arms of seed 21, sliced: every arm's max <= 20 x its median",
                   "the median over the arms of p99 / median <= 3",
                   "1 kHz, D: deadline misses = 0", "1 kHz, the Panda: completed",
                   "1 kHz, the Panda: no joint-limit violation"):
        line = next(ln for ln in text.splitlines() if target in ln)
        assert line.endswith(f"| {verdict} |"), line
    assert ("100 of 100 (worst: arm 0, 20.0x)" if ok else "99 of 100 (worst: arm 0, 20.0x)") in text
    assert "load average 0.1 at the start and 0.2 at the end" in text
    assert ("with uncommitted changes" in text) is (not ok)
    assert "`hmpc bench in_step`" in text  # the binary named as hmpc


def test_the_deadline_block_says_what_was_not_measured(tmp_path):
    text = results_doc.performance_deadline_generated(tmp_path / "nothing")
    assert "Not measured yet: make deadline-table." in text
    s = synthetic(True)
    del s["parts"]["sweep"], s["parts"]["khz"]
    (tmp_path / "deadline").mkdir()
    (tmp_path / "deadline" / "summary.json").write_text(json.dumps(s))
    text = results_doc.performance_deadline_generated(tmp_path)
    assert "python/deadline_table.py --only sweep" in text and "--only khz" in text
    assert all(v is None for w, _, v in results_doc.deadline_checks(s) if "D, `" not in w)
    assert "| 1 kHz, D: deadline misses = 0 | - | not measured |" in text
    b0, e0 = results_doc.markers()
    b1, e1 = results_doc.markers(results_doc.DEADLINE)
    perf = (ROOT / "docs" / "performance.md").read_text()
    assert perf.count(b0) == perf.count(b1) == perf.count(e1) == 1
