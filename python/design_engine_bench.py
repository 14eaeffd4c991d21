"""The engines' own cost per task (docs/design.md, "Scaling"): map a function
that does nothing over N jobs, on the local pool and on Ray (a new local
cluster), and print the wall time per task x workers, the CPU time the
engine spends on a task besides the work itself.

Usage: design_engine_bench.py [--jobs 400] [--workers 2] [--payload-kb 8] [--out FILE.json]
The payload is the size of each job's dict (an evaluation job carries the
candidate and the task files' text: a few kB).
"""
import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import design_engine as engine  # noqa: E402


def nothing(job):
    return {"id": job["id"], "n": len(job["text"])}


def measure(eng, n, payload):
    jobs = [{"id": i, "text": "x" * payload} for i in range(n)]
    eng.map(nothing, jobs[: 2 * eng.workers])  # warm: workers started, function shipped
    t = time.perf_counter()
    out = eng.map(nothing, jobs)
    wall = time.perf_counter() - t
    assert all(o.ok for o in out)
    return {"jobs": n, "workers": eng.workers, "wall_s": wall,
            "per_task_ms": 1e3 * wall / n, "per_task_x_workers_ms": 1e3 * wall * eng.workers / n}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=400)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--payload-kb", type=float, default=8)
    ap.add_argument("--out", default=None, help="also write the JSON here")
    a = ap.parse_args()
    payload = int(a.payload_kb * 1024)
    res = {"payload_kb": a.payload_kb}
    local = engine.LocalEngine(a.workers)
    try:
        res["local"] = measure(local, a.jobs, payload)
    finally:
        local.close()
    ray = engine.RayEngine(workers=a.workers, python_path=str(Path(__file__).resolve().parent),
                           temp_dir=tempfile.mkdtemp(prefix="hmpc_ray_"))
    try:
        res["ray"] = measure(ray, a.jobs, payload)
    finally:
        ray.close()
    text = json.dumps(res, indent=1) + "\n"
    if a.out:
        Path(a.out).write_text(text)
    print(text, end="")


if __name__ == "__main__":
    main()
