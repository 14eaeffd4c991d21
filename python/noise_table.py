#!/usr/bin/env python3
"""`velocity_source: measured` against `command` under noise, on the arms the
default was chosen on and on held-out arms (docs/plant.md, "The velocity the
controller starts from"; make noise-table).

Usage: noise_table.py [--hmpc BIN] [--jobs N] [--out FILE.json] [--work DIR] [--keep]
  --hmpc   the hmpc binary (default build/apps/hmpc)
  --jobs   compares run at a time (default 2)
  --out    the one result file (default results/noise/summary.json)
  --work   where each compare writes before it is read (default
           results/noise/runs, deleted at the end unless --keep: its
           per-step logs are megabytes)

What it runs: for each condition, split, seed and source, one

    hmpc compare --robots ARMS --controllers hmpc mpc hqp --task tasks/spiral.yaml
                 --plant mujoco CONDITION --seed S --settings F --tuned none
                 --no-report --out WORK/CONDITION/SOURCE/SPLIT/seedS

with the conditions
  benchmark     --servo module --noise-q 1e-5 --noise-v 1e-4 --model-error 0.1
                (the benchmark's, docs/benchmark.md)
  ideal_noise   --noise-q 1e-4 --noise-v 1e-3 (the ideal servo, the default)
the splits
  training      robots/A.yaml robots/D.yaml, seeds 1 2 3 (the arms the
                default `command` was chosen on)
  heldout       robots/ur5.yaml robots/panda.yaml, seeds 4 5 6
and F = results/noise/settings/SOURCE.yaml, the one line `velocity_source:
SOURCE`, for SOURCE = measured and command (written by this script).

What it writes: FILE.json with each compare's command line (as run) and,
per run (robot, controller), the fields the table is made of: completed,
the true end effector's position error (median, p95, max) and orientation
error (median), the joint-limit violations, the fallbacks, the steps and the
disturbances; the date, the wall time, the jobs and the machine
(python/machine_info.py, with the load average at the end). make results-doc
turns it into the generated noise-table block of docs/plant.md
(python/results_doc.py).

Dependencies: stdlib only.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from datetime import datetime, timezone
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import machine_info  # noqa: E402

TASK = "tasks/spiral.yaml"
CONTROLLERS = ("hmpc", "mpc", "hqp")
SOURCES = ("measured", "command")
CONDITIONS = {
    "benchmark": ["--servo", "module", "--noise-q", "1e-5", "--noise-v", "1e-4",
                  "--model-error", "0.1"],
    "ideal_noise": ["--noise-q", "1e-4", "--noise-v", "1e-3"],
}
SPLITS = {
    "training": {"robots": ["robots/A.yaml", "robots/D.yaml"], "seeds": [1, 2, 3]},
    "heldout": {"robots": ["robots/ur5.yaml", "robots/panda.yaml"], "seeds": [4, 5, 6]},
}


def settings_file(source):
    return f"results/noise/settings/{source}.yaml"


def keep(summary):
    """The fields of one run's summary the table needs."""
    pe = summary["position_error_m"]["norm"]
    return {"completed": summary["completed"],
            "position_error_m": {k: pe[k] for k in ("median", "p95", "max")},
            "orientation_error_rad_median": summary["orientation_error_rad"]["norm"]["median"],
            "joint_limit_violations": {k: summary["joint_limit_violations"][k]
                                       for k in ("position", "velocity", "acceleration")},
            "fallbacks": summary["fallbacks"], "steps": summary["steps"],
            "plant": summary["plant"], "servo": summary["servo"],
            "disturbances": summary["disturbances"]}


def jobs_list(hmpc, work):
    out = []
    for cond, flags in CONDITIONS.items():
        for source in SOURCES:
            for split, sp in SPLITS.items():
                for seed in sp["seeds"]:
                    d = Path(work) / cond / source / split / f"seed{seed}"
                    cmd = ([hmpc, "compare", "--robots", *sp["robots"], "--controllers",
                            *CONTROLLERS, "--task", TASK, "--plant", "mujoco", *flags,
                            "--seed", str(seed), "--settings", settings_file(source),
                            "--tuned", "none", "--no-report", "--out", str(d)])
                    out.append({"condition": cond, "source": source, "split": split,
                                "seed": seed, "out": d, "command": cmd})
    return out


def run_one(job):
    t = time.monotonic()
    p = subprocess.run(job["command"], cwd=ROOT, capture_output=True, text=True)
    wall = time.monotonic() - t
    if p.returncode != 0:
        raise SystemExit(f"noise_table: failed ({p.returncode}): {' '.join(job['command'])}\n"
                         f"{p.stderr[-2000:]}")
    s = json.loads((ROOT / job["out"] / "summary.json").read_text())
    print(f"noise_table: {job['condition']} {job['source']} {job['split']} seed {job['seed']}: "
          f"{wall:.1f} s", flush=True)
    return {"condition": job["condition"], "source": job["source"], "split": job["split"],
            "seed": job["seed"], "command": " ".join(job["command"]), "wall_seconds": round(wall, 1),
            "task": s["task"], "tuned_settings": s["tuned_settings"],
            "runs": [{"robot": r["robot"], "controller": r["controller"], **keep(r["summary"])}
                     for r in s["runs"]]}


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hmpc", default=str(ROOT / "build" / "apps" / "hmpc"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "results" / "noise" / "summary.json"))
    ap.add_argument("--work", default="results/noise/runs")
    ap.add_argument("--keep", action="store_true")
    a = ap.parse_args(argv)
    for source in SOURCES:
        f = ROOT / settings_file(source)
        f.parent.mkdir(parents=True, exist_ok=True)
        if not f.is_file() or f.read_text() != f"velocity_source: {source}\n":
            f.write_text(f"velocity_source: {source}\n")
    machine = machine_info.machine()
    date = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    a.hmpc = str(Path(a.hmpc).resolve())
    todo = jobs_list(a.hmpc, a.work)
    t = time.monotonic()
    with ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
        compares = list(ex.map(run_one, todo))
    wall = time.monotonic() - t
    try:
        load_end = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        load_end = None
    doc = {"script": "python/noise_table.py", "hmpc": a.hmpc, "date": date,
           "wall_seconds": round(wall, 1), "jobs": a.jobs, "machine": machine,
           "load_average_end": load_end, "task": TASK, "controllers": list(CONTROLLERS),
           "sources": {s: settings_file(s) for s in SOURCES},
           "conditions": {c: " ".join(["--plant", "mujoco", *f]) for c, f in CONDITIONS.items()},
           "splits": SPLITS, "compares": compares}
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(doc, indent=1) + "\n")
    if not a.keep:
        shutil.rmtree(ROOT / a.work, ignore_errors=True)
    print(f"noise_table: {len(compares)} compares in {wall:.0f} s with {a.jobs} at a time; wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
