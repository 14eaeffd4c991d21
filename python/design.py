"""hmpc design: which arm for this task? A morphology search with hmpc as the
judge (docs/design.md).

Usage (normally through `hmpc design`, which passes --hmpc itself):
  design.py --hmpc HMPC --task T [--task T2 ...] [--speeds 1,2.5 ...]
            --modules CATALOGUE.yaml [--dof 4..7] [--budget N] [--seed S [S ...]]
            --out DIR [--engine local|ray] [--workers N] [--ray-address ADDR]
            [--plant kinematic|mujoco] [--servo NAME] [--method both|cma|random]
            [--population P] [--top K] [--retries R]

Exit status: 0 done; 2 bad input (one line naming the file or flag and the
field); 1 internal error; 130 / 143 / 129 when stopped by SIGINT / SIGTERM /
SIGHUP, and 143 when the `hmpc design` that started it dies, even by SIGKILL
(HMPC_DESIGN_PARENT, PR_SET_PDEATHSIG); a stopped search leaves no output
file (everything is written into a staging folder beside DIR,
`.DIR.partial-HOST-PID-XXXXXXXX`, and moved into DIR at the end). A search
killed by a signal that cannot be caught (SIGKILL) leaves its staging
folder behind; the next search with the same DIR removes it once its owner
(that host's process PID) is gone (remove_stale_staging).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import design_engine as engine_mod  # noqa: E402
import design_eval  # noqa: E402
import design_report as report  # noqa: E402
import design_search as search  # noqa: E402
from design_space import InputError, Space, load_catalogue  # noqa: E402
import staging as staging_mod  # noqa: E402
from staging import staging_prefix  # noqa: E402

MAX_BUDGET = 100000   # candidates per search
MAX_SEEDS = 100
MAX_DOF = 12          # as hmpc sweep's random arms
OUTPUTS = ["ranking.md", "ranking.json", "search.json", "convergence.png", "best"]


class Usage(Exception):
    """Bad command line: exit 2 with `design: error: FLAG: MESSAGE`."""


def parse_dof(text):
    m = re.fullmatch(r"\s*(\d+)\s*(?:\.\.\s*(\d+)\s*)?", text)
    if not m:
        raise Usage(f"--dof: expected N or MIN..MAX, got '{text}'")
    lo = int(m.group(1))
    hi = int(m.group(2)) if m.group(2) else lo
    if not 1 <= lo <= hi <= MAX_DOF:
        raise Usage(f"--dof: need 1 <= MIN <= MAX <= {MAX_DOF}, got '{text}'")
    return lo, hi


def parse_speeds(text):
    out = []
    for part in text.split(","):
        try:
            v = float(part)
        except ValueError:
            raise Usage(f"--speeds: expected numbers separated by commas, got '{text}'")
        if not (math.isfinite(v) and 0 < v <= 100):
            raise Usage(f"--speeds: each speed must be in (0, 100], got '{part.strip()}'")
        out.append(v)
    if len(set(out)) != len(out):
        raise Usage(f"--speeds: a speed is given twice in '{text}'")
    return out


class Parser(argparse.ArgumentParser):
    def error(self, message):
        raise Usage(message)


def parse_args(argv):
    ap = Parser(prog="hmpc design", description=__doc__.splitlines()[0])
    ap.add_argument("--hmpc", required=True, help="the hmpc executable that scores candidates")
    ap.add_argument("--task", action="append", required=True, help="task YAML (repeat for several)")
    ap.add_argument("--speeds", action="append",
                    help="comma-separated speeds (hmpc run --speed) every task is scored at; once "
                         "for all tasks or once per --task, in order (default 1,2.5)")
    ap.add_argument("--modules", required=True, help="module catalogue YAML (catalogues/modules.yaml)")
    ap.add_argument("--dof", default="4..7", help="active modules, N or MIN..MAX")
    ap.add_argument("--budget", type=int, default=200, help="candidates per search (method x seed)")
    ap.add_argument("--seed", type=int, nargs="+", default=[1], help="one search per seed")
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--engine", choices=["local", "ray"], default="local")
    ap.add_argument("--workers", type=int, default=None,
                    help="local: pool processes (default: cores); ray without --ray-address: the "
                         "local cluster's CPUs")
    ap.add_argument("--ray-address", default=None,
                    help="a running Ray cluster (ray start --head); default: the one on this "
                         "machine if any, else a new local one")
    ap.add_argument("--plant", choices=["kinematic", "mujoco"], default="kinematic")
    ap.add_argument("--servo", default=None, help="passed to hmpc run --servo (when it has it)")
    ap.add_argument("--method", choices=["both", "cma", "random"], default="both")
    ap.add_argument("--population", type=int, default=None, help="CMA population (default: cmaes')")
    ap.add_argument("--top", type=int, default=3, help="best arms exported with files and figures")
    ap.add_argument("--retries", type=int, default=2, help="attempts after a worker dies")
    a = ap.parse_args(argv)
    if not 1 <= a.budget <= MAX_BUDGET:
        raise Usage(f"--budget: must be in [1, {MAX_BUDGET}], got {a.budget}")
    if not 1 <= len(a.seed) <= MAX_SEEDS or len(set(a.seed)) != len(a.seed):
        raise Usage(f"--seed: give 1 to {MAX_SEEDS} different seeds")
    if any(not 0 <= s < 2**32 for s in a.seed):
        raise Usage("--seed: each seed must be in [0, 2^32)")
    if a.workers is not None and not 1 <= a.workers <= 4096:
        raise Usage(f"--workers: must be in [1, 4096], got {a.workers}")
    if a.population is not None and not 2 <= a.population <= 10000:
        raise Usage(f"--population: must be in [2, 10000], got {a.population}")
    if not 0 <= a.top <= 50:
        raise Usage(f"--top: must be in [0, 50], got {a.top}")
    if not 0 <= a.retries <= 10:
        raise Usage(f"--retries: must be in [0, 10], got {a.retries}")
    if a.ray_address is not None and a.engine != "ray":
        raise Usage("--ray-address: only with --engine ray")
    a.dof_min, a.dof_max = parse_dof(a.dof)
    speeds = [parse_speeds(s) for s in (a.speeds or ["1,2.5"])]
    if len(speeds) not in (1, len(a.task)):
        raise Usage(f"--speeds: give it once (every task) or once per --task ({len(a.task)}), "
                    f"got {len(speeds)}")
    a.task_speeds = speeds * len(a.task) if len(speeds) == 1 else speeds
    return a


def check_servo(hmpc, servo):
    """--servo is passed to hmpc run only if that run accepts it."""
    if servo is None:
        return
    p = subprocess.run([hmpc, "run", "--help"], capture_output=True, text=True)
    if "--servo" not in p.stdout:
        raise Usage(f"--servo: this hmpc run has no --servo option (see {hmpc} run --help); "
                    "leave --servo out")


def load_tasks(hmpc, a):
    """[{name, text, speeds, path}] of the --task files (read once: the
    evaluations get the text, so workers need no shared files)."""
    tasks, names = [], set()
    for path, speeds in zip(a.task, a.task_speeds):
        p = Path(path)
        try:
            text = p.read_text()
        except FileNotFoundError:
            raise InputError(path, "file", "does not exist")
        except IsADirectoryError:
            raise InputError(path, "file", "is a directory")
        except (OSError, UnicodeDecodeError) as e:
            raise InputError(path, "file", f"cannot be read: {e}")
        name = p.stem
        while name in names:
            name += "_"
        names.add(name)
        tasks.append({"name": name, "text": text, "speeds": speeds, "path": str(p)})
    return tasks


def validate_tasks(hmpc, tasks):
    """Each task at each speed must load in hmpc: a probe run of the lab's
    6-DoF arm (robots/D.yaml's modules) on it; a refusal (exit 2, naming
    the task file and field) is bad input before any search starts."""
    with tempfile.TemporaryDirectory(prefix="hmpc_design_probe_") as tmp:
        probe = Path(tmp) / "probe.yaml"
        probe.write_text("name: probe\nmodules: [yaw, elbow, yaw, elbow, yaw, elbow, "
                         "{end_effector: 0.189}]\nhome: [0, 0.5, 0, 1.0, 0, 1.5]\n")
        for t in tasks:
            for s in t["speeds"]:
                p = subprocess.run([hmpc, "run", "--robot", str(probe), "--task", t["path"], "--speed",
                                    repr(s), "--out", str(Path(tmp) / "run")],
                                   capture_output=True, text=True)
                if p.returncode == 2:
                    lines = [l for l in p.stderr.splitlines() if l.strip()]
                    raise Usage(lines[-1].replace("hmpc: error: ", "") if lines
                                else f"--task: {t['path']} refused at speed {s:g}")
                if p.returncode in (130, 143):
                    raise KeyboardInterrupt()
                if p.returncode != 0:
                    raise RuntimeError(f"probe run of {t['path']} exit status {p.returncode}: {p.stderr[-300:]}")


class Stop:
    """SIGINT/SIGTERM: remember the signal and stop the engine."""

    def __init__(self):
        self.signal = 0
        self.engine = None

    def __call__(self, sig, frame):
        if not self.signal:
            self.signal = sig
        if self.engine is not None:
            self.engine.stop()


def prepare(a):
    """Everything a search needs from the inputs, checked (InputError / Usage)."""
    cat = load_catalogue(a.modules)
    actives = sum(k.count for k in cat.kinds if k.type in ("yaw", "elbow"))
    if actives < a.dof_min:
        raise InputError(a.modules, "modules",
                         f"holds {actives} active modules (yaw, elbow); --dof asks for at least {a.dof_min}")
    check_servo(a.hmpc, a.servo)
    tasks = load_tasks(a.hmpc, a)
    validate_tasks(a.hmpc, tasks)
    space = Space(cat, a.dof_min, a.dof_max)
    holdings = (sum(k.count for k in cat.kinds), sum(k.count * k.mass for k in cat.kinds),
                sum(k.count * k.cost for k in cat.kinds))
    return {"cat": cat, "tasks": tasks, "space": space, "holdings": holdings,
            "methods": ["cma", "random"] if a.method == "both" else [a.method]}


def make_engine(a):
    temp = None
    if a.engine == "ray" and not a.ray_address:
        temp = tempfile.mkdtemp(prefix="hmpc_ray_")
    return engine_mod.make_engine(a.engine, workers=a.workers, address=a.ray_address,
                                  python_path=str(HERE), temp_dir=temp)


def search_all(ctx, a, eng, scratch=None, log=print):
    """Run every search (method x seed) to its budget on `eng`; returns
    ({(method, seed): [record]}, [round timing]). Deterministic in the
    seeds: each search sees only its own candidates' results, in order.
    scratch: the folder the evaluations make their own folders in (None:
    the system's temporary folder)."""
    space, tasks, holdings = ctx["space"], ctx["tasks"], ctx["holdings"]
    searches, seeds = [], []
    for seed in a.seed:
        cma = search.CmaSearch(space, seed, a.budget, a.population)
        for m in ctx["methods"]:
            searches.append(cma if m == "cma" else search.RandomSearch(space, seed, a.budget, cma.batch))
            seeds.append(seed)
    records = {(s.method, seed): [] for s, seed in zip(searches, seeds)}
    task_jobs = [{"name": t["name"], "text": t["text"], "speeds": t["speeds"]} for t in tasks]
    t0 = time.perf_counter()
    rounds = []
    while not all(s.done() for s in searches):
        batch = []   # (search index, handle, record)
        for si, s in enumerate(searches):
            if s.done():
                continue
            own = records[(s.method, seeds[si])]
            for handle, g in s.ask():
                cand = space.decode(*g)
                rec = {"id": f"{s.method}-s{seeds[si]}-{len(own):05d}", "method": s.method,
                       "seed": seeds[si], "index": len(own),
                       "genotype": {"x": [float(v) for v in g[0]], "z": [int(v) for v in g[1]],
                                    "c": [int(v) for v in g[2]]},
                       "candidate": cand_dict(cand), "totals": list(space.totals(cand))}
                own.append(rec)
                batch.append((si, handle, rec))
                why = space.over_catalogue(cand)
                if why:
                    rec["result"] = {"status": "rejected", "reason": why, "runs": []}
        jobs = [{"id": rec["id"], "hmpc": a.hmpc, "candidate": rec["candidate"], "tasks": task_jobs,
                 "plant": a.plant, "servo": a.servo, "scratch": scratch}
                for _, _, rec in batch if "result" not in rec]
        todo = [rec for _, _, rec in batch if "result" not in rec]
        tr = time.perf_counter()
        outcomes = eng.map(design_eval.timed_evaluate, jobs, retries=a.retries)
        rounds.append({"jobs": len(jobs), "seconds": time.perf_counter() - tr})
        for rec, o in zip(todo, outcomes):
            rec["result"] = o.value if o.ok else {"status": "failed", "reason": o.error, "runs": []}
            rec["attempts"] = o.attempts
        told = {}
        for si, handle, rec in batch:
            J, terms = search.score(rec["result"], rec["totals"], holdings, a.plant)
            rec["score"], rec["terms"] = J, terms
            told.setdefault(si, ([], []))
            told[si][0].append(handle)
            told[si][1].append(search.REJECTED if J is None else J)
        for si, (handles, values) in told.items():
            searches[si].tell(handles, values)
        done = sum(len(v) for v in records.values())
        log(f"design: {done}/{len(searches) * a.budget} candidates ({time.perf_counter() - t0:.0f} s)")
    return records, rounds, (searches[0].batch if searches else None)


def run(a, stop, staging):
    ctx = prepare(a)
    eng = make_engine(a)
    stop.engine = eng
    if stop.signal:
        eng.stop()
    t0 = time.perf_counter()
    # The evaluations' folders, inside the staging folder: gone with it, also
    # after a worker killed mid-run (design_eval.evaluate).
    scratch = staging / "scratch"
    scratch.mkdir()
    try:
        records, rounds, population = search_all(ctx, a, eng, str(scratch),
                                                 log=lambda m: print(m, flush=True))
    except engine_mod.Stopped:
        raise KeyboardInterrupt()
    finally:
        stop.engine = None
        workers = eng.workers
        eng.close()
    shutil.rmtree(scratch, ignore_errors=True)
    wall = time.perf_counter() - t0
    info = {"tasks": [{"name": t["name"], "file": t["path"], "speeds": sorted(t["speeds"])} for t in ctx["tasks"]],
            "catalogue": ctx["cat"].path, "dof": [a.dof_min, a.dof_max], "budget": a.budget,
            "seeds": a.seed, "methods": ctx["methods"], "engine": a.engine, "workers": workers,
            "plant": a.plant, "servo": a.servo, "population": population, "top": a.top,
            "wall_seconds": wall, "rounds": rounds, "holdings": ctx["holdings"]}
    report.write_all(staging, records, info, ctx["space"], ctx["tasks"], a, stop)


def ranking_of(records):
    """[(id, J)] of the scored candidates, best first (ties by id): what the
    engines must agree on."""
    scored, _ = report.ranked(records)
    return [(r["id"], r["score"]) for r in scored]


def cand_dict(c):
    return {"modules": [list(m) for m in c.modules], "modules_yaml": c.modules_yaml(),
            "describe": c.describe(), "dof": c.dof, "home": c.home, "mount_xyz": c.mount_xyz,
            "mount_rpy": c.mount_rpy}


def remove_stale_staging(out, log=print):
    """The staging folders of earlier searches into `out` whose owner is gone
    (staging.remove_stale_staging), removed; returns them."""
    return staging_mod.remove_stale_staging(out, log, ("design", "search"))


def check_out(a):
    out = Path(a.out)
    if out.exists() and not out.is_dir():
        raise Usage(f"--out: '{a.out}' exists and is not a directory")
    inputs = {Path(p).resolve() for p in a.task + [a.modules]}
    for name in OUTPUTS:
        t = (out / name).resolve()
        for i in inputs:
            if i == t or t in i.parents:
                raise Usage(f"--out: writing {out / name} would replace the input {i}")
    parent = out.resolve().parent
    if not parent.is_dir():
        raise Usage(f"--out: the parent folder {parent} does not exist")
    return out


STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def stop_with_launcher():
    """Run by `hmpc design` (which puts its pid in HMPC_DESIGN_PARENT): be
    sent SIGTERM when that process dies, however it dies (SIGKILL, or a
    SIGHUP that it does not catch), so the search stops and cleans up instead
    of running on as an orphan; a launcher already gone is the same."""
    parent = os.environ.pop("HMPC_DESIGN_PARENT", None)
    if not parent:
        return
    import ctypes
    ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM, 0, 0, 0)  # PR_SET_PDEATHSIG
    if str(os.getppid()) != parent:
        signal.raise_signal(signal.SIGTERM)


def main(argv):
    stop = Stop()
    for sig in STOP_SIGNALS:
        signal.signal(sig, stop)
    stop_with_launcher()
    staging = None
    try:
        a = parse_args(argv)
        out = check_out(a).resolve()
        remove_stale_staging(out, log=lambda m: print(m, flush=True))
        staging = Path(tempfile.mkdtemp(prefix=staging_prefix(out), dir=out.parent))
        if stop.signal:
            raise KeyboardInterrupt()
        run(a, stop, staging)
        if stop.signal:
            raise KeyboardInterrupt()
        staging_mod.commit(staging, out, STOP_SIGNALS)
        staging = None
        print(f"design: wrote {a.out}/ranking.md, ranking.json, search.json, convergence.png, best/")
        return 0
    except (Usage, InputError) as e:
        print(f"hmpc design: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        sig = stop.signal or signal.SIGINT
        print(f"hmpc design: stopped by {signal.Signals(sig).name}; no output written", file=sys.stderr)
        return 128 + sig
    except Exception as e:  # noqa: BLE001
        if stop.signal:
            sig = stop.signal
            print(f"hmpc design: stopped by {signal.Signals(sig).name}; no output written", file=sys.stderr)
            return 128 + sig
        import traceback
        traceback.print_exc()
        print(f"hmpc design: internal error: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
