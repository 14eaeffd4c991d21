"""report.md and the Pareto figures of `hmpc benchmark`, and the tables that
docs/results.md and docs/benchmark.md take from its summary.json
(python/results_doc.py). Every table is made from summary.json alone, and
each is headed by the conditions it was measured under."""
from __future__ import annotations

import math
from pathlib import Path

# The names summary.json uses (python/benchmark.py, benchmark_source.py and
# results_doc.py take them from here).
CONTROLLERS = ["hmpc", "mpc", "hqp"]
ORACLE = "oracle"
RUNNERS = CONTROLLERS + [ORACLE]
ROLE_ORDER = ["edge", "slower", "nominal"]
SPLIT_NAMES = ("training", "heldout")
# The task made per arm and home by `hmpc robots --reach-out` (near a
# singular configuration).
REACH_OUT = "reach_out"
ROLE_TITLES = {"edge": "at the edge speed", "slower": "one ladder step slower",
               "nominal": "as written (speed 1)"}
SPLIT_TITLES = {"training": "Training split", "heldout": "Held-out split"}
METRIC_TITLES = {"e_high_median": "high-priority (position) error, run median",
                 "e_high_max": "high-priority (position) error, run maximum",
                 "e_sec_median": "secondary (orientation) error, run median"}
COLOURS = {"hmpc": "#1f77b4", "mpc": "#ff7f0e", "hqp": "#9467bd", "oracle": "#7f7f7f"}
MARKERS = {"hmpc": "o", "mpc": "s", "hqp": "^", "oracle": "*"}


# --- formatting --------------------------------------------------------------

def g3(x):
    """Three significant digits, no exponent for ordinary magnitudes."""
    if x is None:
        return "-"
    if x == 0:
        return "0"
    a = abs(x)
    if 1e-3 <= a < 1e5:
        d = max(0, 2 - int(math.floor(math.log10(a))))
        return f"{x:.{d}f}"
    return f"{x:.2e}"


def scale(metric):
    """(factor, unit) in which a metric is shown."""
    return (1e3, "mm") if metric.startswith("e_high") else (180.0 / math.pi, "deg")


def fmt_stat(st, metric):
    if not st:
        return "-"
    f, _ = scale(metric)
    m, lo, hi = (x * f for x in st)
    if lo == hi == m:
        return g3(m)
    return f"{g3(m)} [{g3(lo)}, {g3(hi)}]"


def speed_text(x):
    return g3(x) if x is not None else "none"


def edge_text(case):
    if case["edge_k"] is None:
        return "none"
    return ("≥ " if case["edge_capped"] else "") + g3(case["edge_speed"])


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


# --- conditions --------------------------------------------------------------

def conditions(summary, what="controllers"):
    """One paragraph: plant, servo, settings, seeds, machine, as the tables
    under it were measured."""
    c = summary["conditions"]
    ct = c["controllers"]
    settings = ct["settings"]
    if all(v is None for v in settings.values()):
        st = "the defaults (untuned)"
    elif all(v is not None for v in settings.values()):
        st = "each controller's tuned file over the defaults (" + ", ".join(
            settings.values()) + "), as `hmpc compare` runs them"
    else:
        st = "settings over the defaults: " + "; ".join(
            f"{r} {v if v else 'none (the defaults)'}" for r, v in settings.items())
    m = c["machine"]
    load = m.get("load_average_at_start")
    machine = (f"{m['cpu']}, {m['cores']} cores, {m['os']}"
               + (f", load average {load[0]:g} at the start" if load else "")
               + f", {c['jobs']} runs at a time; commit {c['hmpc_commit']}")
    seeds = (f"{c['seeds']} seeds per case: measurement noise {ct['noise_q_rad']:g} rad / "
             f"{ct['noise_v_rad_s']:g} rad/s, model error {ct['model_error']:g} (masses and inertias), "
             f"home perturbed by up to {ct['home_perturbation_rad']:g} rad per joint")
    src = c.get("edges_from")
    if what == "edge":
        return (f"*Conditions.* Edge speeds: the oracle on the kinematic plant (no servo), from the "
                f"nominal home, no noise or model error (the oracle plans on the kinematic plant, "
                f"docs/oracle.md); the ladder 2^(k/2), k = {c['edge']['ladder']['k_min']} ... "
                f"{c['edge']['ladder']['k_max']}. "
                + (f"Taken from {src['summary']} (commit {src['hmpc_commit']}). " if src else "")
                + f"Machine: {machine}.")
    carried = (f" Run here: {', '.join(src['runners_run'])}; {', '.join(src['carried_over'])} "
               f"carried over from {origins_text(summary)} (the same arms, seeds and edges)."
               if src and src["carried_over"] else "")
    return (f"*Conditions.* hmpc, mpc and hqp: MuJoCo plant, servo `{ct['servo']}`; {st}; {seeds}. "
            f"The oracle: kinematic plant (no servo), nominal home, one plan per case. Statistics: "
            f"median over seeds, {c['statistics']['interval']} interval from "
            f"{c['statistics']['resamples']} seeded resamples. Machine: {machine}.{carried}")


# --- tables ------------------------------------------------------------------

def split_cases(summary, split):
    return [c for c in summary["cases"] if c["split"] == split]


def edge_table(summary, split):
    """Arms x tasks: the edge speed (times the task file's speed)."""
    cases = split_cases(summary, split)
    tasks = summary["splits"][split]["tasks"]
    arms = summary["splits"][split]["arms"]
    by = {(c["arm"], c["task"]): c for c in cases}
    rows = []
    for a in arms:
        rows.append([a, summary["arms"][a]["dof"]] + [edge_text(by[(a, t)]) if (a, t) in by else "-"
                                                      for t in tasks])
    return table(["arm", "DoF"] + tasks, rows)


def reach_table(summary, split):
    """The reach-out task of each arm (nominal home)."""
    rows = []
    for a in summary["splits"][split]["arms"]:
        r = summary["arms"][a].get("reach_out")
        if not r:
            continue
        rows.append([a, g3(r.get("distance_m")), g3(r.get("sigma_home")), g3(r.get("sigma_end")),
                     r.get("stopped_by", "-")])
    if not rows:
        return ""
    return table(["arm", "reach out (m)", "σmin(J_pos) at home (m/rad)", "at the far point",
                  "walk stopped by"], rows)


def completion_table(summary, split):
    """Every case: for each speed role, how many seeds each runner completed."""
    n = summary["conditions"]["seeds"]
    rows = []
    for c in split_cases(summary, split):
        row = [c["arm"], c["task"], edge_text(c)]
        by_role = {r: sp for sp in c["speeds"] for r in sp["roles"]}
        for role in ROLE_ORDER:
            sp = by_role.get(role)
            if sp is None:
                row.append("-")
                continue
            cells = [("yes" if sp["runners"][ORACLE]["completed"] else "no")]
            cells += [f"{sp['runners'][r]['completed']}/{n}" for r in CONTROLLERS]
            row.append(f"x{g3(sp['speed'])}: " + " ".join(cells))
        rows.append(row)
    return table(["arm", "task", "edge", "edge: oracle hmpc mpc hqp", "one step slower",
                  "as written"], rows)


def completion_summary(summary, split):
    """Per speed role and runner: cases completed in every seed, in some,
    in none."""
    rows = []
    cases = split_cases(summary, split)
    for role in ROLE_ORDER:
        sps = [sp for c in cases for sp in c["speeds"] if role in sp["roles"]]
        if not sps:
            continue
        row = [ROLE_TITLES[role], len(sps)]
        for r in RUNNERS:
            every = sum(1 for sp in sps if sp["runners"][r]["runs"] and
                        sp["runners"][r]["completed"] == sp["runners"][r]["runs"])
            none = sum(1 for sp in sps if sp["runners"][r]["completed"] == 0)
            row.append(f"{every} / {len(sps) - every - none} / {none}")
        rows.append(row)
    return table(["speed", "cases"] + [f"{r}: all / some / no seeds" for r in RUNNERS], rows)


def feasible_summary(summary, split):
    """Per speed role (edge, one step slower) and runner, on the cases whose
    oracle plan completes at that speed: the runs completed of those
    attempted, the range over seeds of the runs completed per seed, and the worst
    error (the run maximum of the position error): the median over those
    cases of each case's median over seeds, and the largest run."""
    n = summary["conditions"]["seeds"]
    rows = []
    cases = split_cases(summary, split)
    for role in ("edge", "slower"):
        sps = [sp for c in cases for sp in c["speeds"]
               if role in sp["roles"] and sp["runners"][ORACLE]["completed"]]
        if not sps:
            continue
        f, _ = scale("e_high_max")
        for r in RUNNERS:
            es = [sp["runners"][r] for sp in sps]
            mark = "*" if any(e.get("carried_over") for e in es) else ""
            meds = [e["stats"]["e_high_max"][0] for e in es if "e_high_max" in e["stats"]]
            runs = [x for e in es for x in e["values"]["e_high_max"]]
            if r == ORACLE:
                done, per_seed = f"{sum(e['completed'] for e in es)} of {len(es)}", "-"
            else:
                # Of the runs attempted: a run without a summary is not completed.
                done = f"{sum(e['completed'] for e in es)} of {sum(len(e['seeds']) for e in es)}"
                by = [e.get("completed_by_seed") for e in es]
                if all(b is not None and len(b) == n for b in by):
                    counts = [sum(1 for b in by if b[s] is True) for s in range(n)]
                    per_seed = (f"{min(counts)}-{max(counts)}" if min(counts) != max(counts)
                                else str(counts[0]))
                else:
                    per_seed = "-"
            rows.append([ROLE_TITLES[role], len(sps), r + mark, done, per_seed,
                         g3(median(meds) * f) if meds else "-",
                         g3(max(runs) * f) if runs else "-"])
    return table(["speed", "cases the oracle completes", "runner", "runs completed",
                  "per seed (of the cases)", "worst error, median over cases (mm)",
                  "worst error, largest run (mm)"], rows)


def origins_text(summary):
    """Where the carried-over figures were run: 'FILE (commit C)', joined."""
    origins = sorted({(e["carried_over"]["summary"], str(e["carried_over"]["hmpc_commit"]))
                      for c in summary["cases"] for sp in c["speeds"]
                      for e in sp["runners"].values() if e.get("carried_over")})
    return "; ".join(f"{p} (commit {c})" for p, c in origins)


def note_lines(summary):
    """[the carried-over footnote, ''], or [] without carried runners."""
    n = carried_note(summary)
    return [n, ""] if n else []


def carried_note(summary):
    """The footnote of a table with carried-over runners (marked *), or ''."""
    o = origins_text(summary)
    return f"\\* not run here: carried over from {o}." if o else ""


def median(xs):
    xs = sorted(xs)
    n = len(xs)
    if n == 0:
        return None
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def error_summary(summary, split):
    """Per speed role and runner: the median over cases of each case's
    median (over seeds), for the two errors."""
    rows = []
    cases = split_cases(summary, split)
    for role in ROLE_ORDER:
        sps = [sp for c in cases for sp in c["speeds"] if role in sp["roles"]]
        if not sps:
            continue
        for m in ("e_high_median", "e_high_max", "e_sec_median"):
            f, unit = scale(m)
            row = [ROLE_TITLES[role], f"{METRIC_TITLES[m]} ({unit})"]
            for r in RUNNERS:
                v = [sp["runners"][r]["stats"][m][0] for sp in sps if m in sp["runners"][r]["stats"]]
                row.append(g3(median(v) * f) if v else "-")
            rows.append(row)
    return table(["speed", "figure (median over cases)"] + RUNNERS, rows)


def ahead_table(summary, split, metric, role="all"):
    """Row x, column y: in how many cases x is ahead of y (its interval
    entirely below y's), of the cases both ran."""
    a = summary["ahead"][split][metric][role]
    rows = []
    for x in CONTROLLERS:
        row = [x]
        for y in CONTROLLERS:
            row.append("" if x == y else f"{a['ahead'][x][y]} of {a['compared'][x][y]}")
        rows.append(row)
    return table(["ahead of →"] + CONTROLLERS, rows)


def ahead_by_role(summary, split, metric):
    """hmpc against each other controller per speed role: cases hmpc is
    ahead, cases the other is, no difference."""
    rows = []
    for role in ROLE_ORDER + ["all"]:
        a = summary["ahead"][split][metric].get(role)
        if not a:
            continue
        for y in CONTROLLERS[1:]:
            n = a["compared"]["hmpc"][y]
            if n == 0:
                continue
            w, l = a["ahead"]["hmpc"][y], a["ahead"][y]["hmpc"]
            rows.append([ROLE_TITLES.get(role, "every speed"), y, n, w, l, n - w - l])
    return table(["speed", "against", "cases", "hmpc ahead", "the other ahead", "no difference"], rows)


def losses(summary, split, metric="e_high_median"):
    """The cases where another controller is ahead of hmpc on `metric`."""
    rows = []
    for c in split_cases(summary, split):
        for sp in c["speeds"]:
            h = sp["runners"]["hmpc"]["stats"].get(metric)
            if not h:
                continue
            for y in CONTROLLERS[1:]:
                o = sp["runners"][y]["stats"].get(metric)
                if o and o[2] < h[1]:
                    rows.append([c["arm"], c["task"], f"x{g3(sp['speed'])} ({', '.join(sp['roles'])})",
                                 y, fmt_stat(h, metric), fmt_stat(o, metric)])
    return rows


def losses_table(summary, split, metric="e_high_median"):
    rows = losses(summary, split, metric)
    if not rows:
        return "None."
    _, unit = scale(metric)
    return table(["arm", "task", "speed", "ahead of hmpc", f"hmpc ({unit})", f"the other ({unit})"], rows)


def case_errors_table(summary, split, metric):
    """Every case and speed: each runner's median [95 % interval]."""
    rows = []
    for c in split_cases(summary, split):
        for sp in c["speeds"]:
            rows.append([c["arm"], c["task"], f"x{g3(sp['speed'])}", ", ".join(sp["roles"])] +
                        [fmt_stat(sp["runners"][r]["stats"].get(metric), metric) for r in RUNNERS])
    _, unit = scale(metric)
    return table(["arm", "task", "speed", "role"] + [f"{r} ({unit})" for r in RUNNERS], rows)


def run_errors(summary):
    """Runs that did not produce a summary (the hmpc run's last line)."""
    out = []
    for c in summary["cases"]:
        for sp in c["speeds"]:
            for r in RUNNERS:
                for e in sp["runners"][r]["errors"]:
                    out.append(f"- {c['arm']} {c['task']} x{g3(sp['speed'])} {r}: {e}")
    return out


# --- figures -----------------------------------------------------------------

def pareto_figure(summary, split, path):
    """High-priority against secondary error, one panel per speed role:
    every case's median as a small point per runner, each runner's median
    over cases as a large one; the runners on the front of the large points
    (no other smaller in both) are named in the legend."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import benchmark_stats as bs
    cases = split_cases(summary, split)
    roles = [r for r in ROLE_ORDER if any(r in sp["roles"] for c in cases for sp in c["speeds"])]
    if not roles:
        return
    fig, axes = plt.subplots(1, len(roles), figsize=(4.2 * len(roles), 3.8), squeeze=False)
    for ax, role in zip(axes[0], roles):
        sps = [sp for c in cases for sp in c["speeds"] if role in sp["roles"]]
        centre = {}
        for r in RUNNERS:
            pts = [(sp["runners"][r]["stats"]["e_high_median"][0] * 1e3,
                    sp["runners"][r]["stats"]["e_sec_median"][0] * 180 / math.pi)
                   for sp in sps if "e_high_median" in sp["runners"][r]["stats"]]
            pts = [(max(x, 1e-6), max(y, 1e-4)) for x, y in pts]
            if not pts:
                continue
            ax.scatter([p[0] for p in pts], [p[1] for p in pts], s=9, alpha=0.35,
                       color=COLOURS[r], marker=MARKERS[r], linewidths=0)
            centre[r] = (median([p[0] for p in pts]), median([p[1] for p in pts]))
        names = list(centre)
        front = {names[i] for i in bs.pareto_front([centre[n] for n in names])}
        for r, (x, y) in centre.items():
            ax.scatter([x], [y], s=90, color=COLOURS[r], marker=MARKERS[r], edgecolors="black",
                       label=r + (" (front)" if r in front else ""), zorder=3)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("high-priority error, case median (mm)")
        ax.set_ylabel("secondary error, case median (deg)")
        ax.set_title(f"{ROLE_TITLES[role]} ({len(sps)} cases)", fontsize=9)
        ax.grid(True, which="major", alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    fig.suptitle(f"{SPLIT_TITLES[split]}: controllers on MuJoCo, servo "
                 f"{summary['conditions']['controllers']['servo']}; the oracle kinematic", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


# --- report.md ---------------------------------------------------------------

def report_text(summary):
    c = summary["conditions"]
    out = [f"# {summary['benchmark']}", "",
           "Made by `hmpc benchmark` (docs/benchmark.md) from this folder's summary.json.",
           f"Wall time {c['wall_seconds'] / 60:.1f} min, the runs' CPU time "
           f"{c['children_cpu_seconds'] / 60:.1f} min.", ""]
    for split in ("training", "heldout"):
        sp = summary["splits"][split]
        rnd = sp["random"]
        out += [f"## {SPLIT_TITLES[split]}", "",
                f"Arms: {', '.join(sp['arms'])} ({len(sp['robots'])} robot files"
                + (f", {rnd['count']} random arms of `hmpc sweep --seed {rnd['seed']}`" if rnd["count"] else "")
                + f"). Tasks: {', '.join(sp['tasks'])}.", "",
                "### Edge speeds", "", conditions(summary, "edge"), "", edge_table(summary, split), ""]
        rt = reach_table(summary, split)
        if rt:
            out += ["Reach-out tasks (nominal home):", "", rt, ""]
        out += ["### Completion", "", conditions(summary), "",
                "Of the cases the oracle completes at each speed (the oracle: one plan per case; "
                "per seed: the range over seeds of the cases completed):", "",
                feasible_summary(summary, split), ""] + note_lines(summary) + [
                "Cases completed in every seed / in some / in none (the oracle: one plan per case):", "",
                completion_summary(summary, split), "", completion_table(summary, split), "",
                "### Errors", "", conditions(summary), "", error_summary(summary, split), ""]
        for m in ("e_high_median", "e_sec_median"):
            out += [f"### Who is ahead: {METRIC_TITLES[m]}", "", conditions(summary), "",
                    "Row ahead of column: the row's interval lies entirely below the column's "
                    "(every speed):", "", ahead_table(summary, split, m), "",
                    ahead_by_role(summary, split, m), ""]
        out += ["### Where hmpc loses (high-priority error, run median)", "", conditions(summary), "",
                losses_table(summary, split), "",
                f"![Pareto view, {split}](pareto_{split}.png)", "",
                "### Every case: high-priority error, run median", "", conditions(summary), "",
                case_errors_table(summary, split, "e_high_median"), "",
                "### Every case: secondary error, run median", "", conditions(summary), "",
                case_errors_table(summary, split, "e_sec_median"), ""]
    errs = run_errors(summary)
    out += ["## Runs without a summary", ""] + (errs or ["None."]) + [""]
    return "\n".join(out)


def write_report(folder, summary):
    folder = Path(folder)
    (folder / "report.md").write_text(report_text(summary))
    for split in ("training", "heldout"):
        pareto_figure(summary, split, folder / f"pareto_{split}.png")
