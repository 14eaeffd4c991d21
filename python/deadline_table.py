#!/usr/bin/env python3
"""The step's deadline measured: `hmpc bench` on D with the planner in the
step and sliced, 100 random arms with the sliced planner, and the 1 kHz
settings on D and the Panda (docs/performance.md, "The deadline, measured";
make deadline-table).

Usage: deadline_table.py [--hmpc BIN] [--out FILE.json] [--work DIR] [--keep]
                         [--only PART [PART ...]] [--smoke]
  --hmpc   the hmpc binary (default build/apps/hmpc)
  --out    the one result file (default results/deadline/summary.json)
  --work   where each command writes before it is read (default
           results/deadline/runs, deleted at the end unless --keep: the
           1 kHz runs' logs are megabytes)
  --only   run only these parts (bench, sweep, khz); the others are carried
           over from FILE.json as they are, each with its own conditions
  --smoke  a short check of this script, not the measurement: bench on
           tasks/step.yaml, a sweep of 3 arms, the 1 kHz runs at --speed 10.
           Refuses the default --out, and the part records "smoke": true

What it runs, one command at a time (they are timed: run it on a quiet
machine), from the repository's root:

  bench  hmpc bench --robot robots/D.yaml --json WORK/bench_in_step.json
         hmpc bench --robot robots/D.yaml --settings S --json WORK/bench_sliced.json
  sweep  hmpc sweep --count 100 --seed 21 --settings S --out WORK/sweep
  khz    hmpc run --robot robots/R.yaml --task tasks/spiral.yaml
                  --settings settings/1khz.yaml --plant mujoco --out WORK/khz_R
         for R = D and panda

with S = results/deadline/settings/sliced.yaml, the one line
`planner_mode: sliced` (written by this script if it differs), default
settings otherwise (the planner on, `step_budget: 0.5`).

What it writes: FILE.json with, per part, each command line as run, the
date, the wall time, the machine (python/machine_info.py: CPU, cores, the
load average at the start; and at the end), the commit and whether the
tree was dirty, and only the figures: bench, per mode and controller, the
step's median, p99, p99.9 and max (us), steps, fallbacks, deadline misses;
sweep, per arm the step time's median, p99 and max (us), DoF, completed,
its class, and over the arms the deadline misses, completions, limit
violations, the median over the arms of p99 / median and max / median, the
arms whose max is within 20x their median, the worst arm (the largest max /
median); khz, per robot completed, joint-limit violations, deadline misses,
degraded steps by kind, deferred slices, the step time's median, p99,
p99.9 and max, the position error's median and max. make results-doc turns
it into the generated deadline-table block of docs/performance.md
(python/results_doc.py), with issue #32's targets checked.

Dependencies: stdlib only.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import machine_info  # noqa: E402

SLICED = "results/deadline/settings/sliced.yaml"
SLICED_TEXT = "planner_mode: sliced\n"
DEFAULT_OUT = ROOT / "results" / "deadline" / "summary.json"
BENCH_ROBOT = "robots/D.yaml"
MODES = {"in_step": [], "sliced": ["--settings", SLICED]}
SWEEP = {"count": 100, "seed": 21}
KHZ_ROBOTS = ("D", "panda")
KHZ_SETTINGS = "settings/1khz.yaml"
TASK = "tasks/spiral.yaml"
WITHIN = 20.0  # an arm's max within WITHIN x its median
PARTS = ("bench", "sweep", "khz")
# --smoke: each part shortened (its figures are not the measurement)
SMOKE = {"bench": ["--task", "tasks/step.yaml"], "sweep_count": 3, "khz": ["--speed", "10"]}


def load_end():
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def conditions():
    """The machine, the commit and the date at a part's start."""
    m = machine_info.machine()
    c = m.get("hmpc_commit")
    return {"date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"), "machine": m,
            "commit": c.split("+")[0] if c else None, "dirty": bool(c and c.endswith("+dirty"))}


def run(cmd):
    """CMD from the repository's root; its wall time (s). Exits on a failure."""
    t = time.monotonic()
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.monotonic() - t
    if p.returncode != 0:
        raise SystemExit(f"deadline_table: failed ({p.returncode}): {' '.join(cmd)}\n"
                         f"{p.stdout[-1000:]}{p.stderr[-2000:]}")
    print(f"deadline_table: {' '.join(cmd[1:])}: {wall:.1f} s", flush=True)
    return round(wall, 1)


def bench_part(hmpc, work, smoke):
    runs = []
    for mode, flags in MODES.items():
        f = Path(work) / f"bench_{mode}.json"
        cmd = [hmpc, "bench", "--robot", BENCH_ROBOT, *flags,
               *(SMOKE["bench"] if smoke else []), "--json", str(f)]
        wall = run(cmd)
        j = json.loads((ROOT / f).read_text())
        keys = ("median_us", "p99_us", "p999_us", "max_us", "steps", "fallbacks", "deadline_misses")
        runs.append({"mode": mode, "command": " ".join(cmd), "wall_seconds": wall,
                     "robot": j["robot"], "task": j["task"], "plant": j["plant"],
                     "qp_backend": j["qp_backend"],
                     "results": {c: {k: r[k] for k in keys} for c, r in j["results"].items()}})
    return {"runs": runs}


def sweep_derived(arms):
    """Over the arms (each with median_us, p99_us, max_us): the median over
    the arms of p99 / median and of max / median, the arms whose max is
    within WITHIN x their median, and the worst arm (largest max / median)."""
    timed = [a for a in arms if a["median_us"] > 0]
    if not timed:
        return None
    p99r = [a["p99_us"] / a["median_us"] for a in timed]
    maxr = [a["max_us"] / a["median_us"] for a in timed]
    worst = max(timed, key=lambda a: a["max_us"] / a["median_us"])
    return {"arms_timed": len(timed),
            "p99_over_median": {"median": statistics.median(p99r), "max": max(p99r)},
            "max_over_median": {"median": statistics.median(maxr), "max": max(maxr)},
            "within": WITHIN,
            "arms_max_within": sum(r <= WITHIN for r in maxr),
            "worst_arm": {"index": worst["index"], "median_us": worst["median_us"],
                          "max_us": worst["max_us"],
                          "max_over_median": worst["max_us"] / worst["median_us"]}}


def sweep_part(hmpc, work, smoke):
    d = Path(work) / "sweep"
    count = SMOKE["sweep_count"] if smoke else SWEEP["count"]
    cmd = [hmpc, "sweep", "--count", str(count), "--seed", str(SWEEP["seed"]),
           "--settings", SLICED, "--out", str(d)]
    wall = run(cmd)
    s = json.loads((ROOT / d / "summary.json").read_text())
    timing = {t["index"]: t["solve_time_us"] for t in s["timing"]["arms"]}
    arms = [{"index": a["index"], "dof": a["dof"], "completed": a["completed"], "class": a["class"],
             "median_us": timing[a["index"]]["median"], "p99_us": timing[a["index"]]["p99"],
             "max_us": timing[a["index"]]["max"]} for a in s["arms"]]
    return {"command": " ".join(cmd), "wall_seconds": wall, "count": s["count"], "seed": s["seed"],
            "task": s["task"], "plant": s["plant"], "controller": s["controller"],
            "completed": s["completed"], "ran_to_end": s["ran_to_end"],
            "joint_limit_violations": s["joint_limit_violations"], "fallbacks": s["fallbacks"],
            "deadline_misses": s["timing"]["deadline_misses"],
            "derived": sweep_derived(arms), "arms": arms}


def khz_part(hmpc, work, smoke):
    runs = []
    for r in KHZ_ROBOTS:
        d = Path(work) / f"khz_{r}"
        cmd = [hmpc, "run", "--robot", f"robots/{r}.yaml", "--task", TASK, "--settings",
               KHZ_SETTINGS, "--plant", "mujoco", *(SMOKE["khz"] if smoke else []), "--out", str(d)]
        wall = run(cmd)
        s = json.loads((ROOT / d / "summary.json").read_text())
        v, dl, pe = s["joint_limit_violations"], s["deadline"], s["position_error_m"]["norm"]
        runs.append({"robot": f"robots/{r}.yaml", "name": s["robot"], "command": " ".join(cmd),
                     "wall_seconds": wall, "steps": s["steps"], "dt": s["dt"],
                     "plant": s["plant"], "servo": s["servo"],
                     "completed": s["completed"], "ran_to_end": s["ran_to_end"],
                     "joint_limit_violations": {k: v[k] for k in ("position", "velocity",
                                                                  "acceleration")},
                     "deadline_misses": s["deadline_misses"], "budget_s": dl["budget_s"],
                     "degraded": dict(dl["degraded"]), "planner_deferred": dl["planner_deferred"],
                     "fallbacks": s["fallbacks"],
                     "step_time_us": {k: s["solve_time_us"][k] for k in ("median", "p99", "p999",
                                                                          "max")},
                     "position_error_m": {k: pe[k] for k in ("median", "max")}})
    return {"runs": runs}


RUNNERS = {"bench": bench_part, "sweep": sweep_part, "khz": khz_part}


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hmpc", default=str(ROOT / "build" / "apps" / "hmpc"))
    ap.add_argument("--out", default=str(DEFAULT_OUT))
    ap.add_argument("--work", default="results/deadline/runs")
    ap.add_argument("--keep", action="store_true")
    ap.add_argument("--only", nargs="+", choices=PARTS, default=list(PARTS))
    ap.add_argument("--smoke", action="store_true")
    a = ap.parse_args(argv)
    out = Path(a.out).resolve()
    if a.smoke and out == DEFAULT_OUT.resolve():
        ap.error(f"--smoke needs an --out other than {DEFAULT_OUT.relative_to(ROOT)}: "
                 "its figures are not the measurement")
    hmpc = a.hmpc
    if os.sep in hmpc and not Path(hmpc).is_absolute():
        hmpc = str(Path(hmpc).resolve())  # the commands run from the repository's root
    if not (Path(hmpc).is_file() and os.access(hmpc, os.X_OK)):
        ap.error(f"--hmpc {a.hmpc!r}: not an executable file")
    f = ROOT / SLICED
    f.parent.mkdir(parents=True, exist_ok=True)
    if not f.is_file() or f.read_text() != SLICED_TEXT:
        f.write_text(SLICED_TEXT)
    work = ROOT / a.work
    work.mkdir(parents=True, exist_ok=True)
    old = json.loads(out.read_text()) if out.is_file() else {}
    parts = dict(old.get("parts", {}))
    t_all = time.monotonic()
    try:
        for name in PARTS:
            if name not in a.only:
                continue
            cond = conditions()
            t = time.monotonic()
            figures = RUNNERS[name](hmpc, a.work, a.smoke)
            parts[name] = {**cond, "load_average_end": load_end(),
                           "wall_seconds": round(time.monotonic() - t, 1), "hmpc": a.hmpc,
                           "smoke": a.smoke, **figures}
    finally:
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)
    doc = {"script": "python/deadline_table.py", "settings_sliced": SLICED,
           "parts": {k: parts[k] for k in PARTS if k in parts}}
    out.parent.mkdir(parents=True, exist_ok=True)
    part = out.with_name(out.name + ".part")  # complete or absent
    part.write_text(json.dumps(doc, indent=1) + "\n")
    part.replace(out)
    print(f"deadline_table: {', '.join(a.only)} in {time.monotonic() - t_all:.0f} s; wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
