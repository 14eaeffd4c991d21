"""hmpc benchmark end to end through this build's CLI (HMPC_CLI): its bad
input (exit 2 with one line naming the flag or file), a tiny benchmark
(one arm and one short task per split, 2 seeds: a fraction of a second of
work per run) and what it writes, and SIGTERM / SIGINT leaving no output."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HMPC = os.environ.get("HMPC_CLI", str(ROOT / "build" / "apps" / "hmpc"))

# Two short tasks (about 1 s and 2 s as written): 2 cm moves.
SHORT_A = """name: short_a
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.05
max_acceleration: 0.1
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.02, 0.0, 0.0], rpy: [0, 0, 0.05]}
"""
SHORT_B = """name: short_b
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.05
max_acceleration: 0.1
waypoints:
  - {position: [0.003, 0, 0]}
  - {position: [0.003, 0.02, 0.0]}
  - {position: [0.003, 0.0, 0.0]}
"""


def splits_file(tmp, training_robot="robots/D.yaml", heldout_robot="robots/A.yaml", extra=""):
    (tmp / "short_a.yaml").write_text(SHORT_A)
    (tmp / "short_b.yaml").write_text(SHORT_B)
    p = tmp / "splits.yaml"
    p.write_text(f"training: {{robots: [{training_robot}], tasks: [{tmp / 'short_a.yaml'}]}}\n"
                 f"heldout: {{robots: [{heldout_robot}], tasks: [{tmp / 'short_b.yaml'}]{extra}}}\n")
    return p


def run(args, **kw):
    return subprocess.run([HMPC, "benchmark", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=600, **kw)


def one_line_error(p, *needles):
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    # A flag CLI11 refuses gets the hint line every hmpc command adds.
    lines = [l for l in p.stderr.splitlines()
             if l.strip() and l != "Run with --help for more information."]
    assert len(lines) == 1, p.stderr
    for n in needles:
        assert n in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize("args, needles", [
    (["--seeds", "0"], ["--seeds", "[1, 100]"]),
    (["--seeds", "five"], ["--seeds", "integer"]),
    (["--jobs", "0"], ["--jobs"]),
    (["--resamples", "5"], ["--resamples"]),
    (["--servo", "perfect"], ["--servo", "perfect"]),
    (["--tuned", "no/such/folder"], ["--tuned", "hmpc.yaml"]),
    (["--splits", "no/such.yaml"], ["--splits", "no/such.yaml"]),
    (["--bogus"], ["--bogus"]),
])
def test_bad_flags_exit_2_with_one_line(args, needles, tmp_path):
    one_line_error(run([*args, "--out", str(tmp_path / "out")]), *needles)
    assert not (tmp_path / "out").exists()


def test_bad_splits_exit_2_naming_the_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("training: {robots: [robots/D.yaml], tasks: [tasks/spiral.yaml]}\n")
    one_line_error(run(["--splits", str(bad), "--out", str(tmp_path / "o")]), "bad.yaml", "heldout")
    both = splits_file(tmp_path, "robots/D.yaml", "robots/D.yaml")
    one_line_error(run(["--splits", str(both), "--out", str(tmp_path / "o")]), "both splits")
    missing = splits_file(tmp_path, "robots/D.yaml", "robots/nonesuch.yaml")
    one_line_error(run(["--splits", str(missing), "--out", str(tmp_path / "o")]), "nonesuch.yaml")
    orient = tmp_path / "orient.yaml"
    orient.write_text("name: o\npriorities: {high: [rx, ry, rz], low: [x, y, z]}\n"
                      "spiral: {radius: 0.05, pitch: 0, turns: 1, duration: 2}\n")
    (tmp_path / "s2.yaml").write_text(f"training: {{robots: [robots/D.yaml], tasks: [{orient}]}}\n"
                                      f"heldout: {{robots: [robots/A.yaml], tasks: [tasks/zigzag.yaml]}}\n")
    one_line_error(run(["--splits", str(tmp_path / "s2.yaml"), "--out", str(tmp_path / "o")]),
                   "orient.yaml", "priorities.high")
    (tmp_path / "afile").write_text("x")
    good = splits_file(tmp_path, "robots/D.yaml", "robots/A.yaml")
    one_line_error(run(["--splits", str(good), "--out", str(tmp_path / "afile")]), "--out")
    assert not (tmp_path / "o").exists()


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A tiny benchmark (3 cases, 2 seeds), run once for the tests that
    read it: (its folder, the completed process)."""
    tmp = tmp_path_factory.mktemp("tiny")
    splits = splits_file(tmp, extra="")
    # One random arm in the held-out split too (hmpc sweep --seed 101).
    text = splits.read_text().replace("tasks: [" + str(tmp / "short_b.yaml") + "]",
                                      "tasks: [" + str(tmp / "short_b.yaml") + "], "
                                      "random: {seed: 101, count: 1}")
    splits.write_text(text)
    out = tmp / "out"
    t = time.monotonic()
    p = run(["--splits", str(splits), "--seeds", "2", "--jobs", "2", "--resamples", "200",
             "--out", str(out)])
    assert p.returncode == 0, p.stderr
    assert time.monotonic() - t < 300
    return out, p


def test_a_tiny_benchmark_end_to_end(tiny):
    out, p = tiny
    tmp_path = out.parent
    # Progress on the terminal: one line per edge and per case.
    assert p.stdout.count("\nedge  [") + p.stdout.startswith("edge  [") == 3, p.stdout
    assert p.stdout.count("case  [") == 3, p.stdout
    for f in ["summary.json", "report.md", "pareto_training.png", "pareto_heldout.png", "arms"]:
        assert (out / f).exists(), f
    assert (out / "arms" / "rand101_00.yaml").is_file()
    s = json.loads((out / "summary.json").read_text())
    c = s["conditions"]
    assert c["controllers"]["plant"] == "mujoco" and c["controllers"]["servo"] == "module"
    assert c["oracle"]["plant"] == "kinematic" and c["edge"]["plant"] == "kinematic"
    assert c["seeds"] == 2 and c["statistics"]["resamples"] == 200
    assert s["splits"]["training"]["arms"] == ["morphology_D"]
    assert s["splits"]["heldout"]["arms"] == ["morphology_A", "rand101_00"]
    assert len(s["cases"]) == 3
    for case in s["cases"]:
        assert case["edge_k"] is None or case["edge_speed"] > 0
        ks = [sp["k"] for sp in case["speeds"]]
        # Two speeds, the edge and one ladder step slower; the task as
        # written only where there is no edge.
        if case["edge_k"] is None:
            assert ks == [0] and case["speeds"][0]["roles"] == ["nominal"]
        else:
            assert ks == [case["edge_k"] - 1, case["edge_k"]]
            assert [sp["roles"] for sp in case["speeds"]] == [["slower"], ["edge"]]
            # The oracle completes at its edge (a probe of the bisection).
            edge = next(sp for sp in case["speeds"] if sp["k"] == case["edge_k"])
            assert edge["runners"]["oracle"]["completed"] == 1
        for sp in case["speeds"]:
            for r in ("hmpc", "mpc", "hqp"):
                e = sp["runners"][r]
                assert e["runs"] == 2 and not e["errors"], e
                m, lo, hi = e["stats"]["e_high_median"]
                assert lo <= m <= hi
                assert len(e["completed_by_seed"]) == 2
                assert sum(e["completed_by_seed"]) == e["completed"]
            assert sp["runners"]["oracle"]["runs"] == 1
    assert set(s["ahead"]) == {"training", "heldout"}
    # The seeds' homes are recorded exactly (docs/benchmark.md, "Reproducing
    # a case"): the rule's value, not a rounding of it.
    sys.path.insert(0, str(ROOT / "python"))
    import benchmark as bm
    for name, arm in s["arms"].items():
        for seed, home in arm["seed_homes"].items():
            assert home == [float(x) for x in bm.perturbed_home(arm["model"], name, int(seed))]
    report = (out / "report.md").read_text()
    assert "Who is ahead" in report and "servo `module`" in report
    # Nothing left beside the output: no staging folder.
    assert not [x for x in tmp_path.iterdir() if x.name.startswith(".out.partial-")]


FIGURES = ("e_high_median", "e_high_max", "e_sec_median", "violations", "fallbacks")


def entries(summary):
    """{(arm, task, k, runner): that runner's entry} of a summary."""
    return {(c["arm"], c["task"], sp["k"], r): e for c in summary["cases"] for sp in c["speeds"]
            for r, e in sp["runners"].items()}


def test_edges_reruns_one_runner_on_the_source_s_edges_and_carries_the_others(tiny, tmp_path):
    src, _ = tiny
    out = tmp_path / "again"
    p = run(["--edges", str(src), "--runners", "hmpc", "--jobs", "2", "--out", str(out)])
    assert p.returncode == 0, p.stderr
    # No bisection: every edge line names the source; only hmpc runs.
    edge_lines = [l for l in p.stdout.splitlines() if l.startswith("edge  [")]
    assert len(edge_lines) == 3 and all(f"from {src}" in l for l in edge_lines), p.stdout
    case_lines = [l for l in p.stdout.splitlines() if l.startswith("case  [")]
    assert len(case_lines) == 3 and all("hmpc" in l and "mpc " not in l.replace("hmpc", "")
                                        and "oracle" not in l for l in case_lines), p.stdout
    a = json.loads((src / "summary.json").read_text())
    b = json.loads((out / "summary.json").read_text())
    assert [(c["arm"], c["task"], c["edge_k"], c["probes"]) for c in a["cases"]] == \
        [(c["arm"], c["task"], c["edge_k"], c["probes"]) for c in b["cases"]]
    ea, eb = entries(a), entries(b)
    assert ea.keys() == eb.keys()
    for key, e in eb.items():
        runner = key[3]
        if runner == "hmpc":
            # Run again with the same seeds and settings: the same figures.
            assert "carried_over" not in e
            for m in FIGURES:
                assert e["values"][m] == ea[key]["values"][m], (key, m)
            assert e["completed_by_seed"] == ea[key]["completed_by_seed"]
        else:
            assert e["carried_over"]["summary"] == str(src / "summary.json")
            assert {k: v for k, v in e.items() if k != "carried_over"} == ea[key]
    ef = b["conditions"]["edges_from"]
    assert ef["runners_run"] == ["hmpc"] and ef["carried_over"] == ["mpc", "hqp", "oracle"]
    assert b["benchmark"] == "hmpc benchmark --edges --runners hmpc"
    # The source's resamples unless given.
    assert b["conditions"]["statistics"]["resamples"] == 200
    report = (out / "report.md").read_text()
    assert "| mpc* |" in report and "not run here: carried over from" in report
    assert "Run here: hmpc; mpc, hqp, oracle carried over" in report
    # A chain: the oracle re-run on the re-run's edges; every other entry
    # keeps where it was run.
    out2 = tmp_path / "chain"
    p = run(["--edges", str(out), "--runners", "oracle", "--out", str(out2)])
    assert p.returncode == 0, p.stderr
    ec = entries(json.loads((out2 / "summary.json").read_text()))
    for key, e in ec.items():
        if key[3] == "oracle":
            assert "carried_over" not in e
            for m in FIGURES:
                assert e["values"][m] == ea[key]["values"][m], (key, m)
        else:
            origin = out if key[3] == "hmpc" else src
            assert e["carried_over"]["summary"] == str(origin / "summary.json"), key


def test_edges_runs_the_runner_with_the_settings_given(tiny, tmp_path):
    # A tuned folder with hmpc.yaml only is enough when only hmpc runs; a
    # different setting gives different figures, the carried ones stay.
    src, _ = tiny
    tuned = tmp_path / "tuned"
    tuned.mkdir()
    (tuned / "hmpc.yaml").write_text((ROOT / "settings/tuned/hmpc.yaml").read_text()
                                     + "\nplanner_horizon: 0\n")
    out = tmp_path / "other"
    p = run(["--edges", str(src / "summary.json"), "--runners", "hmpc", "--tuned", str(tuned),
             "--jobs", "2", "--resamples", "200", "--out", str(out)])
    assert p.returncode == 0, p.stderr
    a, b = entries(json.loads((src / "summary.json").read_text())), \
        entries(json.loads((out / "summary.json").read_text()))
    changed = [k for k in b if k[3] == "hmpc"
               and any(b[k]["values"][m] != a[k]["values"][m] for m in FIGURES)]
    assert changed, "the settings file of --tuned did not reach the runs"
    assert all(b[k]["values"] == a[k]["values"] for k in b if k[3] == "mpc")
    s = json.loads((out / "summary.json").read_text())
    assert s["conditions"]["controllers"]["settings"]["hmpc"] == f"{tuned}/hmpc.yaml"
    assert s["conditions"]["controllers"]["settings"]["mpc"] == "settings/tuned/mpc.yaml"


def test_edges_bad_input_exits_2_naming_the_flag(tiny, tmp_path):
    src, _ = tiny
    out = tmp_path / "o"
    one_line_error(run(["--runners", "hmpc", "--out", str(out)]), "--runners", "--edges")
    one_line_error(run(["--edges", str(src), "--runners", "hmpc"]), "--out", "--edges")
    one_line_error(run(["--edges", str(src), "--runners", "hmpc", "--out", str(src)]),
                   "--out", "own folder")
    one_line_error(run(["--edges", str(tmp_path / "nonesuch"), "--out", str(out)]),
                   "--edges", "nonesuch")
    junk = tmp_path / "junk.json"
    junk.write_text("{not json")
    one_line_error(run(["--edges", str(junk), "--out", str(out)]), "--edges", "junk.json")
    junk.write_text('{"benchmark": "hmpc sweep", "cases": []}')
    one_line_error(run(["--edges", str(junk), "--out", str(out)]), "--edges", "not a benchmark")
    for extra, needle in [(["--splits", str(src.parent / "splits.yaml")], "--splits"),
                          (["--quick"], "--quick"),
                          (["--runners", "hmpc,bogus"], "bogus"),
                          (["--runners", "hmpc", "--seeds", "3"], "--seeds"),
                          (["--seeds", "3"], "--seeds"),
                          (["--runners", "hmpc", "--resamples", "300"], "--resamples"),
                          (["--runners", "hmpc", "--servo", "ideal"], "--servo")]:
        one_line_error(run(["--edges", str(src), *extra, "--out", str(out)]), needle)
    # A source whose arms or tasks this build does not make the same, or
    # that lacks a case or a field, is refused before any run, naming the
    # field.
    def refused(edit, *needles):
        s = json.loads((src / "summary.json").read_text())
        edit(s)
        bad = tmp_path / "bad.json"
        bad.write_text(json.dumps(s))
        p = run(["--edges", str(bad), "--runners", "hmpc", "--out", str(out)])
        assert "case  [" not in p.stdout, p.stdout
        one_line_error(p, "bad.json", *needles)

    def home(s):
        s["arms"]["morphology_D"]["seed_homes"]["2"][0] += 0.01
    refused(home, "arms.morphology_D.seed_homes.2")

    def model(s):
        s["arms"]["morphology_D"]["model"]["limits"]["v_max"][0] *= 0.1
    refused(model, "arms.morphology_D.model")

    def robot_file(s):
        s["arms"]["rand101_00"]["file_sha256"] = "0" * 64
    refused(robot_file, "arms.rand101_00", "changed")

    def task(s):
        s["splits"]["training"]["task_sha256"][0] = "0" * 64
    refused(task, "short_a", "changed")

    def case(s):
        s["cases"] = [c for c in s["cases"] if c["arm"] != "rand101_00"]
    refused(case, "rand101_00")

    def stats(s):
        del s["cases"][0]["speeds"][0]["runners"]["mpc"]["stats"]
    refused(stats, "cases[0].speeds[0].runners.mpc.stats", "missing")

    def edge(s):
        s["cases"][0]["edge_k"] = 40
    refused(edge, "cases[0].edge_k")

    def probes(s):
        s["cases"][0]["probes"] = {"1": True}
    refused(probes, "cases[0].probes")

    def robots(s):
        s["splits"]["heldout"]["robots"] = None
    refused(robots, "splits.heldout.robots")
    assert not out.exists()


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_leaves_no_output(sig, tmp_path):
    splits = splits_file(tmp_path)
    out = tmp_path / "out"
    p = subprocess.Popen([HMPC, "benchmark", "--splits", str(splits), "--seeds", "2", "--jobs", "1",
                          "--out", str(out)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    # Wait for the first edge line: runs are under way.
    t = time.monotonic()
    line = ""
    while "edge  [" not in line and time.monotonic() - t < 120:
        line = p.stdout.readline()
        if not line and p.poll() is not None:
            break
    assert "edge  [" in line, p.stderr.read()
    p.send_signal(sig)
    rc = p.wait(timeout=60)
    err = p.stderr.read()
    assert rc == 128 + sig, (rc, err)
    assert "no output written" in err
    assert not out.exists()
    assert not [x for x in tmp_path.iterdir() if x.name.startswith(".out.partial-")]


def test_hmpc_robots_writes_a_reach_out_task_the_oracle_completes(tmp_path):
    p = subprocess.run([HMPC, "robots", "robots/D.yaml", "--out", str(tmp_path / "info"),
                        "--reach-out", str(tmp_path / "reach")], cwd=ROOT, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "reach out" in p.stdout and "stopped by sigma" in p.stdout, p.stdout
    info = json.loads((tmp_path / "info" / "morphology_D.json").read_text())
    for k in ("home", "limits", "reach_m", "sigma_min_position", "chain_points", "source"):
        assert k in info, k
    task = tmp_path / "reach" / "morphology_D.reach_out.yaml"
    assert "stopped by: sigma" in task.read_text()
    r = subprocess.run([HMPC, "run", "--robot", "robots/D.yaml", "--task", str(task), "--controller",
                        "oracle", "--out", str(tmp_path / "run")], cwd=ROOT, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert s["completed"] and s["task"] == "reach_out"


def test_a_stop_during_a_child_start_terminates_that_child(monkeypatch):
    # The stop arrives while a worker is inside Popen (the child exists but
    # is not registered yet): the child must still be terminated, not left
    # to run to its end while the pool's close() waits for it.
    sys.path.insert(0, str(ROOT / "python"))
    import benchmark  # noqa: E402
    import threading as th

    starting = th.Event()
    terminated = th.Event()

    class SlowStartChild:
        def __init__(self, *args, **kwargs):
            starting.set()
            time.sleep(0.3)  # the stop lands here
            self.returncode = None

        def poll(self):
            return None if not terminated.is_set() else -15

        def terminate(self):
            terminated.set()

        def communicate(self):
            terminated.wait(timeout=5.0)
            self.returncode = -15 if terminated.is_set() else 0
            return "", ""

    monkeypatch.setattr(benchmark.subprocess, "Popen", SlowStartChild)
    pool = benchmark.Pool(1)
    stopper = th.Thread(target=lambda: (starting.wait(5.0), pool.stop()))
    stopper.start()
    with pytest.raises(benchmark.Stopped):
        pool.call(["hmpc", "run"])
    stopper.join()
    pool.close()
    assert terminated.is_set(), "the child started as the stop arrived was never terminated"


def test_a_stop_while_the_pool_runs_is_recorded_not_raised():
    # A signal handler that raises on the main thread inside pool.submit
    # (the executor's locks) hung the shutdown; while the pool runs the
    # handler only records the signal and stops the pool.
    sys.path.insert(0, str(ROOT / "python"))
    import benchmark  # noqa: E402

    stop = benchmark.StopRequest()
    pool = benchmark.Pool(1)
    stop.pool = pool
    stop.raising = False
    stop.handler(signal.SIGTERM, None)  # must not raise
    assert stop.signal == signal.SIGTERM and pool.stopped.is_set()
    with pytest.raises(benchmark.Stopped):
        pool.call(["true"])
    stop.raising = True
    with pytest.raises(benchmark.Stopped):
        stop.handler(signal.SIGINT, None)
    assert stop.signal == signal.SIGTERM, "the first signal is the one reported"
    pool.close()
