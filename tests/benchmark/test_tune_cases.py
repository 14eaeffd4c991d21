"""python/tune_cases.py: the case file of make tune is the committed
benchmark's splits at the speeds it ran them, with every file it names
present, and the committed results/tune/cases.yaml is what it makes."""
import json
import os
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "python" / "tune_cases.py"
SUMMARY = ROOT / "results" / "benchmark" / "summary.json"


def make(out, summary=SUMMARY, cwd=ROOT):
    return subprocess.run([sys.executable, str(SCRIPT), str(summary), str(out)], cwd=cwd,
                          capture_output=True, text=True, timeout=60)


def test_every_case_of_each_split_at_the_benchmark_s_speeds(tmp_path):
    out = tmp_path / "deep" / "cases.yaml"
    p = make(out)
    assert p.returncode == 0, p.stderr
    got = yaml.safe_load(out.read_text())
    s = json.loads(SUMMARY.read_text())
    for split, key in (("training", "training"), ("heldout", "heldout")):
        cases = [c for c in s["cases"] if c["split"] == split]
        assert len(got[key]) == sum(len(c["speeds"]) for c in cases)
        # Each case's last speed is its edge, the one before one ladder step slower.
        i = 0
        for c in cases:
            speeds = [e["speed"] for e in got[key][i:i + len(c["speeds"])]]
            i += len(c["speeds"])
            if c["edge_speed"] is None:
                assert speeds == [1.0], c["arm"]
            else:
                assert speeds[1] == c["edge_speed"], c["arm"]
                assert abs(speeds[0] - c["edge_speed"] / 2 ** 0.5) < 1e-12, c["arm"]
        for c in got[key]:
            for f in (c["robot"], c["task"]):
                assert not Path(f).is_absolute()
                assert (out.parent / f).is_file(), f
    # The training split's arms only under training, the held-out's only under heldout.
    train_arms = {s["arms"][a]["file"].split("/")[-1] for a in s["splits"]["training"]["arms"]}
    assert {Path(c["robot"]).name for c in got["training"]} == train_arms
    assert not {Path(c["robot"]).name for c in got["heldout"]} & train_arms


def test_the_committed_case_file_is_the_committed_benchmark_s(tmp_path):
    # Paths are relative to the case file's folder: written at the same
    # depth as results/tune/, the text is the same.
    out = tmp_path / "a" / "b" / "cases.yaml"
    p = make(out)
    assert p.returncode == 0, p.stderr
    committed = (ROOT / "results" / "tune" / "cases.yaml").read_text()
    made = out.read_text()
    rebased = _rebased(yaml.safe_load(made), out.parent, ROOT / "results" / "tune")
    assert yaml.safe_load(committed) == rebased, (
        "results/tune/cases.yaml is not what python/tune_cases.py makes of "
        "results/benchmark/summary.json: re-run make tune")


def _rebased(cases, made_in, into):
    """The case lists with paths relative to `into` instead of `made_in`."""
    return {k: [dict(c, robot=os.path.relpath((made_in / c["robot"]).resolve(), into),
                     task=os.path.relpath((made_in / c["task"]).resolve(), into)) for c in v]
            for k, v in cases.items()}


def test_a_file_that_is_not_a_benchmark_summary_exits_2(tmp_path):
    bad = tmp_path / "s.json"
    bad.write_text('{"cases": []}')
    p = make(tmp_path / "c.yaml", bad)
    assert p.returncode == 2
    assert "no cases or splits" in p.stderr
    assert make(tmp_path / "c.yaml", tmp_path / "missing.json").returncode == 2
    bad.write_text("{")
    assert make(tmp_path / "c.yaml", bad).returncode == 2
    # A summary whose training split has no case: nothing to tune on.
    s = json.loads(SUMMARY.read_text())
    s["cases"] = [c for c in s["cases"] if c["split"] == "heldout"]
    only = SUMMARY.parent / "summary.heldout_only.check.json"
    try:
        only.write_text(json.dumps(s))
        p = make(tmp_path / "c.yaml", only)
    finally:
        only.unlink(missing_ok=True)
    assert p.returncode == 2 and "no case to tune on" in p.stderr
    assert not (tmp_path / "c.yaml").exists()
