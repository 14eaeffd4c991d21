"""python/perf_pairs.py against a stand-in `hmpc` whose step times are known:
the builds run in turn with their own LD_LIBRARY_PATH, every run is kept,
and the table results_doc makes of the file has the medians, ranges and
per-run ratios of those runs. Bad arguments are refused."""
import json
import stat
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

import results_doc  # noqa: E402

# The stand-in: hmpc's step median is 10 x the number in LIBDIR/speed, mpc's
# 5 x; each call appends its library folder to LIBDIR/../calls.
FAKE = """import json, os, sys
lib = os.environ["LD_LIBRARY_PATH"]
speed = float(open(os.path.join(lib, "speed")).read())
with open(os.path.join(lib, "..", "calls"), "a") as f:
    f.write(os.path.basename(lib) + "\\n")
out = sys.argv[sys.argv.index("--json") + 1]
r = lambda m: {{"median_us": m, "p99_us": 2 * m, "p999_us": 3 * m, "max_us": 4 * m,
                "steps": 3001, "fallbacks": 0, "deadline_misses": 0}}
json.dump({{"results": {{"hmpc": r(10 * speed), "mpc": r(5 * speed), "hqp": r(speed)}},
           "stage_median_us": {{}}}}, open(out, "w"))
"""


def make_fake(tmp_path):
    (tmp_path / "fake_hmpc.py").write_text(FAKE.format())
    fake = tmp_path / "hmpc"
    # A shell script: a #! line cannot hold a path with spaces.
    fake.write_text(f"#!/bin/sh\nexec '{sys.executable}' '{tmp_path / 'fake_hmpc.py'}' \"$@\"\n")
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    for name, speed in (("old", 2.0), ("new", 1.0)):
        (tmp_path / name).mkdir()
        (tmp_path / name / "speed").write_text(str(speed))
    return fake


def run(args):
    return subprocess.run([sys.executable, str(ROOT / "python" / "perf_pairs.py"), *args],
                          capture_output=True, text=True, timeout=60)


def test_the_builds_run_in_turn_and_the_table_is_theirs(tmp_path):
    tmp_path = tmp_path / "a folder with spaces"
    tmp_path.mkdir()
    fake = make_fake(tmp_path)
    out = tmp_path / "res" / "perf" / "pair.json"
    p = run(["--build", f"old={tmp_path / 'old'}", "--build", f"new={tmp_path / 'new'}",
             "--runs", "3", "--hmpc", str(fake), "--out", str(out), "--", "--robot", "x.yaml"])
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "calls").read_text().split() == ["old", "new"] * 3
    j = json.loads(out.read_text())
    assert [r["build"] for r in j["runs"]] == ["old", "new"] * 3
    assert j["command"].endswith("-- --robot x.yaml")
    table = results_doc.performance_md_generated(tmp_path / "res")
    assert "| old | 20.0 (20.0-20.0) | 40.0 (40.0-40.0) | 80.0 (80.0-80.0) | 10.0 (10.0-10.0) " \
           "| 2.0 (2.0-2.0) | 2.00 |" in table
    assert "| new | 10.0 (10.0-10.0) |" in table


def test_bad_arguments_are_refused(tmp_path):
    fake = make_fake(tmp_path)
    base = ["--hmpc", str(fake), "--out", str(tmp_path / "o.json")]
    for args in (["--build", "old"],                                  # no LIBDIR
                 ["--build", f"old={tmp_path / 'missing'}"],          # no such folder
                 ["--build", f"old={tmp_path / 'old'}", "--build", f"old={tmp_path / 'new'}"],
                 ["--build", f"old={tmp_path / 'old'}", "--runs", "0"],
                 ["--build", f"a/b={tmp_path / 'old'}"],              # a name with a slash
                 ["--build", f"old={tmp_path / 'old'}", "--hmpc", str(tmp_path / "none")]):
        p = run(base + args)
        assert p.returncode == 2, (args, p.stdout, p.stderr)
        assert not (tmp_path / "o.json").exists()


def test_a_libdir_without_the_binary_s_library_is_refused(tmp_path):
    # Else the loader falls back to the binary's own RUNPATH, and the two
    # "builds" time one library.
    cli = ROOT / "build" / "apps" / "hmpc"
    if not cli.exists():
        import pytest
        pytest.skip("no build/apps/hmpc")
    (tmp_path / "empty").mkdir()
    p = run(["--build", f"x={tmp_path / 'empty'}", "--hmpc", str(cli), "--out",
             str(tmp_path / "o.json"), "--", "--robot", "robots/D.yaml"])
    assert p.returncode == 2, p.stderr
    assert "libhmpc.so" in p.stderr
    assert not (tmp_path / "o.json").exists()


def test_a_failing_run_writes_nothing(tmp_path):
    fake = make_fake(tmp_path)
    (tmp_path / "old" / "speed").write_text("not a number")
    out = tmp_path / "o.json"
    p = run(["--build", f"old={tmp_path / 'old'}", "--hmpc", str(fake), "--out", str(out)])
    assert p.returncode != 0
    assert "failed" in p.stderr or "no usable" in p.stderr
    assert not out.exists()


if __name__ == "__main__":
    sys.exit(subprocess.call([sys.executable, "-m", "pytest", "-q", __file__]))
