"""One evaluation of `hmpc design` (docs/design.md, "Objective"): build a
candidate arm, check it, run it on every task at every speed with `hmpc run`
(hmpc; the oracle for its bound where hmpc completed), and return the
measured terms.

`evaluate(job)` is the function the engines map (design_engine.py); a job is
a plain dict (picklable, no shared files needed: the task files travel as
text), its result a plain dict:
  {"id": job id, "status": "scored" | "rejected", "reason": "" | why,
   "runs": [{task, speed, skipped, completed, error, oracle_error,
             position_margin, velocity_use, torque_ratio}], "pid": the worker's pid}
Each task runs at its speeds in increasing order; once hmpc fails one, the
task's faster speeds are not run ("skipped": true, not completed): the
speed it failed at is its edge.
A failure of the machinery (an `hmpc run` killed by a signal) raises
design_engine.Transient: the engine retries the job. An `hmpc run` that
refuses the arm (exit status 2) rejects it with the run's message.
"""
from __future__ import annotations

import csv
import ctypes
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path

import design_geometry as geo
from design_engine import Transient

POSITION_TOLERANCE = 0.01     # m, hmpc run's completion tolerances (RunOptions defaults)
ORIENTATION_TOLERANCE = 0.1   # rad
ERROR_CAP = 10.0              # a run's error term, in tolerances, is capped here
RUN_TIMEOUT = 3600            # s, one `hmpc run` (the oracle on a long task takes minutes)

_libc = None


def _die_with_parent():
    """In the child, before exec: SIGKILL when the worker that started it dies
    (prctl PR_SET_PDEATHSIG), so a killed worker leaves no orphan run."""
    global _libc
    if _libc is None:
        _libc = ctypes.CDLL(None, use_errno=True)
    _libc.prctl(1, signal.SIGKILL, 0, 0, 0)
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _run(argv):
    """Run a helper; returns (exit status, stdout text, stderr text). A helper killed by a
    signal other than SIGINT/SIGTERM is Transient (retry); one stopped by
    SIGINT/SIGTERM means the search is being stopped: KeyboardInterrupt."""
    try:
        p = subprocess.run(argv, capture_output=True, text=True, timeout=RUN_TIMEOUT,
                           preexec_fn=_die_with_parent)
    except subprocess.TimeoutExpired:
        raise Transient(f"{argv[0]} {argv[1]} ran longer than {RUN_TIMEOUT} s")
    if p.returncode in (130, 143, -signal.SIGINT, -signal.SIGTERM):
        raise KeyboardInterrupt(f"{argv[1]} was stopped")
    if p.returncode < 0:
        raise Transient(f"hmpc {argv[1]} was killed by signal {-p.returncode}")
    return p.returncode, p.stdout, p.stderr


def _first_error_line(stderr):
    for line in stderr.splitlines():
        if "error" in line:
            return line.strip()
    return stderr.strip().splitlines()[-1] if stderr.strip() else "no message"


def robot_files(candidate, name, urdf_name):
    """(modular YAML, mounted-robot YAML) texts of a candidate dict: the
    modular file (form (b), docs/modules.md) gives the URDF; the mounted one
    (form (a)) runs the arm from `urdf_name` (the mounted URDF beside it)."""
    home = ", ".join(f"{q:.17g}" for q in candidate["home"])
    modular = f"name: {name}\nmodules: {candidate['modules_yaml']}\nhome: [{home}]\n"
    xyz = ", ".join(f"{v:.6g}" for v in candidate["mount_xyz"])
    rpy = ", ".join(f"{v:.6g}" for v in candidate["mount_rpy"])
    mounted = (f"# {candidate['describe']}, mounted at xyz [{xyz}] m, rpy [{rpy}] rad\n"
               f"# (the URDF's fixed joint '{geo.MOUNT_JOINT}'); written by hmpc design\n"
               f"name: {name}\nurdf: {urdf_name}\nee_frame: ee_link\nhome: [{home}]\n")
    return modular, mounted


def build(candidate, hmpc, folder, name="candidate"):
    """Write the candidate's robot files into `folder`; returns (robot YAML
    path, Chain of the mounted URDF) or raises ValueError with the reason it
    cannot be built."""
    folder = Path(folder)
    modular, mounted = robot_files(candidate, name, f"{name}.urdf")
    (folder / f"{name}_modules.yaml").write_text(modular)
    rc, text, err = _run([hmpc, "urdf", str(folder / f"{name}_modules.yaml")])
    if rc != 0:
        raise ValueError(f"hmpc urdf refused it: {_first_error_line(err)}")
    urdf = geo.mounted_urdf(text, candidate["mount_xyz"], candidate["mount_rpy"])
    (folder / f"{name}.urdf").write_text(urdf)
    (folder / f"{name}.yaml").write_text(mounted)
    (folder / f"{name}_modules.yaml").unlink()
    return folder / f"{name}.yaml", geo.Chain(urdf)


def run_metrics(folder):
    """The terms of one `hmpc run --out folder` (summary.json, log.csv)."""
    s = json.loads((Path(folder) / "summary.json").read_text())
    err = 0.0
    for ph in s["phases"]:
        err = max(err, (ph.get("max_high_position_error_m") or 0.0) / POSITION_TOLERANCE,
                  (ph.get("max_high_orientation_error_rad") or 0.0) / ORIENTATION_TOLERANCE)
    lo, hi, vmax = s["limits"]["q_min"], s["limits"]["q_max"], s["limits"]["v_max"]
    n = len(lo)
    margin, vuse = 0.5, 0.0
    with open(Path(folder) / "log.csv", newline="") as f:
        rows = csv.reader(f)
        head = next(rows)
        cq = [head.index(f"q_{j}") for j in range(n)]
        cv = [head.index(f"qd_{j}") for j in range(n)]
        for row in rows:
            for j in range(n):
                q, v = float(row[cq[j]]), float(row[cv[j]])
                margin = min(margin, (q - lo[j]) / (hi[j] - lo[j]), (hi[j] - q) / (hi[j] - lo[j]))
                vuse = max(vuse, abs(v) / vmax[j])
    torque = (s.get("torque") or {}).get("max_ratio")
    return {"completed": bool(s["completed"]), "error": err, "position_margin": max(margin, 0.0),
            "velocity_use": vuse, "torque_ratio": torque,
            "median_position_error_m": s["position_error_m"]["norm"]["median"]}


def timed_evaluate(job):
    """evaluate(job) with its wall time in "seconds" and the CPU time of its
    helper processes in "cpu_seconds" (the function the engines map; a
    worker runs one job at a time, so its children's time is this job's)."""
    t, c = time.perf_counter(), os.times()
    r = evaluate(job)
    e = os.times()
    r["seconds"] = time.perf_counter() - t
    r["cpu_seconds"] = (e.children_user - c.children_user) + (e.children_system - c.children_system)
    return r


def evaluate(job):
    """Build, check and run one candidate (module docstring)."""
    hmpc = job["hmpc"]
    # Inside the search's scratch folder where this process can see it (the
    # driver's machine); on another node of a cluster, the system's.
    scratch = job.get("scratch")
    tmp = Path(tempfile.mkdtemp(prefix="hmpc_design_eval_",
                                dir=scratch if scratch and os.path.isdir(scratch) else None))
    try:
        result = {"id": job["id"], "status": "scored", "reason": "", "runs": [], "pid": os.getpid()}
        try:
            robot, chain = build(job["candidate"], hmpc, tmp)
        except ValueError as e:
            return dict(result, status="rejected", reason=str(e))
        why = geo.home_problems(chain, job["candidate"]["home"])
        if why:
            return dict(result, status="rejected", reason=why)
        for t, task in enumerate(job["tasks"]):
            task_file = tmp / f"task{t}.yaml"
            task_file.write_text(task["text"])
            failed = False
            for speed in sorted(task["speeds"]):
                if failed:
                    # Faster than a speed it failed at: not run, counted as failed.
                    result["runs"].append({"task": task["name"], "speed": float(speed), "skipped": True,
                                           "completed": False})
                    continue
                base = [hmpc, "run", "--robot", str(robot), "--task", str(task_file),
                        "--speed", repr(float(speed))]
                m, secs = {}, {}
                for controller in ("hmpc", "oracle"):
                    if controller == "oracle" and not m["hmpc"]["completed"]:
                        break  # the oracle's bound only where hmpc completed (objective, G)
                    out = tmp / f"run_{t}_{speed}_{controller}"
                    argv = base + ["--controller", controller, "--out", str(out)]
                    if controller == "hmpc":
                        argv += ["--plant", job["plant"]] + (["--servo", job["servo"]] if job.get("servo") else [])
                    t0 = time.perf_counter()
                    rc, _, err = _run(argv)
                    secs[controller] = time.perf_counter() - t0
                    if rc == 2:
                        return dict(result, status="rejected",
                                    reason=f"hmpc run ({controller}, {task['name']} x{speed:g}) refused it: "
                                           f"{_first_error_line(err)}")
                    if rc != 0:
                        raise RuntimeError(f"hmpc run ({controller}) exit status {rc}: {_first_error_line(err)}")
                    m[controller] = run_metrics(out)
                    shutil.rmtree(out, ignore_errors=True)
                h = m["hmpc"]
                failed = not h["completed"]
                result["runs"].append({"task": task["name"], "speed": float(speed), "skipped": False,
                                       "completed": h["completed"], "error": h["error"],
                                       "oracle_error": m["oracle"]["error"] if "oracle" in m else None,
                                       "oracle_completed": m["oracle"]["completed"] if "oracle" in m else None,
                                       "seconds_hmpc": secs["hmpc"], "seconds_oracle": secs.get("oracle"),
                                       "position_margin": h["position_margin"],
                                       "velocity_use": h["velocity_use"],
                                       "torque_ratio": h["torque_ratio"] if job["plant"] == "mujoco" else None,
                                       "median_position_error_m": h["median_position_error_m"]})
        return result
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
