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


def ranking_json_text(ranking):
    """ranking.json's text: the objective and the search's info indented,
    then one candidate per line (compact), so that a search of a few hundred
    candidates stays a file of a few hundred lines that diffs by candidate."""
    head = json.dumps({k: v for k, v in ranking.items() if k != "candidates"}, indent=1)
    rows = ",\n".join(json.dumps(c, separators=(",", ":")) for c in ranking["candidates"])
    return head[:-2] + ',\n "candidates": [\n' + rows + "\n ]\n}\n"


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
    (staging / "ranking.json").write_text(ranking_json_text(ranking_json(records, info)))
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


# --- docs/design.md, "Measured": generated from a search's output folder ---

def _load(path):
    return json.loads(Path(path).read_text())


def _best_per_search(candidates, seeds, methods, generation):
    """{(method, seed): {best J or None, its id and candidate number (1-based), the best J of
    the first `generation` candidates, how many were scored, completed every run, were rejected
    or failed, and the number of the first that completed every run}}"""
    out = {}
    for seed in seeds:
        for m in methods:
            rs = sorted((c for c in candidates if c["method"] == m and c["seed"] == seed),
                        key=lambda c: c["index"])
            sc = [c for c in rs if c["score"] is not None]
            best = min(sc, key=lambda c: (c["score"], c["id"])) if sc else None
            first = next((c["index"] + 1 for c in sc if c["terms"]["failed"] == 0), None)
            early = [c["score"] for c in sc if c["index"] < generation]
            out[(m, seed)] = {"J": best["score"] if best else None, "id": best["id"] if best else None,
                              "best_completed": bool(best) and best["terms"]["failed"] == 0
                              and best["terms"]["skipped"] == 0,
                              "at": best["index"] + 1 if best else None,
                              "first_generation": min(early) if early else None,
                              "scored": len(sc), "completed": sum(1 for c in sc if c["terms"]["failed"] == 0),
                              "rejected": sum(1 for c in rs if c["status"] == "rejected"),
                              "failed": sum(1 for c in rs if c["status"] == "failed"), "first": first,
                              "n": len(rs)}
    return out


def command_of(info, out):
    """The `hmpc design` command line that made a search.json."""
    speeds = {tuple(t["speeds"]) for t in info["tasks"]}
    cmd = ["hmpc design"] + [f"--task {t['file']}" for t in info["tasks"]]
    if speeds != {(1.0, 2.5)}:
        cmd += [f"--speeds {','.join(f'{s:g}' for s in t['speeds'])}" for t in info["tasks"]]
    cmd += [f"--modules {info['catalogue']}", f"--dof {info['dof'][0]}..{info['dof'][1]}",
            f"--budget {info['budget']}", "--seed " + " ".join(map(str, info["seeds"]))]
    if info["methods"] != ["cma", "random"]:
        cmd.append(f"--method {info['methods'][0]}")
    if info["engine"] != "local":
        cmd.append(f"--engine {info['engine']}")
    if info["plant"] != "kinematic":
        cmd.append(f"--plant {info['plant']}")
    if info.get("top", 3) != 3:
        cmd.append(f"--top {info['top']}")
    cmd.append(f"--out {out}")
    return " ".join(cmd)


def _rel(path):
    """A path of search.json as the repository names it (relative to the
    repository's root when it is inside it)."""
    root = Path(__file__).resolve().parents[1]
    try:
        return str(Path(path).resolve().relative_to(root))
    except ValueError:
        return str(path)


def measured_markdown(folder):
    """The "Measured" section's text for the search in `folder` (its
    search.json, ranking.json, and when present engines/{local,ray}/,
    engine_bench.json and robustness.json beside them)."""
    folder = Path(folder)
    info = _load(folder / "search.json")
    cands = _load(folder / "ranking.json")["candidates"]
    info = dict(info, catalogue=_rel(info["catalogue"]),
                tasks=[dict(t, file=_rel(t["file"])) for t in info["tasks"]])
    seeds, methods = info["seeds"], info["methods"]
    pop = info["population"]
    per = _best_per_search(cands, seeds, methods, pop)
    label = {"cma": "CatCMAwM", "random": "random"}
    ev = info["scored_evaluation_seconds"]
    cpu = info["scored_evaluation_cpu_seconds"]
    tasks = ", ".join(f"{Path(t['file']).stem} at x{' and x'.join(f'{s:g}' for s in t['speeds'])}"
                      for t in info["tasks"])
    L = [f"Command: `{command_of(info, folder)}` (with `build/apps/hmpc`); output in `{folder}/`. "
         f"Plant: {info['plant']}; tasks: {tasks}; DoF {info['dof'][0]}-{info['dof'][1]}; "
         f"budget {info['budget']} candidates per search, seeds {', '.join(map(str, seeds))}, "
         f"{' and '.join(label[m] for m in methods)} (population {info['population']}); "
         f"engine {info['engine']} with {info['workers']} workers. "
         f"The search took {info['wall_seconds'] / 60:.1f} min wall for {len(cands)} candidates (the "
         f"export of the best arms after it not counted); a scored "
         f"evaluation took {ev['median']:.2f} s median ({ev['min']:.2f}-{ev['max']:.2f} s) wall, "
         f"{cpu['median']:.2f} s median CPU in its hmpc runs.", "",
         f"Per search (candidates numbered from 1 in the order proposed; a generation is {pop}):", "",
         f"| seed | method | best J | found at candidate | best J of the first {pop} | scored | completed "
         "every run | first that did (candidate) | rejected | failed |",
         "|---|---|---|---|---|---|---|---|---|---|"]
    for seed in seeds:
        for m in methods:
            b = per[(m, seed)]
            L.append(f"| {seed} | {label[m]} | {_fmt(b['J'], 4)} | {b['at'] or '-'} | "
                     f"{_fmt(b['first_generation'], 4)} | {b['scored']} | {b['completed']} | "
                     f"{b['first'] or '-'} | {b['rejected']} | {b['failed']} |")
    L.append("")
    L += _verdict_md(per, seeds, methods, pop)
    L += _asked_md(per, info, seeds, methods)
    L += [f"![Best-so-far J over evaluations, CatCMAwM solid, random dashed, one line per seed]"
          f"(../{_rel(folder)}/convergence.png)", ""]
    top = sorted((c for c in cands if c["rank"] is not None), key=lambda c: c["rank"])[:5]
    L += [f"The {len(top)} best arms of all searches (J and its terms, docs/design.md, Objective; median "
          "position error over the runs at each speed):", "",
          "| rank | id | DoF | modules | J | failed | E | G | L | modules, mass kg, cost | median position "
          "error, um |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in top:
        t = c["terms"]
        med = ", ".join(f"x{r['speed']:g}: {1e6 * r['median_position_error_m']:.2f}" for r in c["runs"]
                        if not r.get("skipped"))
        L.append(f"| {c['rank']} | {c['id']} | {c['candidate']['dof']} | `{c['candidate']['describe']}` | "
                 f"{c['score']:.4f} | {t['failed']} | {t['error']:.3f} | {t['oracle_gap']:.3f} | "
                 f"{t['limits']:.3f} | {t['modules']}, {t['mass_kg']:.1f}, {t['cost']:.0f} | {med} |")
    L.append("")
    L += _robustness_md(folder)
    L += _engines_md(folder)
    L += _scaling_md(folder, info, cands)
    return "\n".join(L).rstrip("\n") + "\n"


# What the design goal asks of a search (docs/design.md, Measured): the DoF
# range, candidates per search and number of seeds it is to be shown with.
ASKED = {"dof": [4, 6], "budget": 200, "seeds": 3}


def _asked_md(per, info, seeds, methods):
    """One paragraph: the run's DoF, budget and seeds against ASKED, and per
    seed whether the optimiser's best completed every run and beat the best
    random arm of the same seed and budget."""
    if set(methods) != {"cma", "random"}:
        return []
    ran = {"dof": info["dof"], "budget": info["budget"], "seeds": len(seeds)}
    short = [k for k in ("dof", "budget", "seeds") if ran[k] != ASKED[k]]
    L = [f"**Against what is asked** (DoF {ASKED['dof'][0]}-{ASKED['dof'][1]}, a budget of {ASKED['budget']} "
         f"per search, {ASKED['seeds']} seeds: on every seed the search's best completes every run and beats "
         f"the best random arm): this run had DoF {ran['dof'][0]}-{ran['dof'][1]}, a budget of "
         f"{ran['budget']}, {ran['seeds']} seeds"
         + (f", so it is **not the asked run** ({', '.join(short)} differ{'s' if len(short) == 1 else ''}); "
            f"a budget of {ASKED['budget']} was not run." if short else ", as asked.")]
    won, lost = [], []
    for sd in seeds:
        c, r = per[("cma", sd)], per[("random", sd)]
        ok = c["J"] is not None and c["best_completed"] and (r["J"] is None or c["J"] < r["J"])
        (won if ok else lost).append((sd, c, r))
    if won:
        L.append(f"CatCMAwM's best completed every run and beat random's best on seed"
                 f"{'s' if len(won) > 1 else ''} {', '.join(str(w[0]) for w in won)}.")
    for sd, c, r in lost:
        L.append(f"**On seed {sd} it did not**: CatCMAwM's best J {_fmt(c['J'], 4)}"
                 f"{'' if c['best_completed'] else ' (it did not complete every run)'} against random's "
                 f"{_fmt(r['J'], 4)}.")
    L.append("**The search beat the best random arm on every seed.**" if not lost else
             f"**The search did not beat the best random arm on every seed** ({len(lost)} of {len(seeds)} "
             "not).")
    return [" ".join(L), ""]


def _verdict_md(per, seeds, methods, pop):
    """The optimiser against the baseline over the seeds: which one's worst
    seed beats the other's best, or no difference outside the spread."""
    if set(methods) != {"cma", "random"}:
        return []
    out = []
    cj = [per[("cma", s)]["J"] for s in seeds]
    rj = [per[("random", s)]["J"] for s in seeds]
    if None in cj or None in rj:
        out.append("**CatCMAwM against random search:** a search scored no candidate; no comparison.")
    else:
        spread = (f"CatCMAwM's best J over the seeds {min(cj):.4f}-{max(cj):.4f}, random's "
                  f"{min(rj):.4f}-{max(rj):.4f}")
        if max(cj) < min(rj):
            verdict = (f"**CatCMAwM beat random search**: its worst seed is better than random's best "
                       f"({spread}).")
        elif max(rj) < min(cj):
            verdict = (f"**Random search beat CatCMAwM**: its worst seed is better than CatCMAwM's best "
                       f"({spread}).")
        else:
            wins = sum(1 for c, r in zip(cj, rj) if c < r)
            verdict = (f"**No difference between CatCMAwM and random search outside the spread over "
                       f"seeds** ({spread}: the ranges overlap; CatCMAwM was lower on {wins} of "
                       f"{len(seeds)} seeds). At this budget this run does not show that the "
                       f"optimiser beats the baseline.")
        early = [str(sd) for sd in seeds if per[("cma", sd)]["at"] is not None and per[("cma", sd)]["at"] <= pop]
        if early:
            verdict += (f" On seed{'s' if len(early) > 1 else ''} {', '.join(early)} CatCMAwM's best came from "
                        f"its first generation, drawn from its initial distribution (the middle of the "
                        f"catalogue's boxes and uniform module choices) before it was "
                        f"told any result: that part of its lead is its starting point, not the search.")
        out.append(verdict)
    out.append("")
    return out


def _robustness_md(folder):
    p = folder / "robustness.json"
    if not p.is_file():
        return []
    meta = _load(p)
    rows = meta["rows"]
    args = []
    if meta["seeds"] != [1, 2, 3, 4, 5]:
        args.append("--seeds " + " ".join(map(str, meta["seeds"])))
    if meta["plants"] != ["kinematic", "mujoco"]:
        args.append("--plants " + " ".join(meta["plants"]))
    meta["args"] = " ".join(args)
    ids = sorted({r["id"] for r in rows}, key=lambda i: next(r["search_rank"] for r in rows if r["id"] == i))
    plants = sorted({r["plant"] for r in rows}, key=["kinematic", "mujoco"].index)
    seeds = sorted({r["seed"] for r in rows})
    L = [f"**Re-runs of the best arms** (`python/design_robustness.py build/apps/hmpc {folder}"
         + (f" {meta['args']}" if meta.get("args") else "") + "`): each exported arm on the same tasks and "
         f"speeds with measurement noise"
         + f" (--noise-q {meta['noise_q']:g} rad, --noise-v {meta['noise_v']:g} rad/s)"
         + f", seeds {', '.join(map(str, seeds))}, on the "
         + " and the ".join(f"{p} plant" for p in plants)
         + "; J as in the search (the gap against the search's noise-free oracle); rank among these arms.", "",
         "| arm (search rank) | plant | J per seed | rank per seed | runs failed |", "|---|---|---|---|---|"]
    for i in ids:
        for pl in plants:
            rs = sorted((r for r in rows if r["id"] == i and r["plant"] == pl), key=lambda r: r["seed"])
            L.append(f"| {i} ({rs[0]['search_rank']}) | {pl} | " + ", ".join(f"{r['J']:.4f}" for r in rs)
                     + " | " + ", ".join(str(r["rank"]) for r in rs) + f" | {sum(r['failed'] for r in rs)} |")
    first = ids[0] if ids else None
    if first:
        held = all(r["rank"] == 1 for r in rows if r["id"] == first)
        L += ["", f"The search's best arm ({first}) "
              + ("ranks first in every re-run." if held else
                 "does not rank first in every re-run: "
                 + ", ".join(f"{r['plant']} seed {r['seed']}: rank {r['rank']}" for r in rows
                             if r["id"] == first and r["rank"] != 1) + ".")]
    return L + [""]


def _engines_md(folder):
    loc, ray = folder / "engines" / "local", folder / "engines" / "ray"
    if not ((loc / "ranking.json").is_file() and (ray / "ranking.json").is_file()):
        return []
    rank = {}
    info = {}
    for name, d in (("local", loc), ("ray", ray)):
        r = _load(d / "ranking.json")
        info[name] = _load(d / "search.json")
        rank[name] = [(c["id"], c["score"]) for c in r["candidates"] if c["rank"] is not None]
        rank[name + "_all"] = len(r["candidates"])
    same = rank["local"] == rank["ray"]
    i = info["local"]
    L = [f"**Local pool against Ray**, the same search on both: `{command_of(i, loc)}` and the same with "
         f"`--engine ray --out {ray}` (a new local single-node Ray cluster of {info['ray']['workers']} CPUs). "
         + (f"The same ranking: all {len(rank['local'])} scored candidates (of {rank['local_all']}) in the "
            "same order with the same J, bit for bit." if same else
            f"**The rankings differ** ({len(rank['local'])} against {len(rank['ray'])} scored candidates)."), "",
         "| engine | workers | wall time, s | scored evaluation, median s |", "|---|---|---|---|"]
    for name in ("local", "ray"):
        j = info[name]
        L.append(f"| {name} | {j['workers']} | {j['wall_seconds']:.1f} | "
                 f"{j['scored_evaluation_seconds']['median']:.2f} |")
    return L + [""]


def _scaling_md(folder, info, cands):
    p = folder / "engine_bench.json"
    if not p.is_file():
        return []
    b = _load(p)
    cpu = info["scored_evaluation_cpu_seconds"]
    per_ray = b["ray"]["per_task_x_workers_ms"] / 1e3
    per_local = b["local"]["per_task_x_workers_ms"] / 1e3
    n, nodes, cores = 100000, 50, 16
    w = nodes * cores
    jobs = [c["cpu_seconds"] for c in cands if c.get("cpu_seconds") is not None]  # sent to a worker
    mean_cpu = sum(jobs) / len(jobs)
    ideal = n * (mean_cpu + per_ray) / w          # every worker busy, Ray's cost spread over them
    driver = n * b["ray"]["per_task_ms"] / 1e3    # Ray's whole measured wall per task serial in the driver
    rounds = math.ceil(n / w)
    slow = rounds * (cpu["max"] + per_ray)        # every round as slow as the slowest evaluation
    return [f"**Scaling, on paper**: 10^5 evaluations on {nodes} nodes of {cores} cores ({w} workers). "
            f"Measured here: {mean_cpu:.2f} s CPU in hmpc runs per evaluation on average over the "
            f"{len(jobs)} sent to a worker (the {cpu['n']} scored ones {cpu['mean']:.2f} s mean, "
            f"{cpu['max']:.2f} s at most; one rejected by its home's checks costs next to nothing, one "
            f"over the catalogue is never sent), and the engines' own cost per task, `python/design_engine_bench.py --jobs "
            f"{b['ray']['jobs']} --workers {b['ray']['workers']} --out {_rel(p)}` (a function that does "
            f"nothing, {b.get('payload_kb', 8):g} kB jobs, on the same 2 cores as its driver): Ray "
            f"{b['ray']['per_task_ms']:.2f} ms wall per task with {b['ray']['workers']} workers, "
            f"{1e3 * per_ray:.2f} ms x workers; the local pool {b['local']['per_task_ms']:.2f} ms and "
            f"{1e3 * per_local:.2f} ms. "
            f"With every worker busy and Ray's cost spread over them: 10^5 x ({mean_cpu:.2f} + "
            f"{per_ray:.4f}) s / {w} = **{ideal / 60:.0f} min**. If instead Ray's whole measured cost "
            f"per task were the driver's alone (it submits and collects every task; here the driver and "
            f"the workers shared 2 cores, so this bounds it from above): 10^5 x "
            f"{b['ray']['per_task_ms']:.2f} ms = **{driver / 60:.0f} min**, and the driver, not the nodes, "
            f"sets the time. The searches move in rounds (a round waits for its slowest evaluation), so "
            f"with rounds of {w} candidates ({rounds} rounds; methods x seeds x population, e.g. raise "
            f"`--population`) and every round as slow as the slowest evaluation measured here: {rounds} x "
            f"({cpu['max']:.2f} + {per_ray:.4f}) s = **{slow / 60:.0f} min** at worst. So between "
            f"{ideal / 60:.0f} and {max(driver, slow) / 60:.0f} min. Per-evaluation CPU times are this "
            f"shared 2-core VM's; a node's cores may be faster or slower.", ""]

def main(argv=None):
    import argparse
    ap = argparse.ArgumentParser(description="Outputs of hmpc design; --markdown DIR prints "
                                             "docs/design.md's Measured section from DIR's files.")
    ap.add_argument("--markdown", required=True, metavar="DIR", help="a search's output folder")
    a = ap.parse_args(argv)
    sys.stdout.write(measured_markdown(a.markdown))
    return 0


if __name__ == "__main__":
    sys.exit(main())
