"""The outputs of `hmpc design` (docs/design.md, "Output"), written into a
staging folder that design.py moves into --out at the end:

  ranking.json     every candidate of every search: id, method, seed, its
                   arm, status (scored | rejected | failed) with the reason,
                   J and each term, its rank among the scored (1 = best);
  ranking.md       the table of the best scored candidates with each term,
                   the optimiser against the baseline per seed, and the
                   reasons of the rejections;
  search.json      what ran: tasks, speeds, catalogue, budget, seeds,
                   engine, workers, wall time, per-evaluation times;
  convergence.png  best-so-far J over evaluations, the optimiser (solid) and
                   the baseline (dashed), one line per seed;
  best/rankK/      the K best arms: robot.yaml (ready for hmpc run) with its
                   mounted robot.urdf, `hmpc robots` output (robot.json and
                   the URDF as hmpc loads it), skeleton picture robot.png
                   (python/skeleton.py), and per task and speed an hmpc run
                   (summary.json, log.csv) with its tracking figure.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import design_eval
import design_search as search

TABLE_ROWS = 20


def ranked(records):
    """Scored candidates by (J, id): the ranking; the others after, by id."""
    allrec = [r for rs in records.values() for r in rs]
    scored = sorted((r for r in allrec if r.get("score") is not None), key=lambda r: (r["score"], r["id"]))
    for k, r in enumerate(scored, 1):
        r["rank"] = k
    rest = sorted((r for r in allrec if r.get("score") is None), key=lambda r: r["id"])
    for r in rest:
        r["rank"] = None
    return scored, rest


def ranking_json(records, info):
    scored, rest = ranked(records)
    return {"objective": {"formula": "J = 30 failed + mean(E + G + 0.5 L) + T + 0.001 B",
                          "doc": "docs/design.md, Objective", "rejected_told": search.REJECTED},
            "info": info,
            "candidates": [_public(r) for r in scored + rest]}


def _public(r):
    res = r.get("result") or {}
    return {"rank": r["rank"], "id": r["id"], "method": r["method"], "seed": r["seed"],
            "index": r["index"], "status": res.get("status"), "reason": res.get("reason", ""),
            "score": r.get("score"), "terms": r.get("terms"), "candidate": r["candidate"],
            "runs": res.get("runs", []), "seconds": res.get("seconds"), "cpu_seconds": res.get("cpu_seconds"),
            "attempts": r.get("attempts"), "genotype": r["genotype"]}


def _fmt(v, nd=3):
    return "-" if v is None else f"{v:.{nd}f}"


def ranking_md(records, info, top_dirs):
    scored, rest = ranked(records)
    L = [f"# hmpc design: ranking", "",
         f"Tasks: " + ", ".join(f"{t['name']} at x{', x'.join(f'{s:g}' for s in t['speeds'])}" for t in info["tasks"])
         + f"; plant {info['plant']}" + (f", servo {info['servo']}" if info["servo"] else "")
         + f"; DoF {info['dof'][0]}-{info['dof'][1]}; catalogue {info['catalogue']}; budget {info['budget']} "
         f"per search; seeds {', '.join(map(str, info['seeds']))}; engine {info['engine']} "
         f"({info['workers']} workers), {info['wall_seconds']:.0f} s.", "",
         "J = 30 failed + mean over runs (E + G + 0.5 L) + T + 0.001 B (docs/design.md, Objective): "
         "failed = runs not completed (a speed above one a task failed at is not run and counts as failed), E = high-priority error / tolerance, G = gap to the oracle, "
         "L = use of the joint limits, T = torque ratio (mujoco), B = modules, mass, cost.", "",
         "| rank | id | DoF | modules | mount xyz (m), rpy (deg) | J | failed | E | G | L | T | modules | mass kg | cost |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in scored[:TABLE_ROWS]:
        c, t = r["candidate"], r["terms"]
        mount = ("(" + ", ".join(f"{v:.2f}" for v in c["mount_xyz"]) + "), ("
                 + ", ".join(f"{math.degrees(v):.0f}" for v in c["mount_rpy"]) + ")")
        name = f"[{r['id']}](best/{top_dirs[r['id']]}/robot.yaml)" if r["id"] in top_dirs else r["id"]
        L.append(f"| {r['rank']} | {name} | {c['dof']} | `{c['describe']}` | {mount} | {r['score']:.4f} | "
                 f"{t['failed']} | {_fmt(t['error'])} | {_fmt(t['oracle_gap'])} | {_fmt(t['limits'])} | "
                 f"{_fmt(t['torque']) if info['plant'] == 'mujoco' else '-'} | {t['modules']} | "
                 f"{t['mass_kg']:.1f} | {t['cost']:.0f} |")
    L += ["", "## The optimiser against the baseline", "",
          "Best J of each search (lower is better), its id, and how many of its candidates were "
          "scored, completed every run, and were rejected or failed.", "",
          "| seed | method | best J | best id | scored | completed all | rejected | failed |",
          "|---|---|---|---|---|---|---|---|"]
    for seed in info["seeds"]:
        for m in info["methods"]:
            rs = records.get((m, seed), [])
            sc = [r for r in rs if r.get("score") is not None]
            best = min(sc, key=lambda r: (r["score"], r["id"])) if sc else None
            comp = sum(1 for r in sc if r["terms"]["failed"] == 0)
            rej = sum(1 for r in rs if (r.get("result") or {}).get("status") == "rejected")
            fail = sum(1 for r in rs if (r.get("result") or {}).get("status") == "failed")
            L.append(f"| {seed} | {m} | {_fmt(best['score'], 4) if best else '-'} | "
                     f"{best['id'] if best else '-'} | {len(sc)} | {comp} | {rej} | {fail} |")
    reasons = {}
    for r in rest:
        res = r.get("result") or {}
        key = res.get("status", "?") + ": " + _reason_kind(res.get("reason", ""))
        reasons[key] = reasons.get(key, 0) + 1
    if reasons:
        L += ["", "## Not scored", "", "| why | candidates |", "|---|---|"]
        for k, n in sorted(reasons.items(), key=lambda kv: -kv[1]):
            L.append(f"| {k} | {n} |")
        L += ["", "Each one's full reason is in ranking.json (`status`, `reason`)."]
    return "\n".join(L) + "\n"


def _reason_kind(reason):
    for k in ("self-collision", "floor contact", "the catalogue holds", "hmpc urdf refused",
              "hmpc run", "gave up"):
        if k in reason:
            return {"the catalogue holds": "more modules than the catalogue holds"}.get(k, k)
    return reason[:60]


def convergence_png(records, info, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, seed in enumerate(info["seeds"]):
        for m in info["methods"]:
            rs = sorted(records.get((m, seed), []), key=lambda r: r["index"])
            y = search.best_so_far([r.get("score") for r in rs])
            xs = [i + 1 for i, v in enumerate(y) if math.isfinite(v)]
            ys = [v for v in y if math.isfinite(v)]
            if xs:
                ax.step(xs, ys, where="post", color=colors[k % len(colors)],
                        ls="-" if m == "cma" else "--",
                        label=f"{'CatCMAwM' if m == 'cma' else 'random'}, seed {seed}")
    ax.set_yscale("log")
    ax.set_xlabel("candidates proposed")
    ax.set_ylabel("best J so far (lower is better)")
    ax.axhline(search.FAIL_WEIGHT, color="0.5", lw=0.8, ls=":")
    ax.text(1, search.FAIL_WEIGHT * 1.05, "below: completes every run", fontsize=7, color="0.4")
    ax.set_title("hmpc design: " + ", ".join(t["name"] for t in info["tasks"]) +
                 f", DoF {info['dof'][0]}-{info['dof'][1]}, {info['plant']}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def tracking_png(run_dir, title, path):
    import csv

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    with open(Path(run_dir) / "log.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    t = [float(r["t"]) for r in rows]
    p = [[float(r[f"p_{a}"]) for r in rows] for a in "xyz"]
    pr = [[float(r[f"pref_{a}"]) for r in rows] for a in "xyz"]
    ep = [1e3 * math.sqrt(sum(float(r[f"ep_{a}"]) ** 2 for a in "xyz")) for r in rows]
    fig = plt.figure(figsize=(9, 4))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.plot(*pr, color="0.6", lw=2, label="reference")
    ax.plot(*p, color="tab:blue", lw=1, label="end effector")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(fontsize=7)
    ax2 = fig.add_subplot(1, 2, 2)
    ax2.plot(t, ep, color="tab:red", lw=1)
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("|position error| [mm]")
    ax2.grid(True, alpha=0.3)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _check(p, what):
    if p.returncode != 0:
        raise RuntimeError(f"{what} failed (exit status {p.returncode}): {p.stderr.strip()[-400:]}")


def export_best(r, folder, tasks, a, stop):
    """The arm's files, pictures and tracking runs (module docstring)."""
    folder.mkdir(parents=True)
    hmpc = a.hmpc
    robot, _ = design_eval.build(r["candidate"], hmpc, folder, name="robot")
    # hmpc robots: the table line, robot.json (chain points for the picture), the URDF as loaded.
    robots_dir = folder / "robots"
    p = subprocess.run([hmpc, "robots", str(robot), "--out", str(robots_dir)], capture_output=True, text=True)
    _check(p, "hmpc robots")
    p = subprocess.run([sys.executable, str(Path(__file__).with_name("skeleton.py")), str(robots_dir)],
                       capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"))
    _check(p, "skeleton.py")
    for t, task in enumerate(tasks):
        for s in task["speeds"]:
            if stop.signal:
                raise KeyboardInterrupt()
            run_dir = folder / f"run_{task['name']}_x{s:g}"
            argv = [hmpc, "run", "--robot", str(robot), "--task", task["path"], "--speed", repr(s),
                    "--plant", a.plant, "--out", str(run_dir)]
            if a.servo:
                argv += ["--servo", a.servo]
            p = subprocess.run(argv, capture_output=True, text=True)
            _check(p, "hmpc run")
            tracking_png(run_dir, f"{r['id']} ({r['candidate']['describe']}): {task['name']} x{s:g}, "
                                  f"{a.plant}", run_dir / "tracking.png")


def write_all(staging, records, info, space, tasks, a, stop):
    staging = Path(staging)
    scored, _ = ranked(records)
    top = scored[:a.top]
    top_dirs = {r["id"]: f"rank{r['rank']}_{r['id']}" for r in top}
    best = staging / "best"
    best.mkdir()
    for r in top:
        export_best(r, best / top_dirs[r["id"]], tasks, a, stop)
    (staging / "ranking.json").write_text(json.dumps(ranking_json(records, info), indent=1) + "\n")
    (staging / "ranking.md").write_text(ranking_md(records, info, top_dirs))
    secs = [r["result"].get("seconds") for rs in records.values() for r in rs
            if (r.get("result") or {}).get("seconds") is not None]
    scored_secs = [r["result"]["seconds"] for rs in records.values() for r in rs
                   if (r.get("result") or {}).get("status") == "scored" and "seconds" in r["result"]]
    cpu = [r["result"]["cpu_seconds"] for rs in records.values() for r in rs
           if (r.get("result") or {}).get("status") == "scored" and "cpu_seconds" in r["result"]]
    info = dict(info, evaluation_seconds=_stats(secs), scored_evaluation_seconds=_stats(scored_secs),
                scored_evaluation_cpu_seconds=_stats(cpu))
    (staging / "search.json").write_text(json.dumps(info, indent=1) + "\n")
    convergence_png(records, info, staging / "convergence.png")


def _stats(v):
    if not v:
        return None
    v = sorted(v)
    return {"n": len(v), "mean": sum(v) / len(v), "median": v[len(v) // 2], "min": v[0], "max": v[-1],
            "total": sum(v)}
