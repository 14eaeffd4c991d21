#!/usr/bin/env python3
"""Figures of one multi-phase run (paper section IV-B, pick-and-place).

    .venv/bin/python python/plot_pick_place.py DIR

    .venv/bin/python python/plot_pick_place.py --table ROOT

DIR is an `hmpc run --out DIR` directory (summary.json + log.csv). Writes

    DIR/pick_place_path.png    3-D end-effector path, one colour per phase,
                               the reference dashed, grasp/release marked
    DIR/pick_place_tilt.png    tilt of the carried object over time (deg),
                               phase windows shaded
    DIR/pick_place_joints.png  joint positions with their limits (dashed)

--table prints a Markdown table (per-phase completion, max tilt while held,
grasp/place errors, violations, fallbacks) of every ROOT/**/summary.json.

Columns are read by name (log.csv's `held` and `tilt` come last); exits 2
with a message when DIR lacks a file or a column.
"""
import csv
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_log(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        raise ValueError(f"{path}: no rows")
    head = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {name: data[:, i] for i, name in enumerate(head)}


def need(log, names, path):
    missing = [n for n in names if n not in log]
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(missing)}")


def table(root):
    rows = []
    for f in sorted(Path(root).glob("**/summary.json")):
        s = json.loads(f.read_text())
        if "phases" not in s:
            continue
        ph = " ".join(("+" if p["completed"] else "-") + p["name"] for p in s["phases"])
        v = s["joint_limit_violations"]
        nv = v["position"] + v["velocity"] + v["acceleration"]

        def mm(x):
            return "n/a" if x is None else f"{1e3 * x:.3g}"

        hp = max(p["max_high_position_error_m"] for p in s["phases"])
        rows.append(f'| {s["robot"]} | {s["task"]} | {s["controller"]} | '
                    f'{"yes" if s["all_phases_completed"] else "no (" + str(s["failed_phase"]) + ")"} | '
                    f'{ph} | {np.degrees(s["object"]["max_tilt_rad"]):.3g} | '
                    f'{mm(s["grasp_position_error_m"])} | {mm(s["place_position_error_m"])} | '
                    f'{mm(hp)} | {nv} | {s["fallbacks"]} |')
    print("| robot | task | controller | all phases completed | phases (+ completed, - not) | "
          "max tilt held [deg] | grasp pos. err. [mm] | place pos. err. [mm] | "
          "max high-priority pos. err. [mm] | limit violations | fallbacks |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    return 0


def main(argv):
    if len(argv) == 3 and argv[1] == "--table":
        return table(argv[2])
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    d = Path(argv[1])
    try:
        summary = json.loads((d / "summary.json").read_text())
        log = read_log(d / "log.csv")
        need(log, ["t", "phase", "p_x", "p_y", "p_z", "pref_x", "pref_y", "pref_z",
                   "held", "tilt"], d / "log.csv")
    except (OSError, ValueError, json.JSONDecodeError) as e:
        print(f"plot_pick_place: {e}", file=sys.stderr)
        return 2
    phases = summary.get("phases") or [{"name": "main"}]
    names = [p["name"] for p in phases]
    title = f'{summary.get("robot", "?")} / {summary.get("task", "?")} / {summary.get("controller", "?")}'
    t, ph = log["t"], log["phase"].astype(int)
    colours = plt.get_cmap("tab10")

    # 3-D path by phase.
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    for i, name in enumerate(names):
        m = ph == i
        if m.any():
            ax.plot(log["p_x"][m], log["p_y"][m], log["p_z"][m], color=colours(i % 10),
                    lw=2, label=name)
    ax.plot(log["pref_x"], log["pref_y"], log["pref_z"], "k--", lw=0.8, label="reference")
    for ev in summary.get("gripper_events", []):
        k = min(int(np.searchsorted(t, ev["t"] - 1e-9)), len(t) - 1)
        ax.scatter([log["p_x"][k]], [log["p_y"][k]], [log["p_z"][k]], s=50,
                   marker="v" if ev["event"] == "close" else "^", color="k")
        ax.text(log["p_x"][k], log["p_y"][k], log["p_z"][k], f' {ev["event"]}', fontsize=8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(d / "pick_place_path.png", dpi=120)
    plt.close(fig)

    def shade(ax, labels=True):
        for i, p in enumerate(phases):
            if "t_begin" in p:
                ax.axvspan(p["t_begin"], p["t_end"], color=colours(i % 10), alpha=0.12, lw=0)
                if labels:
                        ax.text(0.5 * (p["t_begin"] + p["t_end"]), 1.0, p["name"], fontsize=7,
                            ha="center", va="bottom", transform=ax.get_xaxis_transform())

    # Tilt while held.
    fig, ax = plt.subplots(figsize=(8, 3.5))
    shade(ax)
    tilt = np.where(log["held"] > 0.5, np.degrees(log["tilt"]), np.nan)
    ax.plot(t, tilt, "k", lw=1.2, label="tilt while held")
    obj = summary.get("object", {})
    if "max_tilt_rad" in obj:
        ax.axhline(np.degrees(obj["max_tilt_rad"]), color="r", ls=":", lw=1,
                   label=f'max {np.degrees(obj["max_tilt_rad"]):.3g} deg')
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tilt [deg]")
    ax.set_title(title, pad=14)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(d / "pick_place_tilt.png", dpi=120)
    plt.close(fig)

    # Joints with limits.
    nq = len([c for c in log if c.startswith("q_")])
    lim = summary.get("limits", {})
    fig, axes = plt.subplots(nq, 1, figsize=(8, 1.6 * nq + 0.6), sharex=True, squeeze=False)
    for j in range(nq):
        a = axes[j][0]
        shade(a, labels=(j == 0))
        a.plot(t, log[f"q_{j}"], lw=1.2)
        if "q_min" in lim and j < len(lim["q_min"]):
            a.axhline(lim["q_min"][j], color="r", ls="--", lw=0.8)
            a.axhline(lim["q_max"][j], color="r", ls="--", lw=0.8)
        a.set_ylabel(f"q{j} [rad]")
    axes[-1][0].set_xlabel("t [s]")
    axes[0][0].set_title(title, pad=14)
    fig.tight_layout()
    fig.savefig(d / "pick_place_joints.png", dpi=120)
    plt.close(fig)
    print(f"wrote {d / 'pick_place_path.png'}, {d / 'pick_place_tilt.png'}, "
          f"{d / 'pick_place_joints.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
