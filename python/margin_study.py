"""The joint-limit margin measured on homes nobody chose: each real arm from
several seeded random homes (uniform in the middle 80 % of every joint's
range), spiral and square, default hmpc, kinematic plant, once as shipped
(look-ahead limit margin on) and once with limit_margin_fraction: 0 (off).
Prints a Markdown table of completed runs per arm and writes OUT/runs.json.
With --oracle, every (arm, home, task) that either setting did not complete
is also given to the oracle (docs/oracle.md): the runs not completed are
counted as lost (the oracle completes them) or infeasible (it does not),
listed, and written to OUT/oracle.json.

Usage: margin_study.py HMPC OUT [--homes K] [--seed S] [--jobs J] [--oracle]
"""
import argparse
import concurrent.futures as cf
import json
import random
import subprocess
from pathlib import Path

ARMS = ["ur3", "ur5", "ur10", "panda", "so100", "tiago_arm", "baxter_left", "kinova_j2s6s200"]
TASKS = ["spiral", "square"]


def run(hmpc, robot, task, settings, out, controller=None):
    cmd = [hmpc, "run", "--robot", str(robot), "--task", f"tasks/{task}.yaml", "--out", str(out)]
    if settings:
        cmd += ["--settings", str(settings)]
    if controller:
        cmd += ["--controller", controller]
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
    ap.add_argument("--oracle", action="store_true",
                    help="classify the runs not completed as lost or infeasible")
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
    if a.oracle:
        classify(a, results)


def classify(a, results):
    """The oracle on every (arm, home, task) either setting did not complete."""
    todo = sorted({(r["arm"], r["home"], r["task"]) for r in results if not r["completed"]},
                  key=lambda k: (ARMS.index(k[0]), k[1], k[2]))
    with cf.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        futs = {k: ex.submit(run, a.hmpc, a.out / "robots" / f"{k[0]}_{k[1]}.yaml", k[2], None,
                             a.out / "oracle" / f"{k[0]}_{k[1]}_{k[2]}", "oracle") for k in todo}
        oracle = {k: f.result()["completed"] for k, f in futs.items()}
    (a.out / "oracle.json").write_text(json.dumps(
        [{"arm": k[0], "home": k[1], "task": k[2], "oracle_completed": v}
         for k, v in oracle.items()], indent=1))
    done = {(r["arm"], r["home"], r["task"], r["margin"]): r["completed"] for r in results}
    print("\nNot completed, put to the oracle: lost = the oracle completes it.\n")
    for label in ("margin", "off"):
        missed = [k for k in todo if not done[k + (label,)]]
        lost = [k for k in missed if oracle[k]]
        print(f"- {label}: {len(missed)} not completed, {len(lost)} lost, "
              f"{len(missed) - len(lost)} infeasible; lost: "
              + (", ".join(f"{arm} home {h} {task}" for arm, h, task in lost) or "none"))


if __name__ == "__main__":
    main()
