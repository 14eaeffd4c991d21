"""make results-doc on the committed result files regenerates
docs/results.md and the generated parts of docs/benchmark.md,
tuning.md, performance.md (its two blocks: the perf_pairs tables and the
deadline table) and plant.md (its two blocks: the servo table and the noise
table) with no
difference: the docs' figures are the files', not typed."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_results_doc_regenerates_the_committed_docs(tmp_path):
    bench = tmp_path / "benchmark.md"
    bench.write_text((ROOT / "docs" / "benchmark.md").read_text())
    tuning = tmp_path / "tuning.md"
    tuning.write_text((ROOT / "docs" / "tuning.md").read_text())
    perf = tmp_path / "performance.md"
    perf.write_text((ROOT / "docs" / "performance.md").read_text())
    plant = tmp_path / "plant.md"
    plant.write_text((ROOT / "docs" / "plant.md").read_text())
    res = tmp_path / "results.md"
    p = subprocess.run([sys.executable, str(ROOT / "python" / "results_doc.py"),
                        "--results", str(ROOT / "results"), "--results-md", str(res),
                        "--benchmark-md", str(bench), "--tuning-md", str(tuning),
                        "--performance-md", str(perf), "--plant-md", str(plant)],
                       capture_output=True, text=True, timeout=100)
    assert p.returncode == 0, p.stderr
    for got, committed in ((res, ROOT / "docs" / "results.md"), (bench, ROOT / "docs" / "benchmark.md"),
                           (tuning, ROOT / "docs" / "tuning.md"),
                           (perf, ROOT / "docs" / "performance.md"),
                           (plant, ROOT / "docs" / "plant.md")):
        assert got.read_text() == committed.read_text(), (
            f"{committed.relative_to(ROOT)} differs from what `make results-doc` makes of results/: "
            "run make results-doc and commit both")


def test_the_doc_s_sources_are_tracked_by_git():
    # A clean clone has them: each file results_doc reads is committed.
    p = subprocess.run(["git", "-C", str(ROOT), "ls-files", "results"], capture_output=True, text=True)
    if p.returncode != 0:
        return  # not a git checkout (an installed copy)
    tracked = set(p.stdout.split())
    for f in ["results/machine.json", "results/compare/summary.json",
              "results/benchmark/summary.json", "results/benchmark_quick/summary.json",
              "results/tune/hmpc/tune.json", "results/tune/mpc/tune.json", "results/tune/hqp/tune.json",
              "results/perf/round2_D.json", "results/perf/round2_D_planner_off.json",
              "results/servo/ideal/summary.json", "results/servo/module/summary.json",
              "results/noise/summary.json", "results/noise/settings/measured.yaml",
              "results/noise/settings/command.yaml", "results/deadline/settings/sliced.yaml"]:
        assert f in tracked, f"{f} is not committed"
    assert any(f.startswith("results/robots/") and f.endswith(".json") for f in tracked)


def test_an_edges_folder_that_is_not_an_edges_run_is_named_not_shown(tmp_path):
    import shutil
    sys.path.insert(0, str(ROOT / "python"))
    import results_doc
    (tmp_path / "edges" / "plain").mkdir(parents=True)
    shutil.copy(ROOT / "results/benchmark/summary.json", tmp_path / "edges/plain/summary.json")
    text = "\n".join(results_doc.edge_variants_section(tmp_path))
    assert "results/edges/plain/summary.json is not an `hmpc benchmark --edges` output" in text
    assert "| hmpc |" not in text
    assert results_doc.edge_variants_section(tmp_path / "nothing") == []


def test_a_doc_with_two_generated_blocks_has_each_replaced_alone():
    sys.path.insert(0, str(ROOT / "python"))
    import pytest
    import results_doc
    b0, e0 = results_doc.markers()
    b1, e1 = results_doc.markers("noise-table")
    assert b0 not in b1 and e0 not in e1 and b1 not in b0 and e1 not in e0
    text = f"a\n{b1}\nold noise\n{e1}\nb\n{b0}\nold servo\n{e0}\nc\n"
    one = results_doc.replace_generated(text, f"{b0}\nnew servo\n{e0}")
    assert one == f"a\n{b1}\nold noise\n{e1}\nb\n{b0}\nnew servo\n{e0}\nc\n"
    two = results_doc.replace_generated(one, f"{b1}\nnew noise\n{e1}", "noise-table")
    assert two == f"a\n{b1}\nnew noise\n{e1}\nb\n{b0}\nnew servo\n{e0}\nc\n"
    for bad in (f"{b0}\nx\n", f"{e0}\n{b0}\n", f"{b0}\n{e0}\n{b0}\n{e0}\n"):
        with pytest.raises(SystemExit):
            results_doc.replace_generated(bad, "y")
    with pytest.raises(SystemExit):  # a named block needs its own markers
        results_doc.replace_generated(text.replace(b1, ""), "y", "noise-table")
    # plant.md holds both
    plant = (ROOT / "docs" / "plant.md").read_text()
    assert plant.count(b0) == plant.count(b1) == 1


def test_the_noise_table_s_verdicts_are_computed_from_the_ranges(tmp_path):
    # command against measured: lower / higher where the seeds' ranges do not
    # overlap, "-" where they do; per condition and split, the counts.
    import json
    sys.path.insert(0, str(ROOT / "python"))
    import results_doc

    def run(robot, ctl, median):
        return {"robot": robot, "controller": ctl, "completed": True,
                "position_error_m": {"median": median, "p95": 2 * median, "max": 3 * median},
                "orientation_error_rad_median": 0.01,
                "joint_limit_violations": {"position": 0, "velocity": 1, "acceleration": 0}}

    medians = {("measured", 1): (50e-6, 50e-6, 50e-6), ("measured", 2): (52e-6, 40e-6, 60e-6),
               ("command", 1): (40e-6, 60e-6, 55e-6), ("command", 2): (42e-6, 62e-6, 45e-6)}
    compares = [{"condition": "benchmark", "source": src, "split": "training", "seed": seed,
                 "runs": [run("A", c, m) for c, m in zip(("hmpc", "mpc", "hqp"), ms)]}
                for (src, seed), ms in medians.items()]
    s = {"sources": {"measured": "m.yaml", "command": "c.yaml"}, "controllers": ["hmpc", "mpc", "hqp"],
         "task": "tasks/spiral.yaml", "machine": {}, "date": "d", "wall_seconds": 1, "jobs": 1,
         "conditions": {"benchmark": "--plant mujoco"},
         "splits": {"training": {"robots": ["robots/A.yaml"], "seeds": [1, 2]}}, "compares": compares}
    (tmp_path / "noise").mkdir()
    (tmp_path / "noise" / "summary.json").write_text(json.dumps(s))
    text = results_doc.plant_noise_generated(tmp_path)
    assert "| A | hmpc | 50.0-52.0 | 40.0-42.0 | 10.0 | 10.0 | 2/2 | 2/2 | 2 | 2 | **lower** |" in text
    assert "| A | mpc | 40.0-50.0 | 60.0-62.0 | - | - | 2/2 | 2/2 | 2 | 2 | **higher** |" in text
    assert "| A | hqp | 50.0-60.0 | 45.0-55.0 | - | - | 2/2 | 2/2 | 2 | 2 | - |" in text
    assert ("of 3 arm and controller pairs: lower on 1 (A hmpc); higher on 1 (A mpc); "
            "not different outside the spread on 1 (A hqp).") in text
    # hmpc against the baseline of lower median: measured, mpc (40-50)
    # overlaps hmpc (50-52); command, hqp (45-55, median 50 < mpc's 61) is
    # above hmpc (40-42).
    assert ("benchmark conditions, training, `measured`: A not different (50.0-52.0 against "
            "mpc's 40.0-50.0 um).") in text
    assert ("benchmark conditions, training, `command`: A better (40.0-42.0 against hqp's "
            "45.0-55.0 um).") in text
    assert "Not measured yet" in results_doc.plant_noise_generated(tmp_path / "nothing")


# A stand-in `hmpc compare`: each run's median position error is
# (seed + 10 if command) um, every step within 1 cm; each call appends its
# arguments to calls.
FAKE_COMPARE = """import json, os, sys
a = sys.argv[1:]
with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "calls"), "a") as f:
    f.write(" ".join(a) + "\\n")
out = a[a.index("--out") + 1]
seed = int(a[a.index("--seed") + 1])
cmd = "command" in a[a.index("--settings") + 1]
robots = a[a.index("--robots") + 1:a.index("--controllers")]
ctls = a[a.index("--controllers") + 1:a.index("--task")]
def summ(r, c):
    m = (seed + (10 if cmd else 0)) * 1e-6
    return {"completed": True, "position_error_m": {"norm": {"median": m, "p95": m, "max": m}},
            "orientation_error_rad": {"norm": {"median": 0.01}},
            "joint_limit_violations": {"position": 0, "velocity": 0, "acceleration": 0},
            "fallbacks": 0, "steps": 3001, "plant": "mujoco", "servo": "ideal",
            "disturbances": {"seed": seed}}
os.makedirs(os.path.join(out, "x"), exist_ok=True)
open(os.path.join(out, "x", "log.csv"), "w").write("big")
json.dump({"task": "spiral", "tuned_settings": {c: None for c in ctls},
           "runs": [{"robot": os.path.basename(r)[:-5], "controller": c, "summary": summ(r, c)}
                    for r in robots for c in ctls]}, open(os.path.join(out, "summary.json"), "w"))
"""


def test_noise_table_runs_every_compare_keeps_only_the_summary(tmp_path):
    import json
    import stat
    (tmp_path / "fake.py").write_text(FAKE_COMPARE)
    fake = tmp_path / "hmpc"
    fake.write_text(f"#!/bin/sh\nexec '{sys.executable}' '{tmp_path / 'fake.py'}' \"$@\"\n")
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    out, work = tmp_path / "res" / "noise" / "summary.json", tmp_path / "work"
    p = subprocess.run([sys.executable, str(ROOT / "python" / "noise_table.py"), "--hmpc", str(fake),
                        "--out", str(out), "--work", str(work)],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    calls = (tmp_path / "calls").read_text().splitlines()
    assert len(calls) == 2 * 2 * 6  # conditions x sources x (3 seeds x 2 splits)
    assert all(c.startswith("compare --robots") and "--tuned none --no-report" in c for c in calls)
    assert sum("--servo module --noise-q 1e-5 --noise-v 1e-4 --model-error 0.1" in c
               for c in calls) == 12
    assert sum("--noise-q 1e-4 --noise-v 1e-3" in c and "--servo" not in c for c in calls) == 12
    assert not work.exists()  # the compares' folders (logs) are not kept
    j = json.loads(out.read_text())
    assert len(j["compares"]) == 24 and j["jobs"] == 2
    assert {(c["split"], c["seed"]) for c in j["compares"]} == {
        ("training", 1), ("training", 2), ("training", 3),
        ("heldout", 4), ("heldout", 5), ("heldout", 6)}
    text = results_doc_block(tmp_path / "res")
    assert "| ideal servo, noise | held out | panda | hqp | 4.00-6.00 | 14.0-16.0 |" in text
    assert "of 6 arm and controller pairs: higher on 6" in text


def results_doc_block(results):
    sys.path.insert(0, str(ROOT / "python"))
    import results_doc
    return results_doc.plant_noise_generated(results)


def test_the_velocity_source_edge_table_counts_over_the_runs_both_complete(tmp_path):
    # One training case, edge and one step slower, 2 seeds: completions per
    # seed, the errors' medians over the runs both settings complete only,
    # cases the oracle does not complete left out.
    import json
    sys.path.insert(0, str(ROOT / "python"))
    import results_doc

    def runner(done, med, worst, viol=(0, 0)):
        return {"runs": 2, "completed": sum(done), "completed_by_seed": list(done),
                "values": {"e_high_median": list(med), "e_high_max": list(worst),
                           "violations": list(viol)}}

    def summary(hmpc_edge, hmpc_slow, oracle_slow=1):
        other = runner((1, 1), (1e-3, 1e-3), (2e-3, 2e-3))
        speeds = [{"k": 2, "runners": {"oracle": {"completed": 1}, "hmpc": hmpc_edge,
                                        "mpc": other, "hqp": other}},
                  {"k": 1, "runners": {"oracle": {"completed": oracle_slow}, "hmpc": hmpc_slow,
                                        "mpc": other, "hqp": other}}]
        return {"cases": [{"split": "training", "arm": "A", "task": "spiral", "edge_k": 2,
                           "speeds": speeds}]}

    command = summary(runner((1, 1), (1e-3, 3e-3), (5e-3, 7e-3), (0, 1)),
                      runner((1, 0), (1e-3, 9e-3), (1e-3, 9e-3)), oracle_slow=0)
    measured = summary(runner((0, 1), (4e-3, 2e-3), (8e-3, 4e-3)),
                       runner((1, 1), (1e-3, 1e-3), (1e-3, 1e-3)))
    for name, s in (("benchmark", command), ("edges/velocity_measured", measured),
                    ("edges/velocity_command", command)):
        (tmp_path / name).mkdir(parents=True)
        (tmp_path / name / "summary.json").write_text(json.dumps(s))
    text = results_doc.plant_velocity_edges_generated(tmp_path)
    # Edge: command completes 2 (1 per seed), measured 1 (0-1); both
    # complete seed 1 only: run medians 3 against 2 mm, worst 7 against 4.
    assert ("| hmpc | Training split | edge | 2 of 2 (1-1) | 1 of 2 (0-1) | 1 | 3.00 | 2.00 | "
            "7.00 | 4.00 | 1 | 0 |") in text
    # One step slower: the oracle completes nothing there, so no row.
    assert "| hmpc | Training split | one step slower |" not in text
    assert "Not measured yet" in results_doc.plant_velocity_edges_generated(tmp_path / "none")
