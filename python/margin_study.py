"""The joint-limit margin measured on homes nobody chose: each real arm from
several seeded random homes (uniform in the middle 80 % of every joint's
range), spiral and square, default hmpc, kinematic plant, once as shipped
(look-ahead limit margin on) and once with limit_margin_fraction: 0 (off).
Prints a Markdown table of
completed runs per arm and writes OUT/runs.json.

Usage: margin_study.py HMPC OUT [--homes K] [--seed S] [--jobs J]
"""
import argparse
import concurrent.futures as cf
import json
import random
import subprocess
from pathlib import Path

ARMS = ["ur3", "ur5", "ur10", "panda", "so100", "tiago_arm", "baxter_left", "kinova_j2s6s200"]
TASKS = ["spiral", "square"]


def run(hmpc, robot, task, settings, out):
    cmd = [hmpc, "run", "--robot", str(robot), "--task", f"tasks/{task}.yaml", "--out", str(out)]
    if settings:
        cmd += ["--settings", str(settings)]
    subprocess.run(cmd, check=True, capture_output=True)
    return json.loads((out / "summary.json").read_text())


def robot_with_home(arm, home, path):
    """The shipped robot file with `home:` set (its other lines kept)."""
    lines = [l for l in Path(f"robots/{arm}.yaml").read_text().splitlines()
             if not l.startswith("home:")]
    lines.append("home: [" + ", ".join(f"{x:.6f}" for x in home) + "]")
    path.write_text("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("hmpc")
    ap.add_argument("out", type=Path)
    ap.add_argument("--homes", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    off = a.out / "off.yaml"
    off.write_text("limit_margin_fraction: 0\n")
    rng = random.Random(a.seed)
    jobs = []
    for arm in ARMS:
        probe = run(a.hmpc, f"robots/{arm}.yaml", "spiral", None, a.out / "probe" / arm)
        lo, hi = probe["limits"]["q_min"], probe["limits"]["q_max"]
        for h in range(a.homes):
            home = [l + (0.1 + 0.8 * rng.random()) * (u - l) for l, u in zip(lo, hi)]
            robot = a.out / "robots" / f"{arm}_{h}.yaml"
            robot.parent.mkdir(parents=True, exist_ok=True)
            robot_with_home(arm, home, robot)
            for task in TASKS:
                for label, settings in (("margin", None), ("off", off)):
                    jobs.append((arm, h, task, label, robot, settings,
                                 a.out / "runs" / f"{arm}_{h}_{task}_{label}"))
    results = []
    with cf.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        futs = {ex.submit(run, a.hmpc, j[4], j[2], j[5], j[6]): j for j in jobs}
        for f in cf.as_completed(futs):
            arm, h, task, label = futs[f][:4]
            s = f.result()
            results.append({"arm": arm, "home": h, "task": task, "margin": label,
                            "completed": s["completed"],
                            "violations": s["joint_limit_violations"]["position"]
                            + s["joint_limit_violations"]["velocity"],
                            "median_m": s["position_error_m"]["norm"]["median"],
                            "max_m": s["position_error_m"]["norm"]["max"]})
    results.sort(key=lambda r: (ARMS.index(r["arm"]), r["home"], r["task"], r["margin"]))
    (a.out / "runs.json").write_text(json.dumps(results, indent=1))
    print(f"Completed runs of {a.homes} random homes per arm (seed {a.seed}), default hmpc, "
          "kinematic plant; margin = as shipped, off = limit_margin_fraction: 0.\n")
    print("| arm | spiral, margin | spiral, off | square, margin | square, off |")
    print("|---|---|---|---|---|")
    total = {}
    for arm in ARMS:
        cells = []
        for task in TASKS:
            for label in ("margin", "off"):
                rs = [r for r in results if r["arm"] == arm and r["task"] == task
                      and r["margin"] == label]
                n = sum(r["completed"] for r in rs)
                total[(task, label)] = total.get((task, label), 0) + n
                v = sum(r["violations"] for r in rs)
                cells.append(f"{n}/{len(rs)}" + (f" ({v} violations)" if v else ""))
        print(f"| {arm} | " + " | ".join(cells) + " |")
    n = a.homes * len(ARMS)
    print("| all | " + " | ".join(f"{total[(t, l)]}/{n}" for t in TASKS
                                 for l in ("margin", "off")) + " |")


if __name__ == "__main__":
    main()
