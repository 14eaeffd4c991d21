"""Is the best arm of an `hmpc design` search an artefact of the search?
Re-runs the exported best arms (DIR/best/rank*/robot.yaml) on the search's
tasks and speeds with measurement noise and seeds the search never saw, on
the kinematic and the MuJoCo plant, scores every re-run with the search's
objective (design_search.score; the gap uses the oracle's error recorded in
the search, its noise-free bound), and prints a Markdown table: each arm's J
per plant and seed, and its rank among the re-run arms.

Usage: design_robustness.py HMPC DIR [--seeds 1 2 3 4 5] [--plants kinematic mujoco]
                            [--noise-q 1e-4] [--noise-v 1e-3] [--jobs 2]
Writes DIR/robustness.json (the conditions and one row per arm, plant and seed) and
DIR/robustness.md.
"""
import argparse
import concurrent.futures as cf
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import design_eval  # noqa: E402
import design_search as search  # noqa: E402


def one(hmpc, robot, task, speed, plant, seed, nq, nv, tmp):
    out = Path(tempfile.mkdtemp(dir=tmp))
    argv = [hmpc, "run", "--robot", str(robot), "--task", task, "--speed", repr(speed), "--plant", plant,
            "--noise-q", repr(nq), "--noise-v", repr(nv), "--seed", str(seed), "--out", str(out)]
    subprocess.run(argv, check=True, capture_output=True)
    m = design_eval.run_metrics(out)
    shutil.rmtree(out)
    return m


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("hmpc")
    ap.add_argument("dir", type=Path)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--plants", nargs="+", default=["kinematic", "mujoco"])
    ap.add_argument("--noise-q", type=float, default=1e-4)
    ap.add_argument("--noise-v", type=float, default=1e-3)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    ranking = json.loads((a.dir / "ranking.json").read_text())
    info = ranking["info"]
    holdings = info["holdings"]
    by_id = {c["id"]: c for c in ranking["candidates"]}
    arms = sorted(a.dir.glob("best/rank*_*/robot.yaml"), key=lambda p: int(p.parent.name[4:].split("_")[0]))
    tmp = tempfile.mkdtemp(prefix="hmpc_design_robust_")
    jobs = {}
    with cf.ThreadPoolExecutor(a.jobs) as ex:
        for robot in arms:
            cid = robot.parent.name.split("_", 1)[1]
            for plant in a.plants:
                for seed in a.seeds:
                    for t in info["tasks"]:
                        for s in t["speeds"]:
                            jobs[(cid, plant, seed, t["name"], s)] = ex.submit(
                                one, a.hmpc, robot, t["file"], s, plant, seed, a.noise_q, a.noise_v, tmp)
        res = {k: f.result() for k, f in jobs.items()}
    shutil.rmtree(tmp, ignore_errors=True)
    rows = []
    for robot in arms:
        cid = robot.parent.name.split("_", 1)[1]
        c = by_id[cid]
        oracle = {(r["task"], r["speed"]): r.get("oracle_error") for r in c["runs"]}
        for plant in a.plants:
            for seed in a.seeds:
                runs = []
                for t in info["tasks"]:
                    for s in t["speeds"]:
                        m = res[(cid, plant, seed, t["name"], s)]
                        runs.append({"skipped": False, "completed": m["completed"], "error": m["error"],
                                     "oracle_error": oracle.get((t["name"], s)) if m["completed"] else None,
                                     "position_margin": m["position_margin"], "velocity_use": m["velocity_use"],
                                     "torque_ratio": m["torque_ratio"]})
                J, terms = search.score({"status": "scored", "runs": runs},
                                        (c["terms"]["modules"], c["terms"]["mass_kg"], c["terms"]["cost"]),
                                        holdings, plant)
                rows.append({"id": cid, "search_rank": c["rank"], "search_J": c["score"], "plant": plant,
                             "seed": seed, "J": J, "failed": terms["failed"], "terms": terms})
    for plant in a.plants:
        for seed in a.seeds:
            group = sorted((r for r in rows if r["plant"] == plant and r["seed"] == seed), key=lambda r: r["J"])
            for k, r in enumerate(group, 1):
                r["rank"] = k
    conditions = {"seeds": a.seeds, "plants": a.plants, "noise_q": a.noise_q, "noise_v": a.noise_v}
    (a.dir / "robustness.json").write_text(json.dumps(dict(conditions, rows=rows), indent=1) + "\n")
    L = [f"Re-runs of the best arms with noise (--noise-q {a.noise_q:g} --noise-v {a.noise_v:g}), "
         f"seeds {', '.join(map(str, a.seeds))}; J as in the search (docs/design.md); rank among these arms.", "",
         "| arm (search rank, J) | plant | " + " | ".join(f"seed {s}: J (rank)" for s in a.seeds) + " | runs failed |",
         "|---|---|" + "---|" * len(a.seeds) + "---|"]
    for robot in arms:
        cid = robot.parent.name.split("_", 1)[1]
        for plant in a.plants:
            rs = sorted((r for r in rows if r["id"] == cid and r["plant"] == plant), key=lambda r: r["seed"])
            L.append(f"| {cid} ({rs[0]['search_rank']}, {rs[0]['search_J']:.4f}) | {plant} | "
                     + " | ".join(f"{r['J']:.4f} ({r['rank']})" for r in rs)
                     + f" | {sum(r['failed'] for r in rs)} |")
    text = "\n".join(L) + "\n"
    (a.dir / "robustness.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
