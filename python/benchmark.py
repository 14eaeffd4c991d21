"""hmpc benchmark: every controller at the edge of what each arm can do, on a
training and a held-out split, N seeds per case (docs/benchmark.md).

Usage (normally through `hmpc benchmark`, which passes --hmpc and --data):
  benchmark.py --hmpc HMPC [--data DIR] [--out DIR] [--quick] [--seeds N]
               [--jobs J] [--splits FILE] [--tuned settings/tuned|none|DIR]
               [--servo module|ideal] [--resamples B]
               [--edges FROM [--runners hmpc,mpc,hqp,oracle]]

What it runs (the rules are the constants below; docs/benchmark.md says why):
  1. the arms of each split: robot files, and random arms of `hmpc sweep
     --seed S` written as robot files; `hmpc robots` gives each its home,
     limits and, for the reach_out task, its reach-out task file;
  2. per arm and task, the edge speed: the fastest speed of the ladder
     2^(k/2) at which the oracle (kinematic plant, nominal home, no
     disturbance: what it plans on, docs/oracle.md) completes, by bisection;
  3. per arm, task and speed (the edge and one ladder step slower; the
     task as written when there is no edge): hmpc, mpc and hqp on the
     MuJoCo plant with the module servo, each seed with its own
     measurement noise, model error and perturbed home; the oracle once
     (kinematic, nominal home);
  4. per case and controller, the median over seeds of each figure with a
     seeded bootstrap 95 % interval; who is ahead where intervals do not
     overlap; the Pareto view of high-priority against secondary error.
With --edges FROM (a benchmark's output folder or its summary.json) step 2
is not run: the arms, tasks, seeds and edges are FROM's, and only the
runners named by --runners (default all) are run; the others' figures are
FROM's, carried over and marked so in summary.json and report.md.
Output (into --out, default results/benchmark): summary.json (every case's
figures and the conditions), report.md, pareto_<split>.png, arms/ (the
random arms' robot files) and reach_out/ (the nominal reach-out tasks).

Exit status: 0 done; 2 bad input (one line naming the flag or file); 1
internal error; 130 / 143 when stopped by SIGINT / SIGTERM, with no output
left (everything is written into a staging folder beside --out and moved
into it at the end).
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import copy
import json
import math
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import numpy as np  # noqa: E402
import yaml  # noqa: E402

import benchmark_source as bsource  # noqa: E402
import benchmark_stats as stats  # noqa: E402
from benchmark_report import (CONTROLLERS, ORACLE, REACH_OUT, ROLE_ORDER, RUNNERS,  # noqa: E402
                              SPLIT_NAMES)
from machine_info import git_commit, machine  # noqa: E402
from staging import commit, remove_stale_staging, staging_prefix  # noqa: E402

# Per seed s = 1..N of a case (docs/benchmark.md, "Seeds"): measurement
# noise of this standard deviation on q and qdot and every body's mass and
# inertia scaled by a factor in [1 - F, 1 + F], both drawn by `hmpc run
# --seed s`; the home perturbed by a uniform draw in +-HOME_PERTURBATION
# rad per joint, clipped HOME_CLIP of each joint's range inside its limits.
NOISE_Q = 1e-5      # rad: about one count of the module servo's 19-bit encoder
NOISE_V = 1e-4      # rad/s
MODEL_ERROR = 0.1
HOME_PERTURBATION = 0.1   # rad
HOME_CLIP = 0.05          # of the joint's range

# The splits (docs/benchmark.md, "Splits"). Defaults and tuning may look
# at training only (REACH_OUT: the reach-out task of each arm and home).
REAL_ARMS = ["ur3", "ur5", "ur10", "panda", "so100", "tiago_arm", "baxter_left", "kinova_j2s6s200"]
SPLITS = {
    "training": {
        "robots": [f"robots/{a}.yaml" for a in "ABCDE"],
        "random": {"seed": 1, "count": 10},
        "tasks": ["tasks/spiral.yaml", "tasks/square.yaml"],
    },
    "heldout": {
        "robots": [f"robots/{a}.yaml" for a in REAL_ARMS],
        "random": {"seed": 101, "count": 10},
        "tasks": ["tasks/tilted_circle.yaml", "tasks/zigzag.yaml", "tasks/step.yaml", REACH_OUT],
    },
}
# --quick (make demo): the same rules on a few arms and tasks, 3 seeds.
QUICK_SPLITS = {
    "training": {"robots": ["robots/D.yaml"], "random": {"seed": 1, "count": 1},
                 "tasks": ["tasks/square.yaml"]},
    "heldout": {"robots": ["robots/panda.yaml"], "random": {"seed": 101, "count": 1},
                "tasks": ["tasks/zigzag.yaml", REACH_OUT]},
}
DEFAULT_SEEDS, QUICK_SEEDS = 5, 3
MAX_SEEDS = 100

# The figures of a run (summary.json): the high-priority error is the
# position's (every benchmark task tracks [x, y, z] high, [rx, ry, rz] low).
METRICS = {
    "e_high_median": ("position_error_m", "median"),
    "e_high_max": ("position_error_m", "max"),
    "e_sec_median": ("orientation_error_rad", "median"),
}
OUTPUTS = ["summary.json", "report.md", "arms", "reach_out"] + [f"pareto_{s}.png" for s in SPLIT_NAMES]


class Usage(Exception):
    """Bad input: exit 2 with `hmpc benchmark: error: MESSAGE` (one line)."""


class Stopped(Exception):
    """SIGINT / SIGTERM arrived."""


class RunFailed(Exception):
    """An `hmpc run` (or sweep, robots) that did not exit 0."""


# --- input -------------------------------------------------------------------

class Parser(argparse.ArgumentParser):
    def error(self, message):
        raise Usage(message)


def parse_args(argv):
    ap = Parser(prog="hmpc benchmark", description=__doc__.splitlines()[0])
    ap.add_argument("--hmpc", required=True, help="the hmpc executable that runs every case")
    ap.add_argument("--data", default="", help="the shipped data folder (hmpc::data_dir())")
    ap.add_argument("--out", default=None)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--seeds", default=None)
    ap.add_argument("--jobs", default=None)
    ap.add_argument("--splits", default=None)
    ap.add_argument("--tuned", default="settings/tuned")
    ap.add_argument("--servo", default=None)
    ap.add_argument("--resamples", default=None)
    ap.add_argument("--edges", default=None)
    ap.add_argument("--runners", default=None)
    a = ap.parse_args(argv)
    a.source = None
    if a.edges is not None:
        if a.quick or a.splits is not None:
            raise Usage(f"--edges: the arms, tasks and seeds are {a.edges}'s; drop "
                        f"{'--quick' if a.quick else '--splits'}")
        try:
            a.source = bsource.load(a.edges)
        except bsource.SourceError as e:
            raise Usage(f"--edges: {e}")
    a.runners = runners_flag(a)
    # Without a flag, --edges FROM's seeds, servo and resamples.
    sc = a.source["conditions"] if a.source else None
    a.seeds = int_flag("--seeds", a.seeds, 1, MAX_SEEDS,
                       sc["seeds"] if sc else QUICK_SEEDS if a.quick else DEFAULT_SEEDS)
    a.jobs = int_flag("--jobs", a.jobs, 1, 256, os.cpu_count() or 1)
    a.resamples = int_flag("--resamples", a.resamples, 100, 1000000,
                           sc["statistics"]["resamples"] if sc else stats.BOOTSTRAP_RESAMPLES)
    if a.servo is None:
        a.servo = sc["controllers"]["servo"] if sc else "module"
    if a.servo not in ("module", "ideal"):
        raise Usage(f"--servo: expected module or ideal, got '{a.servo}'")
    if a.out == "":
        raise Usage("--out: must name a path, got ''")
    if a.out is None:
        if a.source:
            raise Usage("--out: give one with --edges (the default results/benchmark would "
                        "replace the benchmark with a re-run)")
        a.out = "results/benchmark"
    a.carried = carried = [r for r in RUNNERS if r not in a.runners]
    if a.source and carried:
        if Path(a.out).resolve() == Path(a.source["_path"]).parent:
            raise Usage(f"--out: {a.out} is --edges' own folder, whose figures are carried over")
        what = f"{', '.join(carried)} figures are carried over from {a.edges}"
        if a.resamples != sc["statistics"]["resamples"]:
            raise Usage(f"--resamples: {a.resamples}, but {a.edges}'s intervals have "
                        f"{sc['statistics']['resamples']} and its {what}")
        controllers = [r for r in carried if r != ORACLE]
        if controllers and a.seeds != sc["seeds"]:
            raise Usage(f"--seeds: {a.seeds}, but {a.edges} has {sc['seeds']} and its {what}")
        if controllers and a.servo != sc["controllers"]["servo"]:
            raise Usage(f"--servo: {a.servo}, but {a.edges}'s is {sc['controllers']['servo']} "
                        f"and its {', '.join(controllers)} figures are carried over")
    if a.source and a.seeds > sc["seeds"]:
        raise Usage(f"--seeds: {a.seeds}, but {a.edges} has the homes of {sc['seeds']} seeds")
    return a


def runners_flag(a):
    """--runners: the runners run, in RUNNERS' order (all without it; a
    subset only with --edges, which has the others' figures)."""
    if a.runners is None:
        return list(RUNNERS)
    if a.source is None:
        raise Usage("--runners: needs --edges FROM (the figures of the runners not run)")
    names = [r.strip() for r in a.runners.split(",")]
    if [r for r in names if r not in RUNNERS]:
        raise Usage(f"--runners: expected a comma-separated list of {', '.join(RUNNERS)}, "
                    f"got '{a.runners}'")
    return [r for r in RUNNERS if r in names]


def int_flag(name, text, lo, hi, default):
    if text is None:
        return default
    try:
        v = int(text)
    except ValueError:
        raise Usage(f"{name}: expected an integer, got '{text}'")
    if not lo <= v <= hi:
        raise Usage(f"{name}: must be in [{lo}, {hi}], got {v}")
    return v


def shipped(rel, data):
    """A shipped file as hmpc::shipped_path finds it: as given when absolute
    or present, else under the data folder, else as given."""
    p = Path(rel)
    if p.is_absolute() or p.exists() or not data:
        return p
    q = Path(data) / rel
    return q if q.exists() else p


def load_splits(a):
    """The splits, checked: {name: {robots: [Path], random: {seed, count},
    tasks: [Path or REACH_OUT]}}; what was asked is kept as `given`."""
    if a.source is not None:
        given = bsource.given_splits(a.source)
        flag, source = "--edges", a.source["_path"]
    elif a.splits is None:
        given = copy.deepcopy(QUICK_SPLITS if a.quick else SPLITS)
        flag, source = "--splits", "--quick" if a.quick else "the shipped splits"
    else:
        flag, source = "--splits", a.splits
        p = Path(a.splits)
        if not p.is_file():
            raise Usage(f"--splits: {a.splits}: does not exist or is not a file")
        try:
            given = yaml.safe_load(p.read_text())
        except yaml.YAMLError as e:
            raise Usage(f"--splits: {a.splits}: malformed YAML: {str(e).splitlines()[0]}")
    if not isinstance(given, dict) or set(given) != set(SPLIT_NAMES):
        raise Usage(f"{flag}: {source}: expected a mapping with exactly the keys "
                    f"{', '.join(SPLIT_NAMES)}")
    out = {}
    for name in SPLIT_NAMES:
        sp = given[name]
        where = f"{flag}: {source}: {name}"
        if not isinstance(sp, dict) or not set(sp) <= {"robots", "random", "tasks"}:
            raise Usage(f"{where}: expected a mapping of robots, random and tasks")
        robots = sp.get("robots") or []
        tasks = sp.get("tasks") or []
        random = sp.get("random") or {"seed": 0, "count": 0}
        if not (isinstance(robots, list) and all(isinstance(r, str) for r in robots)):
            raise Usage(f"{where}.robots: expected a list of robot files")
        if not (isinstance(tasks, list) and tasks and all(isinstance(t, str) for t in tasks)):
            raise Usage(f"{where}.tasks: expected a non-empty list of task files (or {REACH_OUT})")
        if not (isinstance(random, dict) and set(random) == {"seed", "count"}
                and all(isinstance(random[k], int) and not isinstance(random[k], bool) for k in random)
                and 0 <= random["seed"] < 2**32 and 0 <= random["count"] <= 1000):
            raise Usage(f"{where}.random: expected {{seed: 0..2^32-1, count: 0..1000}}")
        if not robots and random["count"] == 0:
            raise Usage(f"{where}: no arm (give robots or random arms)")
        rpaths = []
        for r in robots:
            f = shipped(r, a.data)
            if not f.is_file():
                raise Usage(f"{where}.robots: {r}: does not exist")
            rpaths.append(f)
        tpaths = []
        for t in tasks:
            if t == REACH_OUT:
                tpaths.append(REACH_OUT)
                continue
            f = shipped(t, a.data)
            if not f.is_file():
                raise Usage(f"{where}.tasks: {t}: does not exist")
            tpaths.append(f)
        out[name] = {"robots": rpaths, "random": dict(random), "tasks": tpaths}
    # Nothing of the held-out split may be in the training split.
    tr, ho = out["training"], out["heldout"]
    for r in ho["robots"]:
        if any(r.resolve() == t.resolve() for t in tr["robots"]):
            raise Usage(f"{flag}: {source}: the robot {r} is in both splits")
    for t in ho["tasks"]:
        if any(t == u if t == REACH_OUT else (u != REACH_OUT and t.resolve() == u.resolve())
               for u in tr["tasks"]):
            raise Usage(f"{flag}: {source}: the task {t} is in both splits")
    if tr["random"]["count"] and ho["random"]["count"] and tr["random"]["seed"] == ho["random"]["seed"]:
        raise Usage(f"{flag}: {source}: both splits draw random arms of seed {tr['random']['seed']}")
    return out, given


def task_info(path):
    """name and priorities of a task file, checked for what the figures
    assume: position high, orientation low."""
    try:
        t = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as e:
        raise Usage(f"{path}: cannot be read as YAML: {str(e).splitlines()[0]}")
    if not isinstance(t, dict):
        raise Usage(f"{path}: not a task mapping")
    pr = t.get("priorities", {"high": ["x", "y", "z"]})
    high = pr.get("high", ["x", "y", "z"]) if isinstance(pr, dict) else None
    if not isinstance(high, list) or sorted(high) != ["x", "y", "z"]:
        raise Usage(f"{path}: priorities.high: the benchmark reads the position as the high "
                    f"priority; give [x, y, z], got {high}")
    if "phases" in t:
        raise Usage(f"{path}: phases: the benchmark takes single-phase tasks")
    return {"name": str(t.get("name", Path(path).stem))}


def tuned_file(a, controller):
    """The settings file a controller runs with: its shipped tuned file, as
    `hmpc compare` gives it (docs/tuning.md), or none."""
    if a.tuned == "none":
        return None
    d = shipped(a.tuned, a.data)
    f = d / f"{controller}.yaml"
    if not f.is_file():
        raise Usage(f"--tuned: {f} does not exist (give a folder with hmpc.yaml, mpc.yaml, "
                    "hqp.yaml, or none)")
    return f


# --- running hmpc ------------------------------------------------------------

class Pool:
    """`jobs` hmpc processes at a time (threads that each wait on one
    child). stop() terminates every child and makes later calls raise
    Stopped."""

    def __init__(self, jobs):
        self.jobs = jobs
        self.executor = cf.ThreadPoolExecutor(max_workers=jobs)
        self.stopped = threading.Event()
        # Re-entrant: stop() runs in the signal handler, on the main thread.
        self.lock = threading.RLock()
        self.children = set()

    def call(self, argv):
        """Run argv; (exit status, stderr text). Raises Stopped."""
        # The check, the start and the registration are one step under the
        # lock that stop() takes: a child started as the stop arrives is
        # either never started or registered and terminated, never left to
        # run to its end while close() waits for it.
        with self.lock:
            if self.stopped.is_set():
                raise Stopped()
            p = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                 text=True, start_new_session=False)
            self.children.add(p)
            # A stop this thread's own signal handler made during the start.
            if self.stopped.is_set():
                p.terminate()
        try:
            _, err = p.communicate()
        finally:
            with self.lock:
                self.children.discard(p)
        if self.stopped.is_set():
            raise Stopped()
        return p.returncode, err

    def submit(self, fn, *args):
        return self.executor.submit(fn, *args)

    def stop(self):
        with self.lock:
            self.stopped.set()
            for p in list(self.children):
                if p.poll() is None:
                    p.terminate()

    def close(self):
        self.executor.shutdown(wait=True, cancel_futures=True)


def last_line(err):
    lines = [l for l in (err or "").splitlines() if l.strip()]
    return lines[-1] if lines else ""


def run_hmpc(pool, argv, what):
    rc, err = pool.call(argv)
    if rc in (130, 143):
        raise Stopped()
    if rc != 0:
        raise RunFailed(f"{what}: hmpc exit status {rc}: {last_line(err)}")


def run_figures(pool, hmpc, work, args, what):
    """One `hmpc run` into a scratch folder; its figures from summary.json
    (the folder is removed: no per-step log is kept)."""
    d = Path(tempfile.mkdtemp(prefix="run_", dir=work))
    try:
        rc, err = pool.call([hmpc, "run", *args, "--out", str(d)])
        if rc in (130, 143):
            raise Stopped()
        if rc != 0:
            return {"error": f"exit status {rc}: {last_line(err)}"}
        s = json.loads((d / "summary.json").read_text())
    finally:
        shutil.rmtree(d, ignore_errors=True)
    f = {"completed": bool(s["completed"])}
    for m, (key, stat) in METRICS.items():
        f[m] = s[key]["norm"][stat]
    v = s["joint_limit_violations"]
    f["violations"] = int(v["position"] + v["velocity"] + v["acceleration"])
    f["fallbacks"] = int(s["fallbacks"])
    f["diverged"] = bool(s.get("plant_diverged", False))
    f["solve_us_median"] = s["solve_time_us"]["median"]
    f["steps"] = int(s["steps"])
    return f


# --- arms --------------------------------------------------------------------

def random_arms(pool, hmpc, work, split, spec):
    """The random arms of `hmpc sweep --seed S` (indices 0..count-1, random
    limits), each written as a robot file; [(name, path, record)]."""
    seed, count = spec["seed"], spec["count"]
    if count == 0:
        return []
    d = work / f"sweep_{split}"
    run_hmpc(pool, [hmpc, "sweep", "--arms", ",".join(str(i) for i in range(count)), "--seed",
                    str(seed), "--speed", "100", "--out", str(d)], f"hmpc sweep --seed {seed}")
    arms = json.loads((d / "summary.json").read_text())["arms"]
    out = []
    for arm in arms:
        name = f"rand{seed}_{arm['index']:02d}"
        lim = ", ".join(f"[{lo!r}, {hi!r}]" for lo, hi in arm["position_limits"])
        text = (f"# hmpc benchmark: arm {arm['index']} of `hmpc sweep --seed {seed}` (random limits):\n"
                f"# {arm['modules']}\n"
                f"name: {name}\n"
                f"modules: {arm['modules_yaml']}\n"
                f"home: [{', '.join(repr(x) for x in arm['home'])}]\n"
                f"limits: {{position: [{lim}]}}\n")
        p = work / "arms" / f"{name}.yaml"
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
        out.append((name, p, {"seed": seed, "index": arm["index"], "modules": arm["modules"]}))
    return out


def robots_info(pool, hmpc, work, files, label, reach_out):
    """`hmpc robots FILES --out INFO [--reach-out REACH]`: {robot name:
    info JSON} and the folder of the reach-out tasks (or None)."""
    info = work / f"info_{label}"
    reach = work / f"reach_{label}" if reach_out else None
    argv = [hmpc, "robots", *map(str, files), "--out", str(info)]
    if reach:
        argv += ["--reach-out", str(reach)]
    rc, err = pool.call(argv)
    if rc in (130, 143):
        raise Stopped()
    if rc == 2:
        raise Usage(last_line(err).replace("hmpc: error: ", ""))
    if rc != 0:
        raise RunFailed(f"hmpc robots: exit status {rc}: {last_line(err)}")
    out = {}
    for f in sorted(info.glob("*.json")):
        j = json.loads(f.read_text())
        j["file_stem"] = f.stem
        out[j["robot"]] = j
    return out, reach


def safe_name(name):
    """hmpc's safe_file_name (src/io/output.cpp): letters, digits, '_', '-'
    and '.' kept, anything else '_', at most 64 characters, no leading '.'."""
    s = re.sub(r"[^A-Za-z0-9_.-]", "_", name)[:64] or "_"
    return "_" + s[1:] if s[0] == "." else s


def perturbed_home(info, arm, seed):
    """The rule of docs/benchmark.md, "Seeds": the home plus a uniform draw in
    +-HOME_PERTURBATION per joint (numpy's generator seeded by the arm and
    the seed), clipped to HOME_CLIP of the range inside the limits (never
    past the nominal home when that lies closer to a limit)."""
    rng = np.random.default_rng([seed, stats.stable_seed("home", arm)])
    home = np.asarray(info["home"], dtype=float)
    lo = np.asarray(info["limits"]["q_min"], dtype=float)
    hi = np.asarray(info["limits"]["q_max"], dtype=float)
    w = hi - lo
    q = home + rng.uniform(-HOME_PERTURBATION, HOME_PERTURBATION, size=home.size)
    return np.clip(q, np.minimum(home, lo + HOME_CLIP * w), np.maximum(home, hi - HOME_CLIP * w))


def seed_robot_file(src, work, name, home):
    """A copy of the robot file `src` named `name` with `home` (relative
    paths in it made absolute: the copy lives elsewhere)."""
    y = yaml.safe_load(Path(src).read_text())
    for k in ("urdf",):
        if k in y and isinstance(y[k], str) and "://" not in y[k] and not os.path.isabs(y[k]):
            y[k] = str((Path(src).parent / y[k]).resolve())
    y["name"] = name
    y["home"] = [float(x) for x in home]
    p = work / "seeds" / f"{name}.yaml"
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(yaml.safe_dump(y, default_flow_style=None, sort_keys=False))
    return p


# --- the benchmark -----------------------------------------------------------

def prepare(a, pool, work, splits, given, log):
    """Every arm of every split with its nominal and per-seed files, and
    every task; the list of cases (split, arm, task)."""
    arms = {}        # name -> {split, file, kind, info, seed_files, reach, seed_reach}
    for split in SPLIT_NAMES:
        sp = splits[split]
        wants_reach = REACH_OUT in sp["tasks"]
        given_robots = list(given[split].get("robots") or [])
        files = [(None, f, {"file": r}) for f, r in zip(sp["robots"], given_robots)]
        files += random_arms(pool, a.hmpc, work, split, sp["random"])
        info, reach = robots_info(pool, a.hmpc, work, [f for _, f, _ in files], split, wants_reach)
        by_file = {Path(j["source"]).resolve(): j for j in info.values()}
        for given_name, f, rec in files:
            j = by_file.get(Path(f).resolve())
            if j is None:
                raise RunFailed(f"hmpc robots wrote no info for {f}")
            name = j["robot"]
            if name in arms:
                raise Usage(f"--splits: two arms are named '{name}' ({arms[name]['file']} and {f})")
            task = reach / f"{j['file_stem']}.reach_out.yaml" if reach else None
            arms[name] = {"split": split, "file": Path(f), "kind": "random" if given_name else "file",
                          "source": rec, "info": j, "reach": task,
                          "reach_record": reach_record(task) if task else None}
        # The seeds' robot files, and their reach-out tasks.
        seed_files = []
        for name, arm in arms.items():
            if arm["split"] != split:
                continue
            arm["seed_files"] = {}
            arm["homes"] = {}
            for s in range(1, a.seeds + 1):
                home = perturbed_home(arm["info"], name, s)
                sname = f"{safe_name(name)}_seed{s}"
                arm["seed_files"][s] = seed_robot_file(arm["file"], work, sname, home)
                arm["homes"][s] = [float(x) for x in home]
                seed_files.append(arm["seed_files"][s])
        if wants_reach:
            _, sreach = robots_info(pool, a.hmpc, work, seed_files, f"{split}_seeds", True)
            for name, arm in arms.items():
                if arm["split"] == split:
                    arm["seed_reach"] = {s: sreach / f"{Path(p).stem}.reach_out.yaml"
                                         for s, p in arm["seed_files"].items()}
        log(f"benchmark: {split}: {sum(1 for x in arms.values() if x['split'] == split)} arms, "
            f"tasks {', '.join(t if t == REACH_OUT else Path(t).stem for t in sp['tasks'])}")
    tasks = {}
    for split in SPLIT_NAMES:
        for t in splits[split]["tasks"]:
            if t == REACH_OUT:
                tasks[REACH_OUT] = {"name": REACH_OUT, "file": None}
            else:
                ti = task_info(t)
                if ti["name"] in tasks:
                    raise Usage(f"--splits: two tasks are named '{ti['name']}'")
                tasks[ti["name"]] = {"name": ti["name"], "file": Path(t)}
    cases = []
    for split in SPLIT_NAMES:
        tnames = [REACH_OUT if t == REACH_OUT else task_info(t)["name"] for t in splits[split]["tasks"]]
        for name, arm in arms.items():
            if arm["split"] == split:
                for t in tnames:
                    cases.append({"split": split, "arm": name, "task": t})
    return arms, tasks, cases


def task_file(arms, tasks, arm, task, seed=None):
    if task == REACH_OUT:
        return arms[arm]["reach"] if seed is None else arms[arm]["seed_reach"][seed]
    return tasks[task]["file"]


def oracle_args(arms, tasks, case, k):
    return ["--robot", str(arms[case["arm"]]["file"]),
            "--task", str(task_file(arms, tasks, case["arm"], case["task"])),
            "--speed", repr(stats.ladder_speed(k)), "--controller", ORACLE]


def controller_args(a, arms, tasks, case, k, controller, seed):
    args = ["--robot", str(arms[case["arm"]]["seed_files"][seed]),
            "--task", str(task_file(arms, tasks, case["arm"], case["task"], seed)),
            "--speed", repr(stats.ladder_speed(k)), "--controller", controller,
            "--plant", "mujoco", "--servo", a.servo,
            "--noise-q", repr(NOISE_Q), "--noise-v", repr(NOISE_V),
            "--model-error", repr(MODEL_ERROR), "--seed", str(seed)]
    f = tuned_file(a, controller)
    if f is not None:
        args += ["--settings", str(f)]
    return args


def speed_roles(edge):
    """{ladder step k: [roles]} of a case, in ascending k: one step slower
    than the edge and the edge; without an edge, the task as written
    (k = 0) only. The task as written is not run beside an edge
    (docs/decisions.md, "The task as written as a third speed")."""
    if edge is None:
        return {0: ["nominal"]}
    return {edge - 1: ["slower"], edge: ["edge"]}


def source_cases(a, splits, arms, cases):
    """With --edges FROM: FROM's record of each case, in the order of
    `cases`, after checking that this build made FROM's arms and tasks
    (benchmark_source.check_inputs). Without it: None."""
    if a.source is None:
        return None
    try:
        bsource.check_inputs(a.source, arms, task_files_of(splits))
        return bsource.case_records(a.source, cases, speed_roles)
    except bsource.SourceError as e:
        raise Usage(f"--edges: {e}")


def task_files_of(splits):
    """{split: [task file, or None for the reach-out task]}."""
    return {sp: [None if t == REACH_OUT else t for t in splits[sp]["tasks"]] for sp in SPLIT_NAMES}


def run_benchmark(a, pool, work, splits, given, log):
    t0 = time.monotonic()
    arms, tasks, cases = prepare(a, pool, work, splits, given, log)
    sources = source_cases(a, splits, arms, cases)
    n_cases = len(cases)
    log(f"benchmark: {n_cases} cases (arm x task), {a.seeds} seeds, {a.jobs} jobs; "
        f"controllers on mujoco / servo {a.servo}, the oracle on the kinematic plant")
    oracle_runs = {}      # (arm, task, k) -> figures
    oracle_lock = threading.Lock()

    def oracle(case, k):
        key = (case["arm"], case["task"], k)
        with oracle_lock:
            if key in oracle_runs:
                return oracle_runs[key]
        f = run_figures(pool, a.hmpc, work, oracle_args(arms, tasks, case, k),
                        f"oracle {case['arm']} {case['task']}")
        with oracle_lock:
            oracle_runs[key] = f
        return f

    def bisect(i):
        case = cases[i]
        t = time.monotonic()
        if sources is not None:
            rec = sources[i]
            return rec["edge_k"], {int(k): bool(ok) for k, ok in rec["probes"]}, 0.0
        edge, probes = stats.find_edge(lambda k: oracle(case, k).get("completed", False),
                                       stats.ladder_steps(), start=0)
        return edge, probes, time.monotonic() - t

    # Phase 1: the edges (each case's bisection is sequential; cases run in
    # parallel). Phase 2 starts each case's runs as soon as its edge is known.
    runs = {}             # (case index, k, runner, seed) -> figures
    pending = {}          # future -> (kind, payload)
    done_runs = {}        # case index -> runs left
    edges = {}
    t_edges = time.monotonic()
    for i, c in enumerate(cases):
        pending[pool.submit(bisect, i)] = ("edge", i)
    n_edges = 0
    n_cases_done = 0
    while pending:
        done, _ = cf.wait(list(pending), timeout=0.5, return_when=cf.FIRST_COMPLETED)
        if pool.stopped.is_set():
            raise Stopped()
        for fut in done:
            kind, payload = pending.pop(fut)
            try:
                value = fut.result()
            except Stopped:
                raise
            if kind == "edge":
                i = payload
                c = cases[i]
                edge, probes, secs = value
                n_edges += 1
                edges[i] = {"edge": edge, "probes": probes, "seconds": secs}
                pr = ", ".join(f"{stats.ladder_speed(k):.3g} {'yes' if ok else 'no'}" for k, ok in probes.items())
                how = f"from {a.edges}" if sources is not None else f"{secs:.1f} s"
                log(f"edge  [{n_edges:3d}/{n_cases}] {c['split']:8s} {c['arm']:16s} {c['task']:13s} "
                    f"{'none' if edge is None else f'{stats.ladder_speed(edge):.3g}':>5s}  (oracle: {pr}; {how})")
                jobs = []
                for k in speed_roles(edge):
                    if ORACLE in a.runners:
                        jobs.append((k, ORACLE, 0))
                    for ctl in CONTROLLERS:
                        if ctl in a.runners:
                            for s in range(1, a.seeds + 1):
                                jobs.append((k, ctl, s))
                done_runs[i] = len(jobs)
                for k, r, s in jobs:
                    if r == ORACLE:
                        fut2 = pool.submit(oracle, c, k)
                    else:
                        fut2 = pool.submit(run_figures, pool, a.hmpc, work,
                                           controller_args(a, arms, tasks, c, k, r, s),
                                           f"{r} {c['arm']} {c['task']}")
                    pending[fut2] = ("run", (i, k, r, s))
            else:
                i, k, r, s = payload
                runs[(i, k, r, s)] = value
                done_runs[i] -= 1
                if done_runs[i] == 0:
                    n_cases_done += 1
                    log(case_line(cases[i], edges[i]["edge"], runs, i, a.seeds, a.runners,
                                  n_cases_done, n_cases, time.monotonic() - t0))
    wall = time.monotonic() - t0
    return arms, tasks, cases, sources, edges, runs, wall, t_edges - t0


def case_line(c, edge, runs, i, seeds, runners, n, total, elapsed):
    """The progress line of a finished case: per speed, what each runner
    that ran completed."""
    parts = []
    for k, roles in speed_roles(edge).items():
        o = runs.get((i, k, ORACLE, 0), {})
        cells = [f"oracle {'yes' if o.get('completed') else 'no'}"] if ORACLE in runners else []
        for ctl in (r for r in CONTROLLERS if r in runners):
            ok = sum(1 for s in range(1, seeds + 1) if runs.get((i, k, ctl, s), {}).get("completed"))
            cells.append(f"{ctl} {ok}/{seeds}")
        parts.append(f"x{stats.ladder_speed(k):.3g}: " + " ".join(cells))
    m, s = divmod(int(elapsed), 60)
    return f"case  [{n:3d}/{total}] {c['split']:8s} {c['arm']:16s} {c['task']:13s} " + " | ".join(parts) + f"  ({m}:{s:02d})"


# --- results -----------------------------------------------------------------

def sig(x, digits=6):
    """x rounded to `digits` significant digits (summary.json stays small)."""
    if x is None or isinstance(x, (bool, int)) or not math.isfinite(x) or x == 0:
        return x
    return float(f"{x:.{digits}g}")


def summarise(a, given_splits, splits, arms, tasks, cases, sources, edges, runs, wall, t_edges,
              started_load):
    """summary.json's content: the conditions, the splits, every case with
    its edge and, per speed and runner, the seeds' figures and the medians
    with their intervals (a runner not run: --edges FROM's entry, marked
    `carried_over`); who is ahead per split."""
    origin = None if a.source is None else {
        "summary": a.source["_shown"], "summary_path": a.source["_path"],
        "hmpc_commit": a.source["conditions"].get("hmpc_commit")}
    out_cases = []
    for i, c in enumerate(cases):
        e = edges[i]
        speeds = []
        for k, roles in speed_roles(e["edge"]).items():
            per = {}
            for r in RUNNERS:
                if r not in a.runners:
                    theirs = next(sp for sp in sources[i]["speeds"] if sp["k"] == k)
                    entry = copy.deepcopy(theirs["runners"][r])
                    # Where the figures were run (kept through a chain of --edges).
                    entry.setdefault("carried_over", origin)
                    per[r] = entry
                    continue
                seeds = [0] if r == ORACLE else list(range(1, a.seeds + 1))
                figs = [runs.get((i, k, r, s), {"error": "not run"}) for s in seeds]
                ok = [f for f in figs if "error" not in f]
                entry = {"seeds": seeds,
                         "completed": sum(1 for f in ok if f["completed"]),
                         "completed_by_seed": [f["completed"] if "error" not in f else None
                                               for f in figs],
                         "runs": len(ok),
                         "errors": [f["error"] for f in figs if "error" in f],
                         "values": {m: [sig(f[m]) for f in ok] for m in
                                    list(METRICS) + ["violations", "fallbacks", "solve_us_median"]},
                         "diverged": sum(1 for f in ok if f["diverged"]),
                         "stats": {}}
                for m in METRICS:
                    v = [f[m] for f in ok]
                    if v:
                        entry["stats"][m] = [sig(x) for x in stats.bootstrap_median(
                            v, stats.stable_seed(c["arm"], c["task"], k, r, m), a.resamples)]
                per[r] = entry
            speeds.append({"k": k, "speed": stats.ladder_speed(k), "roles": roles, "runners": per})
        out_cases.append({"split": c["split"], "arm": c["arm"], "task": c["task"],
                          "edge_k": e["edge"],
                          "edge_speed": None if e["edge"] is None else stats.ladder_speed(e["edge"]),
                          "edge_capped": e["edge"] == stats.LADDER_MAX,
                          "probes": [[k, ok] for k, ok in e["probes"].items()],
                          "speeds": speeds})
    ahead = {}
    for split in SPLIT_NAMES:
        ahead[split] = {}
        for m in ("e_high_median", "e_sec_median", "e_high_max"):
            ahead[split][m] = {}
            for role in ROLE_ORDER + ["all"]:
                cells = [{"stats": {r: sp["runners"][r]["stats"] for r in CONTROLLERS}}
                         for c in out_cases if c["split"] == split for sp in c["speeds"]
                         if role == "all" or role in sp["roles"]]
                w, n = stats.who_is_ahead(cells, CONTROLLERS, m)
                ahead[split][m][role] = {"ahead": w, "compared": n}
    arm_rec = {}
    for name, arm in arms.items():
        j = arm["info"]
        arm_rec[name] = {"split": arm["split"], "kind": arm["kind"],
                         "file": arm["source"].get("file") if arm["kind"] == "file" else f"arms/{name}.yaml",
                         "dof": j["dof"], "reach_m": sig(j["reach_m"]),
                         # Homes exact (repr): at the edge a run's completion can
                         # turn on 1e-7 rad of its start (docs/benchmark.md).
                         "home": [float(x) for x in j["home"]],
                         "file_sha256": bsource.file_sha256(arm["file"]),
                         "model": bsource.model_record(j),
                         "seed_homes": {str(s): [float(x) for x in h]
                                        for s, h in arm["homes"].items()},
                         **({"random": arm["source"]} if arm["kind"] == "random" else {})}
        if arm.get("reach"):
            arm_rec[name]["reach_out"] = arm["reach_record"]
    tuned = {}
    for c in CONTROLLERS:
        if c in a.carried:
            tuned[c] = a.source["conditions"]["controllers"]["settings"][c]
        else:
            tuned[c] = None if tuned_file(a, c) is None else f"{a.tuned}/{c}.yaml"
    label = "hmpc benchmark" + (" --quick" if a.quick else "")
    if a.source is not None:
        label = (f"{a.source['benchmark'].split(' --edges')[0]} --edges"
                 + (f" --runners {','.join(a.runners)}" if a.carried else ""))
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return {
        "benchmark": label,
        "conditions": {
            "controllers": {"plant": "mujoco", "servo": a.servo,
                            "noise_q_rad": NOISE_Q, "noise_v_rad_s": NOISE_V, "model_error": MODEL_ERROR,
                            "home_perturbation_rad": HOME_PERTURBATION, "home_clip_of_range": HOME_CLIP,
                            "settings": tuned, "controller_informed": True},
            "oracle": {"plant": "kinematic", "servo": "none", "home": "nominal",
                       "disturbances": "none (the oracle plans on the kinematic plant)"},
            "edge": {"runner": ORACLE, "plant": "kinematic", "home": "nominal",
                     "ladder": {"k_min": stats.LADDER_MIN, "k_max": stats.LADDER_MAX,
                                "speed": "2^(k/2)"},
                     "rule": "the largest ladder speed at which the oracle completes (bisection, "
                             "first probe at speed 1)"},
            "seeds": a.seeds,
            **({"edges_from": {**origin, "runners_run": a.runners, "carried_over": a.carried}}
               if a.source is not None else {}),
            "statistics": {"centre": "median over seeds",
                           "interval": f"percentile bootstrap {int(stats.CONFIDENCE * 100)} %",
                           "resamples": a.resamples,
                           "resample_seed": "crc32 of arm/task/k/runner/metric",
                           "ahead": "intervals do not overlap; lower is better"},
            "completion": "every step's high-priority error within 0.01 m (hmpc run's default)",
            "machine": {**machine(), "load_average_at_start": started_load},
            "hmpc_commit": git_commit(),
            "wall_seconds": round(wall, 1),
            "edge_phase_seconds_to_first_case": round(t_edges, 1),
            "children_cpu_seconds": round(usage.ru_utime + usage.ru_stime, 1),
            "jobs": a.jobs,
        },
        "splits": {s: {"robots": list(given_splits[s].get("robots") or []),
                       "random": splits[s]["random"],
                       "tasks": [REACH_OUT if t == REACH_OUT else task_info(t)["name"]
                                 for t in splits[s]["tasks"]],
                       "task_files": [None if t == REACH_OUT else str(given)
                                      for t, given in zip(splits[s]["tasks"], given_splits[s]["tasks"])],
                       "task_sha256": [None if t is None else bsource.file_sha256(t)
                                       for t in task_files_of(splits)[s]],
                       "arms": [n for n, x in arms.items() if x["split"] == s]}
                   for s in SPLIT_NAMES},
        "runners": RUNNERS,
        "metrics": {"e_high_median": "median over the run of the high-priority (position) error norm, m",
                    "e_high_max": "its maximum over the run, m",
                    "e_sec_median": "median over the run of the secondary (orientation) error norm, rad"},
        "arms": arm_rec,
        "cases": out_cases,
        "ahead": ahead,
    }


def reach_record(path):
    """The reach-out task's distance, direction, sigmas and stop reason, from
    the header and body of its file."""
    text = Path(path).read_text()
    rec = {}
    m = re.search(r"# ([0-9.]+) m along \[([^\]]+)\]", text)
    if m:
        rec["distance_m"] = float(m.group(1))
        rec["direction"] = [float(x) for x in m.group(2).split(",")]
    m = re.search(r"sigma_min\(J_pos\) ([0-9.eE+-]+) m/rad at home, ([0-9.eE+-]+) at the far point", text)
    if m:
        rec["sigma_home"] = float(m.group(1))
        rec["sigma_end"] = float(m.group(2))
    m = re.search(r"# stopped by: (\w+)", text)
    if m:
        rec["stopped_by"] = m.group(1)
    return rec


def write_outputs(staging, summary, arms, log):
    import benchmark_report as report
    (staging / "summary.json").write_text(json.dumps(summary, indent=1, sort_keys=True) + "\n")
    (staging / "arms").mkdir()
    (staging / "reach_out").mkdir()
    for name, arm in arms.items():
        if arm["kind"] == "random":
            shutil.copy(arm["file"], staging / "arms" / f"{name}.yaml")
        if arm.get("reach"):
            shutil.copy(arm["reach"], staging / "reach_out" / f"{safe_name(name)}.yaml")
    report.write_report(staging, summary)


# --- main --------------------------------------------------------------------

def check_out(a):
    out = Path(a.out)
    if out.exists() and not out.is_dir():
        raise Usage(f"--out: '{a.out}' exists and is not a directory")
    parent = out.resolve().parent
    if not parent.is_dir():
        raise Usage(f"--out: the parent folder {parent} does not exist")
    return out.resolve()


class StopRequest:
    """What SIGINT / SIGTERM do. The handler records the first signal and
    stops the pool (its children are terminated). While the pool runs
    (`raising` False) that is all: an exception raised on the main thread
    inside the executor's or a lock's internals (pool.submit) can leave a
    lock held and hang the pool's shutdown, so the main thread raises
    Stopped itself (the run loop checks every 0.5 s; a call returns when its
    child is terminated). Otherwise the handler raises Stopped at once."""

    def __init__(self):
        self.signal = 0
        self.pool = None
        self.raising = True

    def handler(self, sig, frame):
        if not self.signal:
            self.signal = sig
        if self.pool is not None:
            self.pool.stop()
        if self.raising:
            raise Stopped()


def main(argv):
    state = StopRequest()
    signal.signal(signal.SIGINT, state.handler)
    signal.signal(signal.SIGTERM, state.handler)
    staging = work = None
    pool = None
    try:
        try:
            load = [round(x, 2) for x in os.getloadavg()]
        except OSError:
            load = None
        a = parse_args(argv)
        if not os.access(a.hmpc, os.X_OK):
            raise Usage(f"--hmpc: {a.hmpc} is not an executable")
        splits, given = load_splits(a)
        for c in CONTROLLERS:
            if c in a.runners:
                tuned_file(a, c)
        for s in SPLIT_NAMES:
            for t in splits[s]["tasks"]:
                if t != REACH_OUT:
                    task_info(t)
        out = check_out(a)
        remove_stale_staging(out, lambda m: print(m, flush=True), ("benchmark", "benchmark"))
        staging = Path(tempfile.mkdtemp(prefix=staging_prefix(out), dir=out.parent))
        work = Path(tempfile.mkdtemp(prefix="hmpc_benchmark_"))
        state.raising = False
        pool = Pool(a.jobs)
        state.pool = pool
        if state.signal:
            raise Stopped()

        def log(msg):
            print(msg, flush=True)

        arms, tasks, cases, sources, edges, runs, wall, t_edges = run_benchmark(a, pool, work, splits,
                                                                                 given, log)
        state.raising = True
        if state.signal:
            raise Stopped()
        summary = summarise(a, given, splits, arms, tasks, cases, sources, edges, runs, wall, t_edges,
                            load)
        write_outputs(staging, summary, arms, log)
        commit(staging, out, (signal.SIGINT, signal.SIGTERM))
        staging = None
        log(f"benchmark: wrote {a.out}/summary.json, report.md, figures ({wall / 60:.1f} min)")
        return 0
    except Usage as e:
        print(f"hmpc benchmark: error: {str(e).splitlines()[0]}", file=sys.stderr)
        return 2
    except Stopped:
        sig = state.signal or signal.SIGINT
        print(f"hmpc benchmark: stopped by {signal.Signals(sig).name}; no output written", file=sys.stderr)
        return 128 + sig
    except Exception as e:  # noqa: BLE001
        if state.signal:
            sig = state.signal
            print(f"hmpc benchmark: stopped by {signal.Signals(sig).name}; no output written",
                  file=sys.stderr)
            return 128 + sig
        import traceback
        traceback.print_exc()
        print(f"hmpc benchmark: internal error: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        if pool is not None:
            pool.stop()
            pool.close()
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
        if work is not None:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
