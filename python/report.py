#!/usr/bin/env python3
"""Figures and a markdown report for `hmpc compare` (and single `hmpc run`) output.

Usage:
    report.py DIR           write box_position_error.png, joints_<robot>.png,
                            path_<robot>.png, torques_<robot>.png (runs whose
                            log.csv has tau_j columns), report.md and
                            report.html (report_html.py) into DIR
    report.py --table DIR   print only the markdown results table to stdout

DIR is either a compare directory (DIR/summary.json lists "runs", each run in
DIR/<robot>/<controller>/ with summary.json + log.csv) or a single run directory
(DIR/summary.json has a "controller" key). If DIR/summary.json is missing, run
directories DIR/<robot>/<controller>/ are discovered on disk.

Every statistic of the report (the table, the claims, the gap to the oracle,
the box plots' boxes and whiskers) is the runs' summary.json's: the library's
statistics of the per-step values (one quantile definition, linear
interpolation between order statistics; Tukey 1.5-IQR whiskers). log.csv is
read only to draw: the joint, path and torque curves and the box plots'
outlier dots. report.md lists a log.csv that does not have one row per step
of its summary.json.

Dependencies: stdlib + numpy; matplotlib is optional (without it report.md is
written without figures and says so).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

AXES = ("x", "y", "z")
DEFAULT_CONTROLLERS = ("hmpc", "mpc", "hqp")
REFERENCE_CONTROLLER = "hmpc"
# The offline bound (`--controllers ... oracle`, docs/oracle.md): not a
# controller, so never one of the claims' "others"; the report gives every
# controller's gap to it.
ORACLE = "oracle"
# The bar of docs/oracle.md: a median high-priority position error within
# this factor of the oracle's, or under ORACLE_ABS_MM.
ORACLE_FACTOR = 2.0
ORACLE_ABS_MM = 0.1
# Fixed colours per controller so every figure reads the same way. Green and red
# are kept free for the start/end markers of the path plots.
CONTROLLER_COLOURS = {"hmpc": "#1f77b4", "mpc": "#ff7f0e", "hqp": "#9467bd"}
EXTRA_COLOURS = ("#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")
M_TO_MM = 1000.0
RAD_TO_DEG = 180.0 / math.pi
# Positive values below this are drawn at this value on log-scale box plots.
LOG_FLOOR_MM = 1e-6
# Limits with a magnitude above this are treated as "unbounded" (not drawn).
UNBOUNDED = 1e6
# What each `--plant` of `hmpc compare` is, for the report's header.
PLANT_DESCRIPTIONS = {
    "kinematic": "joint double integrator: the commanded acceleration integrated exactly, "
                 "no dynamics and no torques",
    "mujoco": "MuJoCo rigid-body physics driven by 1 kHz joint servos, torques clamped at "
              "the joints' effort limits",
}
# A torque subplot's y axis is widened to show +-limit only when the peak |tau| of
# the joint reaches this fraction of its limit; otherwise the limit is off scale
# (its value and the peak's fraction of it are in the subplot title).
TORQUE_LIMIT_IN_VIEW = 0.5


# --------------------------------------------------------------------------- files


def _atomic_write_text(path: Path, text: str) -> None:
    """Write `text` to a temporary file beside `path`, then rename it: an
    interrupted report leaves the previous file or none, never half of one."""
    tmp = path.with_name(f".{path.name}.tmp.{os.getpid()}")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _atomic_savefig(fig, path: Path, **kwargs) -> None:
    """fig.savefig into a temporary file beside `path`, then rename it."""
    tmp = path.with_name(f".{path.name}.tmp.{os.getpid()}")
    try:
        fig.savefig(tmp, format=path.suffix.lstrip(".") or "png", **kwargs)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


# --------------------------------------------------------------------------- data


@dataclass
class Run:
    robot: str
    controller: str
    path: Path | None  # run directory, None if the compare summary names none
    summary: dict | None = None
    log: dict | None = None  # column name -> np.ndarray (float, or str for text)
    problems: list = field(default_factory=list)  # human-readable load problems
    error: str | None = None  # error message recorded by `hmpc compare`, if any

    @property
    def has_log(self) -> bool:
        return self.log is not None and len(self.log.get("t", ())) > 0

    @property
    def failed(self) -> bool:
        return self.summary is None and not self.has_log


@dataclass
class Compare:
    root: Path
    task: str
    robots: list
    controllers: list
    runs: dict  # (robot, controller) -> Run
    notes: list = field(default_factory=list)
    plant: str | None = None  # "plant" of the top summary.json, None if it has none
    # "tuned_settings" of the top summary.json: controller -> the tuned settings
    # file it ran with (None: untuned); empty when the summary has none.
    tuned: dict = field(default_factory=dict)

    def run(self, robot, controller):
        return self.runs.get((robot, controller))

    def run_plant(self, run: Run) -> str | None:
        """The plant of one run: its own summary's, else the compare summary's."""
        p = run.summary.get("plant") if isinstance(run.summary, dict) else None
        return str(p) if p is not None else self.plant


def read_json(path: Path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def read_log(path: Path) -> dict:
    """Reads log.csv into {column: array}. Numeric columns become float arrays
    (unparsable cells -> NaN); a column with no numeric cell at all stays text."""
    with open(path, encoding="utf-8") as f:
        first = f.readline()
        header = [h.strip() for h in first.strip().split(",")] if first.strip() else []
        try:  # fast path (numpy's C parser): an all-numeric rectangular table
            with warnings.catch_warnings():  # an empty table warns; handled below
                warnings.simplefilter("ignore", UserWarning)
                data = np.loadtxt(f, delimiter=",", dtype=float, ndmin=2)
            if header and data.shape[1] == len(header):
                return {name: data[:, i].copy() for i, name in enumerate(header)}
            if header and data.size == 0:
                return {name: np.empty(0) for name in header}
        except ValueError:
            pass
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            return {}
        rows = [r for r in reader if r and any(c.strip() for c in r)]
    width = len(header)
    # Pad/cut ragged rows so the table is rectangular; missing cells become NaN.
    rows = [r[:width] + [""] * (width - len(r)) if len(r) != width else r for r in rows]
    table = np.array(rows, dtype=str).reshape(len(rows), width)
    cols = {}
    for i, name in enumerate(header):
        raw = np.char.strip(table[:, i])
        try:  # fast path: the whole column parses
            cols[name] = raw.astype(float)
            continue
        except ValueError:
            pass
        vals = np.empty(len(raw))
        numeric = 0
        for k, cell in enumerate(raw):
            try:
                vals[k] = float(cell)
                numeric += 1
            except ValueError:
                vals[k] = np.nan
        cols[name] = vals if numeric > 0 else raw
    return cols


def _load_run(robot, controller, path: Path | None, summary=None) -> Run:
    run = Run(robot=robot, controller=controller, path=path, summary=summary)
    if path is None or not path.is_dir():
        run.path = None
        return run
    if run.summary is None and (path / "summary.json").is_file():
        try:
            run.summary = read_json(path / "summary.json")
        except (OSError, ValueError) as e:
            run.problems.append(f"unreadable summary.json ({e})")
    if (path / "log.csv").is_file():
        try:
            run.log = read_log(path / "log.csv")
        except (OSError, ValueError, csv.Error) as e:
            run.problems.append(f"unreadable log.csv ({e})")
        if run.log is not None and not run.has_log:
            run.problems.append("log.csv has no rows")
    else:
        run.problems.append("no log.csv")
    return run


def load(root: Path) -> Compare:
    root = Path(root)
    summary_path = root / "summary.json"
    top = read_json(summary_path) if summary_path.is_file() else None
    notes = []
    runs = {}

    if isinstance(top, dict) and "controller" in top:  # a single `hmpc run`
        robot, ctrl = str(top.get("robot", "robot")), str(top["controller"])
        runs[(robot, ctrl)] = _load_run(robot, ctrl, root, summary=top)
        return Compare(root, str(top.get("task", "?")), [robot], [ctrl], runs, notes,
                       plant=_plant_name(top))

    if isinstance(top, dict):
        task = str(top.get("task", "?"))
        robots = [str(r) for r in top.get("robots", [])]
        controllers = [str(c) for c in top.get("controllers", [])] or list(DEFAULT_CONTROLLERS)
        for entry in top.get("runs", []) or []:
            if not isinstance(entry, dict):
                continue
            robot, ctrl = str(entry.get("robot", "?")), str(entry.get("controller", "?"))
            d = entry.get("dir")
            path = (root / d) if d else (root / robot / ctrl)
            summary = entry.get("summary") if isinstance(entry.get("summary"), dict) else None
            run = _load_run(robot, ctrl, path, summary=summary)
            for key in ("error", "message"):
                if entry.get(key):
                    run.error = str(entry[key])
                    run.problems.append(str(entry[key]))
            if run.path is None:
                run.problems.append(f"run directory {d or f'{robot}/{ctrl}'} does not exist")
            runs[(robot, ctrl)] = run
            if robot not in robots:
                robots.append(robot)
            if ctrl not in controllers:
                controllers.append(ctrl)
    else:
        notes.append("no summary.json in the directory; runs were discovered on disk")
        task = "?"
        robots, controllers = [], []
        for rdir in sorted(p for p in root.iterdir() if p.is_dir()):
            for cdir in sorted(p for p in rdir.iterdir() if p.is_dir()):
                if (cdir / "log.csv").is_file() or (cdir / "summary.json").is_file():
                    run = _load_run(rdir.name, cdir.name, cdir)
                    runs[(rdir.name, cdir.name)] = run
                    if rdir.name not in robots:
                        robots.append(rdir.name)
                    if cdir.name not in controllers:
                        controllers.append(cdir.name)
                    if task == "?" and run.summary:
                        task = str(run.summary.get("task", "?"))
        ordered = [c for c in DEFAULT_CONTROLLERS if c in controllers]
        controllers = ordered + [c for c in controllers if c not in ordered]
    plant = _plant_name(top) if isinstance(top, dict) else None
    tuned = top.get("tuned_settings") if isinstance(top, dict) else None
    tuned = {str(k): (str(v) if v is not None else None)
             for k, v in tuned.items()} if isinstance(tuned, dict) else {}
    return Compare(root, task, robots, controllers, runs, notes, plant=plant, tuned=tuned)


def _plant_name(summary: dict) -> str | None:
    p = summary.get("plant")
    return str(p) if p is not None else None


# --------------------------------------------------------------------- statistics


def _summary_get(summary, *keys):
    cur = summary
    for k in keys:
        if not isinstance(cur, dict) or k not in cur:
            return None
        cur = cur[k]
    return cur


def _num(v):
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f


def box_of(block, steps, scale=1.0) -> dict | None:
    """The box of one of summary.json's Stats blocks (median, p25, p75, p95,
    max, rms, whisker_low, whisker_high, outliers), times `scale`, with the
    spans the claims compare (iqr, whisker_span) and `n` = `steps` (the
    sample is one value per step). None when the block lacks a number."""
    if not isinstance(block, dict):
        return None
    keys = ("median", "p25", "p75", "p95", "max", "rms", "whisker_low", "whisker_high")
    vals = {k: _num(block.get(k)) for k in keys}
    outliers = _num(block.get("outliers"))
    if any(v is None for v in vals.values()) or outliers is None:
        return None
    b = {k: v * scale for k, v in vals.items()}
    b["iqr"] = b["p75"] - b["p25"]
    b["whisker_span"] = b["whisker_high"] - b["whisker_low"]
    b["outliers"] = int(outliers)
    b["n"] = steps
    return b


def _cols(log, prefix, names):
    if log is None or any(f"{prefix}_{n}" not in log for n in names):
        return None
    try:
        return np.column_stack([np.asarray(log[f"{prefix}_{n}"], dtype=float) for n in names])
    except (TypeError, ValueError):
        return None


def position_error_samples_m(run: Run) -> dict | None:
    """Per-step |position error| per axis from log.csv, metres: {"x","y","z"} ->
    array (to draw the box plots' outliers; never a statistic of the report)."""
    if not run.has_log:
        return None
    ep = _cols(run.log, "ep", AXES)
    if ep is None:
        p, pref = _cols(run.log, "p", AXES), _cols(run.log, "pref", AXES)
        if p is None or pref is None:
            return None
        ep = p - pref
    ep = np.abs(ep)
    return {a: ep[:, i] for i, a in enumerate(AXES)}


def fliers(samples, box) -> np.ndarray:
    """The finite `samples` beyond the box's whiskers (same unit as the box):
    the dots of a box plot. log.csv prints 9 significant digits, so a sample
    within 1e-8 (relative) of a whisker is on it."""
    if samples is None:
        return np.empty(0)
    x = np.asarray(samples, dtype=float)
    x = x[np.isfinite(x)]
    lo, hi = box["whisker_low"], box["whisker_high"]
    return x[(x < lo - 1e-8 * abs(lo)) | (x > hi + 1e-8 * abs(hi))]


def joint_count(log) -> int:
    if not log:
        return 0
    n = 0
    while f"q_{n}" in log:
        n += 1
    return n


def _finite_peak(x) -> float | None:
    """Largest |x| over the finite entries of x (None if there are none)."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    return float(np.abs(x).max()) if x.size else None


def torque_count(log) -> int:
    """Number of numeric tau_0, tau_1, ... columns (0 on the kinematic plant)."""
    if not log:
        return 0
    n = 0
    while f"tau_{n}" in log and np.asarray(log[f"tau_{n}"]).dtype.kind == "f":
        n += 1
    return n


@dataclass
class RunStats:
    """What the table and the claims need about one run (errors in mm / deg),
    all of it from the run's summary.json (None where it has no number)."""

    dof: int | None
    completed: bool | None
    steps: int | None
    pos_norm: dict | None  # {"median","p75","max"} in mm
    pos_axis_median: dict  # axis -> mm or None
    pos_axis_box: dict  # axis -> box_of (mm, with the log's "fliers" to draw) or None
    ori_norm_median_deg: float | None
    violations: int | None
    solve_median_us: float | None
    solve_p99_us: float | None
    mismatches: list  # where log.csv does not belong to summary.json
    torque_ratio: float | None = None  # summary torque.max_ratio, None if not recorded
    torque_unbounded: bool = False  # every effort limit is null: no ratio to show
    saturated_steps: int | None = None
    plant_diverged: bool | None = None


def run_stats(run: Run) -> RunStats:
    s = run.summary or {}
    mism = []
    dof = int(s["dof"]) if _num(s.get("dof")) is not None else None
    completed = s.get("completed") if isinstance(s.get("completed"), bool) else None
    steps = int(s["steps"]) if _num(s.get("steps")) is not None else None
    if run.has_log and steps is not None:
        rows = int(len(run.log["t"]))
        if steps != rows:
            mism.append(f"steps: summary {steps}, log.csv has {rows} rows")

    norm = box_of(_summary_get(s, "position_error_m", "norm"), steps, M_TO_MM)
    pos_norm = {k: norm[k] for k in ("median", "p75", "max")} if norm else None
    samples = position_error_samples_m(run)
    axis_box, axis_median = {}, {}
    for a in AXES:
        b = box_of(_summary_get(s, "position_error_m", a), steps, M_TO_MM)
        if b is not None:
            b["fliers"] = fliers(samples[a] * M_TO_MM if samples else None, b)
        axis_box[a] = b
        v = _num(_summary_get(s, "position_error_m", a, "median"))
        axis_median[a] = v * M_TO_MM if v is not None else None
    v = _num(_summary_get(s, "orientation_error_rad", "norm", "median"))
    ori = v * RAD_TO_DEG if v is not None else None

    viol = s.get("joint_limit_violations")
    violations = None
    if isinstance(viol, dict):
        parts = [_num(viol.get(k)) for k in ("position", "velocity", "acceleration")]
        if all(p is not None for p in parts):
            violations = int(sum(parts))

    solve_med = _num(_summary_get(s, "solve_time_us", "median"))
    solve_p99 = _num(_summary_get(s, "solve_time_us", "p99"))
    torque = s.get("torque") if isinstance(s.get("torque"), dict) else {}
    limits = torque.get("effort_limit_Nm")
    unbounded = isinstance(limits, list) and len(limits) > 0 and all(
        v is None for v in _finite_limits(limits, len(limits)))
    ratio = _num(torque.get("max_ratio"))
    sat = _num(torque.get("saturated_steps"))
    diverged = s.get("plant_diverged") if isinstance(s.get("plant_diverged"), bool) else None
    return RunStats(
        dof, completed, steps, pos_norm, axis_median, axis_box, ori, violations, solve_med,
        solve_p99, mism, torque_ratio=ratio, torque_unbounded=unbounded,
        saturated_steps=int(sat) if sat is not None else None, plant_diverged=diverged,
    )


# ------------------------------------------------------------------------ claims

CLAIMS = (
    ("median", "lowest median"),
    ("iqr", "narrower IQR"),
    ("outliers", "fewer outliers"),
    ("whisker_span", "shorter whiskers"),
)


def claims(cmp: Compare, stats: dict):
    """Per robot and axis: does hmpc beat every other controller present?

    Returns a list of rows {"robot","axis","against": [controllers],
    "cells": {claim: "yes"|"no"|"tie"|"n/a"}, "flags": [..]}. "yes" means hmpc is
    strictly below every other controller, "tie" that it equals the best other
    one, "no" that some other controller is strictly below it."""
    rows = []
    others = [c for c in cmp.controllers if c not in (REFERENCE_CONTROLLER, ORACLE)]
    for robot in cmp.robots:
        ref = stats.get((robot, REFERENCE_CONTROLLER))
        for axis in AXES:
            ref_box = ref.pos_axis_box.get(axis) if ref else None
            against = []
            boxes = []
            for c in others:
                st = stats.get((robot, c))
                b = st.pos_axis_box.get(axis) if st else None
                if b is not None:
                    against.append(c)
                    boxes.append(b)
            cells = {}
            for key, _ in CLAIMS:
                if ref_box is None or not boxes:
                    cells[key] = "n/a"
                    continue
                best = min(b[key] for b in boxes)
                mine = ref_box[key]
                # Ties are judged with a tolerance for float noise, not for effect size.
                tol = 1e-12 * max(1.0, abs(best), abs(mine))
                if mine < best - tol:
                    cells[key] = "yes"
                elif abs(mine - best) <= tol:
                    cells[key] = "tie"
                else:
                    cells[key] = "no"
            flags = [] if ref_box is not None else [f"no {REFERENCE_CONTROLLER} data"]
            missing = [c for c in others if c not in against]
            if missing and ref_box is not None:
                flags.append("no data for " + ", ".join(missing))
            incomplete = [
                c
                for c in [REFERENCE_CONTROLLER] + against
                if stats.get((robot, c)) and stats[(robot, c)].completed is False
            ]
            if incomplete:
                flags.append("did not complete: " + ", ".join(incomplete))
            rows.append(
                {"robot": robot, "axis": axis, "against": against, "cells": cells, "flags": flags}
            )
    return rows


# ------------------------------------------------------------------------ tables


def fmt(v, digits=4) -> str:
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if not math.isfinite(v):
        return str(v)
    if abs(v) >= 10 ** digits:
        return f"{v:.0f}"
    return f"{v:.{digits}g}"


TABLE_HEADER = (
    "| robot | dof | controller | completed | steps | pos. err. norm median [mm] | p75 [mm] "
    "| max [mm] | median x [mm] | median y [mm] | median z [mm] | ori. err. norm median [deg] "
    "| limit violations | solve median [us] | solve p99 [us] |"
)


# Appended to TABLE_HEADER when a run is on a physics plant (see physics_plant).
TORQUE_HEADER = " max torque / limit | saturated steps | plant diverged |"


def physics_plant(cmp: Compare) -> bool:
    """True when some run is on the mujoco plant or logged joint torques: the
    results table then has the torque columns."""
    return any(cmp.run_plant(run) == "mujoco" or (run.has_log and torque_count(run.log) > 0)
               for run in cmp.runs.values())


def torque_cells(cmp: Compare, run: Run, st: RunStats) -> list:
    """The TORQUE_HEADER cells of one run: "n/a" where the summary has no number,
    "unbounded" when no joint has an effort limit, "-" on the kinematic plant."""
    if cmp.run_plant(run) == "kinematic":
        return ["-", "-", "-"]
    ratio = "unbounded" if st.torque_unbounded else fmt(st.torque_ratio, 3)
    return [ratio, fmt(st.saturated_steps), fmt(st.plant_diverged)]


def results_table(cmp: Compare, stats: dict) -> str:
    header = TABLE_HEADER + (TORQUE_HEADER if physics_plant(cmp) else "")
    lines = [header, "|" + "---|" * header.count(" | ") + "---|"]
    ncols = header.count(" | ") + 1
    for robot in cmp.robots:
        for ctrl in cmp.controllers:
            run = cmp.run(robot, ctrl)
            if run is None or run.failed:
                why = "run missing" if run is None else "run failed"
                if run is not None and run.error:
                    why += f" ({run.error})"
                dof = "n/a"
                # The DoF is a property of the robot: take it from a sibling run.
                for c in cmp.controllers:
                    st = stats.get((robot, c))
                    if st and st.dof:
                        dof = str(st.dof)
                        break
                cells = [robot, dof, ctrl, why] + ["-"] * (ncols - 4)
                lines.append("| " + " | ".join(cells) + " |")
                continue
            st = stats[(robot, ctrl)]
            pn = st.pos_norm or {}
            completed = fmt(st.completed) if st.completed is not None else "n/a"
            cells = [
                robot,
                fmt(st.dof),
                ctrl,
                completed,
                fmt(st.steps),
                fmt(pn.get("median")),
                fmt(pn.get("p75")),
                fmt(pn.get("max")),
                fmt(st.pos_axis_median.get("x")),
                fmt(st.pos_axis_median.get("y")),
                fmt(st.pos_axis_median.get("z")),
                fmt(st.ori_norm_median_deg),
                fmt(st.violations),
                fmt(st.solve_median_us, 3),
                fmt(st.solve_p99_us, 3),
            ]
            if ncols > len(cells):
                cells += torque_cells(cmp, run, st)
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def describe_disturbances(d) -> str:
    """One line for a run summary's "disturbances" object ("none" when every
    disturbance is off). Keys this function does not know are listed as they are."""
    if not isinstance(d, dict):
        return "not recorded"
    parts = []
    delay = d.get("delay") is True
    nq, nv = _num(d.get("noise_q_rad")) or 0.0, _num(d.get("noise_v_rad_s")) or 0.0
    me, payload = _num(d.get("model_error")) or 0.0, _num(d.get("payload_kg")) or 0.0
    if delay:
        parts.append("each command applied one period late")
    if nq > 0:
        parts.append(f"measured joint position noise std {nq:g} rad")
    if nv > 0:
        parts.append(f"measured joint velocity noise std {nv:g} rad/s")
    if me > 0:
        parts.append(f"model error {me:g} (every body's mass and inertia scaled by a seeded "
                     f"factor in [{1 - me:g}, {1 + me:g}])")
    if payload > 0:
        parts.append(f"payload {payload:g} kg at the end effector")
    known = {"delay", "noise_q_rad", "noise_v_rad_s", "model_error", "payload_kg", "seed",
             "controller_informed"}
    for key in sorted(k for k in d if k not in known):
        if d[key] not in (None, False, 0, 0.0, "", [], {}):
            parts.append(f"{key} = {json.dumps(d[key])}")
    if not parts:
        return "none"
    if delay or nq > 0 or nv > 0:
        informed = d.get("controller_informed")
        if informed is True:
            parts.append("the controller is told the delay and noise (compensation, margins)")
        elif informed is False:
            parts.append("the controller is not told the delay and noise")
    if (nq > 0 or nv > 0 or me > 0) and d.get("seed") is not None:
        parts.append(f"seed {d['seed']}")
    return "; ".join(parts)


def _grouped(cmp: Compare, value_of) -> dict:
    """{value: ["robot/controller", ...]} over the runs that have a summary."""
    groups = {}
    for (robot, ctrl), run in cmp.runs.items():
        if run.summary is None:
            continue
        groups.setdefault(value_of(run), []).append(f"{robot}/{ctrl}")
    return groups


def plant_markdown(cmp: Compare) -> list:
    """Report lines naming the plant and the disturbances of the runs: one line
    each when all runs agree, else a list of the values with the runs of each."""
    plants = _grouped(cmp, cmp.run_plant) or {cmp.plant: []}

    def plant_text(p):
        if p is None:
            return "not recorded in summary.json"
        desc = PLANT_DESCRIPTIONS.get(p)
        return f"**{p}**" + (f" ({desc})" if desc else "")

    dist = _grouped(cmp, lambda r: describe_disturbances(r.summary.get("disturbances")))
    lines = []
    for title, groups, text in (("Plant", plants, plant_text),
                                ("Disturbances", dist, lambda d: d or "not recorded")):
        if len(groups) <= 1:
            lines += [f"{title}: {text(next(iter(groups), None))}.", ""]
        else:
            lines += [f"{title} (differ between runs):", ""]
            lines += [f"- {text(v)}: {', '.join(runs)}" for v, runs in groups.items()]
            lines.append("")
    return lines


def settings_markdown(cmp: Compare) -> list:
    """Report lines saying, per controller, which settings its runs used: the
    preset and hierarchy mode of its summaries and the tuned file, if any."""
    lines = ["Settings:", ""]
    for ctrl in cmp.controllers:
        presets = sorted({str(r.summary.get("preset", "not recorded")) for (_, c), r in
                          cmp.runs.items() if c == ctrl and isinstance(r.summary, dict)})
        modes = sorted({str(r.summary.get("hierarchy_mode", "not recorded")) for (_, c), r in
                        cmp.runs.items() if c == ctrl and isinstance(r.summary, dict)})
        if ctrl not in cmp.tuned:
            tuned = "tuned settings not recorded"
        elif cmp.tuned[ctrl] is None:
            tuned = "untuned"
        else:
            tuned = f"tuned fields from `{Path(cmp.tuned[ctrl]).name}` (hmpc tune, docs/tuning.md)"
        text = f"- {ctrl}: preset {', '.join(presets) or 'not recorded'}, {tuned}"
        if ctrl == REFERENCE_CONTROLLER:
            text += f", hierarchy mode {', '.join(modes) or 'not recorded'}"
        lines.append(text + ".")
    lines.append("")
    return lines


def oracle_gap(cmp: Compare, stats: dict) -> list:
    """Per robot and controller, the gap to the oracle's run of that robot.

    Rows {"robot","controller","median","oracle_median","ratio","max","oracle_max",
    "completed","oracle_completed","meets"}; errors in mm (position norm), ratio =
    median / oracle median (None when the oracle's is 0 or missing), meets = median
    <= ORACLE_FACTOR x the oracle's or < ORACLE_ABS_MM (None without data)."""
    rows = []
    for robot in cmp.robots:
        o = stats.get((robot, ORACLE))
        on = o.pos_norm if o else None
        for c in cmp.controllers:
            if c == ORACLE:
                continue
            st = stats.get((robot, c))
            pn = st.pos_norm if st else None
            med = pn.get("median") if pn else None
            omed = on.get("median") if on else None
            ratio = med / omed if med is not None and omed else None
            meets = None
            if med is not None and omed is not None:
                meets = med <= ORACLE_FACTOR * omed or med < ORACLE_ABS_MM
            rows.append({
                "robot": robot, "controller": c, "median": med, "oracle_median": omed,
                "ratio": ratio, "max": pn.get("max") if pn else None,
                "oracle_max": on.get("max") if on else None,
                "completed": st.completed if st else None,
                "oracle_completed": o.completed if o else None, "meets": meets,
            })
    return rows


def oracle_markdown(rows) -> str:
    out = [
        "The oracle (docs/oracle.md) is the best high-priority tracking found offline, with "
        "the whole reference known, under the same limits and dt on the kinematic plant: "
        "a local optimum of the summed squared error, so a lower bound only in practice. "
        f"**meets** = the controller's median position error is within {ORACLE_FACTOR:g}x "
        f"the oracle's or under {ORACLE_ABS_MM:g} mm. Errors are position-error norms in mm.",
        "",
        "| robot | controller | median [mm] | oracle median [mm] | median / oracle | max [mm] "
        "| oracle max [mm] | completed | oracle completed | meets |",
        "|" + "---|" * 10,
    ]
    yn = {True: "yes", False: "no", None: "n/a"}
    for r in rows:
        out.append(
            f"| {r['robot']} | {r['controller']} | {fmt(r['median'])} | {fmt(r['oracle_median'])} "
            f"| {fmt(r['ratio'], 3)} | {fmt(r['max'])} | {fmt(r['oracle_max'])} "
            f"| {yn[r['completed']]} | {yn[r['oracle_completed']]} | {yn[r['meets']]} |")
    return "\n".join(out)


def claims_markdown(rows) -> str:
    out = []
    out.append(
        "The paper states that, for the high-priority (position) task, H-MPC has a lower "
        "median error than MPC and HQP on every axis, a narrower interquartile range, fewer "
        "outliers and shorter whiskers. Each cell below checks one of these statements for one "
        "robot and axis against the other controllers with data: **yes** = hmpc is strictly "
        "lower than all of them, **no** = at least one of them is strictly lower, **tie** = hmpc "
        "equals the lowest of them, **n/a** = not enough runs to compare. Whisker length is "
        "the span from the lower to the upper whisker (1.5 IQR rule); outliers are the points "
        "beyond the whiskers. All numbers are summary.json's statistics of the per-step errors."
    )
    out.append("")
    header = "| robot | axis | compared with | " + " | ".join(t for _, t in CLAIMS) + " | notes |"
    out.append(header)
    out.append("|" + "---|" * (len(CLAIMS) + 4))
    totals = {k: [0, 0] for k, _ in CLAIMS}  # yes, judged
    for r in rows:
        cells = [r["cells"][k] for k, _ in CLAIMS]
        for k, _ in CLAIMS:
            if r["cells"][k] != "n/a":
                totals[k][1] += 1
                totals[k][0] += r["cells"][k] == "yes"
        against = ", ".join(r["against"]) or "-"
        notes = "; ".join(r["flags"]) or ""
        out.append(f"| {r['robot']} | {r['axis']} | {against} | " + " | ".join(cells) + f" | {notes} |")
    out.append("")
    yes = sum(t[0] for t in totals.values())
    judged = sum(t[1] for t in totals.values())
    for k, title in CLAIMS:
        out.append(f"- {title}: yes in {totals[k][0]} of {totals[k][1]} robot-axis cases")
    out.append(f"- overall: the statement holds in {yes} of {judged} comparisons")
    return "\n".join(out)


def detail_markdown(cmp: Compare, stats: dict) -> str:
    out = [
        "| robot | axis | controller | median [mm] | IQR [mm] | whiskers [mm] | outliers | n |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for robot in cmp.robots:
        for axis in AXES:
            for ctrl in cmp.controllers:
                st = stats.get((robot, ctrl))
                b = st.pos_axis_box.get(axis) if st else None
                if b is None:
                    continue
                out.append(
                    f"| {robot} | {axis} | {ctrl} | {fmt(b['median'])} | {fmt(b['iqr'])} "
                    f"| {fmt(b['whisker_low'])} .. {fmt(b['whisker_high'])} | {b['outliers']} "
                    f"| {b['n']} |"
                )
    return "\n".join(out)


# ----------------------------------------------------------------------- figures


def controller_colour(ctrl, controllers):
    if ctrl in CONTROLLER_COLOURS:
        return CONTROLLER_COLOURS[ctrl]
    extra = [c for c in controllers if c not in CONTROLLER_COLOURS]
    return EXTRA_COLOURS[extra.index(ctrl) % len(EXTRA_COLOURS)] if ctrl in extra else "k"


def _safe_name(robot: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in robot)


def _use_log_scale(boxes) -> bool:
    """True when the plotted data span more than two decades: from the smallest
    positive lower whisker/quartile to the largest value drawn."""
    lows, highs = [], []
    for b in boxes:
        lows += [v for v in (b["whisker_low"], b["p25"], b["median"]) if v > 0]
        highs.append(b["max"])
    if not lows or not highs:
        return False
    return max(highs) / min(lows) > 100.0


def fig_box(plt, cmp: Compare, stats: dict, path: Path):
    from matplotlib.patches import Patch

    n = len(cmp.robots)
    ncols = min(3, max(1, n))
    nrows = math.ceil(n / ncols)
    fig, axs = plt.subplots(nrows, ncols, figsize=(max(5.5, 4.6 * ncols), 0.8 + 3.4 * nrows),
                            squeeze=False, layout="constrained")
    k = len(cmp.controllers)
    width = 0.8 / max(k, 1)
    for i, robot in enumerate(cmp.robots):
        ax = axs[i // ncols][i % ncols]
        dof = next((stats[(robot, c)].dof for c in cmp.controllers
                    if (robot, c) in stats and stats[(robot, c)].dof), None)
        ax.set_title(f"{robot}" + (f" ({dof} DoF)" if dof else ""), fontsize=10)
        boxes = [b for c in cmp.controllers
                 for b in (stats[(robot, c)].pos_axis_box.values() if (robot, c) in stats else [])
                 if b]
        logy = _use_log_scale(boxes)
        if not boxes:
            ax.text(0.5, 0.5, "no position-error statistics\n(all runs failed or missing)",
                    ha="center", va="center", transform=ax.transAxes, fontsize=9, color="0.4")
            ax.set_xticks([])
            ax.set_yticks([])
            continue
        for j, ctrl in enumerate(cmp.controllers):
            st = stats.get((robot, ctrl))
            colour = controller_colour(ctrl, cmp.controllers)
            for a_i, axis in enumerate(AXES):
                pos = a_i + (j - (k - 1) / 2) * width
                b = st.pos_axis_box.get(axis) if st else None
                if b is None:
                    ax.text(pos, 0.02, "no data", rotation=90, transform=ax.get_xaxis_transform(),
                            ha="center", va="bottom", fontsize=7, color=colour)
                    continue
                clip = (lambda v: max(v, LOG_FLOOR_MM)) if logy else (lambda v: v)
                fl = b["fliers"]
                bx = {
                    "med": clip(b["median"]), "q1": clip(b["p25"]), "q3": clip(b["p75"]),
                    "whislo": clip(b["whisker_low"]), "whishi": clip(b["whisker_high"]),
                    "fliers": np.maximum(fl, LOG_FLOOR_MM) if logy else fl,
                }
                ax.bxp(
                    [bx], positions=[pos], widths=width * 0.85, patch_artist=True,
                    showfliers=True, manage_ticks=False,
                    boxprops={"facecolor": colour, "alpha": 0.55, "edgecolor": colour},
                    medianprops={"color": "black", "linewidth": 1.3},
                    whiskerprops={"color": colour}, capprops={"color": colour},
                    flierprops={"marker": ".", "markersize": 2.5, "markerfacecolor": colour,
                                "markeredgecolor": colour, "alpha": 0.5, "linestyle": "none"},
                )
            if st is not None and st.completed is False:
                ax.text(0.99, 0.98 - 0.07 * j, f"{ctrl}: did not complete", ha="right",
                        va="top", transform=ax.transAxes, fontsize=7, color=colour)
        if logy:
            ax.set_yscale("log")
        ax.set_xticks(range(len(AXES)))
        ax.set_xticklabels(AXES)
        ax.set_xlim(-0.5, len(AXES) - 0.5)
        ax.set_ylabel("|position error| [mm]" + (" (log)" if logy else ""))
        ax.grid(True, axis="y", which="major", alpha=0.3)
    for i in range(n, nrows * ncols):
        axs[i // ncols][i % ncols].set_visible(False)
    handles = [Patch(facecolor=controller_colour(c, cmp.controllers), alpha=0.55, label=c)
               for c in cmp.controllers]
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), frameon=False)
    fig.suptitle(f"Per-step |position error| per axis, task {cmp.task}\n"
                 "boxes: quartiles, whiskers: 1.5 IQR, dots: outliers", fontsize=10)
    _atomic_savefig(fig, path, dpi=120)
    plt.close(fig)


def _finite_limits(values, n):
    if not isinstance(values, (list, tuple)) or len(values) < n:
        return [None] * n
    out = []
    for v in values[:n]:
        f = _num(v)
        out.append(f if f is not None and math.isfinite(f) and abs(f) < UNBOUNDED else None)
    return out


def fig_joints(plt, cmp: Compare, robot: str, run: Run, path: Path):
    log = run.log
    n = joint_count(log)
    t = log["t"]
    limits = _summary_get(run.summary, "limits") or {}
    qmin, qmax = _finite_limits(limits.get("q_min"), n), _finite_limits(limits.get("q_max"), n)
    vmax = _finite_limits(limits.get("v_max"), n)
    cmap = plt.get_cmap("tab10" if n <= 10 else "tab20")
    fig, (ax_q, ax_v) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for i in range(n):
        c = cmap(i % cmap.N)
        ax_q.plot(t, log[f"q_{i}"], color=c, lw=1.2, label=f"q{i}")
        for lim in (qmin[i], qmax[i]):
            if lim is not None:
                ax_q.axhline(lim, color=c, ls="--", lw=0.8, alpha=0.8)
        if f"qd_{i}" in log:
            ax_v.plot(t, log[f"qd_{i}"], color=c, lw=1.2, label=f"q{i}")
        if vmax[i] is not None:
            for lim in (-vmax[i], vmax[i]):
                ax_v.axhline(lim, color=c, ls="--", lw=0.8, alpha=0.8)
    # Phase boundaries as faint vertical lines: they explain kinks in the curves.
    phase = log.get("phase")
    if phase is not None and len(phase) > 1:
        change = np.nonzero(phase[1:] != phase[:-1])[0] + 1
        for k in change[:50]:
            for ax in (ax_q, ax_v):
                ax.axvline(t[k], color="0.6", lw=0.6, ls=":")
    status = log.get("status")
    if status is not None and status.dtype.kind == "f":
        bad = np.nonzero(np.nan_to_num(status, nan=1.0) != 0)[0]
        if bad.size:
            ax_v.plot(t[bad], np.full(bad.size, 0.03), "|", color="red", ms=8,
                      transform=ax_v.get_xaxis_transform(), label="solver status != 0")
    ax_q.set_ylabel("joint position [rad]")
    ax_v.set_ylabel("joint velocity [rad/s]")
    ax_v.set_xlabel("t [s]")
    for ax in (ax_q, ax_v):
        ax.grid(True, alpha=0.3)
    ax_q.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8, frameon=False)
    handles, labels = ax_v.get_legend_handles_labels()
    if "solver status != 0" in labels:
        k = labels.index("solver status != 0")
        ax_v.legend([handles[k]], [labels[k]], loc="center left", bbox_to_anchor=(1.01, 0.5),
                    fontsize=8, frameon=False)
    title = f"{robot}: {run.controller} joint trajectories (limits dashed)"
    if run.summary and run.summary.get("completed") is False:
        title += ", run did not complete"
    ax_q.set_title(title, fontsize=10)
    fig.tight_layout()
    _atomic_savefig(fig, path, dpi=120)
    plt.close(fig)


def _effort_limits(runs, n) -> list:
    """Per-joint effort limits [N m] from the first run (reference controller
    first) whose summary has torque.effort_limit_Nm; None where unbounded (null,
    non-finite, not positive or beyond UNBOUNDED)."""
    for r in sorted(runs, key=lambda r: r.controller != REFERENCE_CONTROLLER):
        limits = _summary_get(r.summary, "torque", "effort_limit_Nm")
        if isinstance(limits, list):
            padded = _finite_limits(limits + [None] * max(0, n - len(limits)), n)
            return [v if v is not None and v > 0 else None for v in padded]
    return [None] * n


def fig_torques(plt, cmp: Compare, robot: str, path: Path) -> bool:
    """Joint torques over time of every controller on `robot`, one subplot per
    joint, +-effort limit dashed. False (nothing written) if no run logged tau_j."""
    from matplotlib.lines import Line2D

    runs = [r for c in cmp.controllers if (r := cmp.run(robot, c)) is not None and r.has_log
            and torque_count(r.log) > 0]
    if not runs:
        return False
    n = max(torque_count(r.log) for r in runs)
    limits = _effort_limits(runs, n)
    ref = next((r for r in runs if r.controller == REFERENCE_CONTROLLER), runs[0])
    ncols = 1 if n <= 3 else 2
    nrows = math.ceil(n / ncols)
    fig, axs = plt.subplots(nrows, ncols, figsize=(6.0 * ncols + 1.0, 1.2 + 2.1 * nrows),
                            sharex=True, squeeze=False, layout="constrained")
    phase = ref.log.get("phase")
    change = []
    if phase is not None and len(phase) > 1:
        change = list(np.nonzero(phase[1:] != phase[:-1])[0][:50] + 1)
    limit_drawn = False
    for j in range(n):
        ax = axs[j // ncols][j % ncols]
        peak = 0.0
        for r in runs:
            tau = r.log.get(f"tau_{j}")
            if tau is None or tau.dtype.kind != "f" or _finite_peak(tau) is None:
                continue
            peak = max(peak, _finite_peak(tau))
            ax.plot(r.log["t"], tau, color=controller_colour(r.controller, cmp.controllers),
                    lw=1.0, alpha=0.9, zorder=3 if r is ref else 2)
        for k in change:
            ax.axvline(ref.log["t"][k], color="0.6", lw=0.6, ls=":")
        lim = limits[j]
        if lim is None:
            ax.set_title(f"joint {j}: no effort limit", fontsize=9)
        else:
            # The drawn curves' peak only places the view (the limit in it or off scale).
            in_view = peak >= TORQUE_LIMIT_IN_VIEW * lim
            limit_drawn |= in_view
            ylim = ax.get_ylim()
            for v in (-lim, lim):
                ax.axhline(v, color="0.2", ls="--", lw=0.9)
            if not in_view:
                ax.set_ylim(ylim)
            ax.set_title(f"joint {j}: effort limit \u00b1{lim:g} N m"
                         + ("" if in_view else " (off scale)"), fontsize=9)
        ax.set_ylabel("tau [N m]")
        ax.grid(True, alpha=0.3)
    for i in range(n, nrows * ncols):
        axs[i // ncols][i % ncols].set_visible(False)
        axs[i // ncols - 1][i % ncols].xaxis.set_tick_params(labelbottom=True)
        axs[i // ncols - 1][i % ncols].set_xlabel("t [s]")
    for c in range(min(ncols, n)):
        if (nrows - 1) * ncols + c < n:
            axs[nrows - 1][c].set_xlabel("t [s]")
    handles = []
    for r in runs:
        label = r.controller
        ratio = _num(_summary_get(r.summary, "torque", "max_ratio"))
        if ratio is not None and any(v is not None for v in limits):
            label += f": max |tau| / limit {fmt(ratio, 3)}"
        if _summary_get(r.summary, "plant_diverged") is True:
            label += " (plant diverged)"
        elif _summary_get(r.summary, "completed") is False:
            label += " (did not complete)"
        handles.append(Line2D([], [], color=controller_colour(r.controller, cmp.controllers),
                              lw=1.5, label=label))
    if limit_drawn:
        handles.append(Line2D([], [], color="0.2", ls="--", lw=0.9, label="\u00b1effort limit"))
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), frameon=False,
               fontsize=8)
    fig.suptitle(f"{robot}: applied joint torques (last 1 kHz servo tick of each control "
                 f"period), task {cmp.task}\nmax |tau| / limit: summary.json's, over every "
                 "servo tick and joint", fontsize=10)
    _atomic_savefig(fig, path, dpi=120)
    plt.close(fig)
    return True


def fig_path(plt, cmp: Compare, robot: str, path: Path) -> bool:
    runs = [r for c in cmp.controllers if (r := cmp.run(robot, c)) is not None and r.has_log
            and _cols(r.log, "p", AXES) is not None]
    if not runs:
        return False
    main = next((r for r in runs if r.controller == REFERENCE_CONTROLLER), None)
    ref_run = main or runs[0]
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    pts = []
    pref = _cols(ref_run.log, "pref", AXES)
    if pref is not None:
        ax.plot(*pref.T, color="black", ls="--", lw=1.2, label="reference")
        pts.append(pref)
    for r in runs:
        p = _cols(r.log, "p", AXES)
        pts.append(p)
        colour = controller_colour(r.controller, cmp.controllers)
        if r is main:
            ax.plot(*p.T, color=colour, lw=1.8, label=f"{r.controller} (executed)")
        else:
            ax.plot(*p.T, color=colour, lw=0.9, alpha=0.45, label=r.controller)
    start_src = pref if pref is not None else _cols(ref_run.log, "p", AXES)
    ax.scatter(*start_src[0], color="green", s=50, depthshade=False, label="start", zorder=5)
    ax.scatter(*start_src[-1], facecolors="none", edgecolors="red", s=70, linewidths=1.5,
               depthshade=False, label="end (reference)", zorder=5)
    if main is not None:
        pe = _cols(main.log, "p", AXES)[-1]
        ax.scatter(*pe, color="red", marker="x", s=50, depthshade=False,
                   label=f"end ({main.controller})", zorder=5)
    allp = np.vstack([p[np.all(np.isfinite(p), axis=1)] for p in pts])
    if allp.size:
        span = np.maximum(allp.max(axis=0) - allp.min(axis=0), 1e-3)
        ax.set_box_aspect(span / span.max())
    from matplotlib.ticker import MaxNLocator

    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    title = f"{robot}: end-effector path"
    if main is None:
        title += f" (no {REFERENCE_CONTROLLER} log; reference from {ref_run.controller})"
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    _atomic_savefig(fig, path, dpi=120)
    plt.close(fig)
    return True


def make_figures(cmp: Compare, stats: dict):
    """Writes the figures. Returns (list of (title, filename)), notes)."""
    try:
        os.environ.setdefault("MPLBACKEND", "Agg")
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        return None, [f"matplotlib is not available ({e}); no figures were made"]
    figures, notes = [], []
    if any(b for st in stats.values() for b in st.pos_axis_box.values()):
        fig_box(plt, cmp, stats, cmp.root / "box_position_error.png")
        figures.append(("Per-step position error per axis (box plots)", "box_position_error.png"))
    else:
        notes.append("no position-error statistics in any summary.json: box plot not drawn")
    for robot in cmp.robots:
        name = _safe_name(robot)
        run = cmp.run(robot, REFERENCE_CONTROLLER)
        if run is not None and run.has_log and joint_count(run.log) > 0:
            fn = f"joints_{name}.png"
            fig_joints(plt, cmp, robot, run, cmp.root / fn)
            figures.append((f"{robot}: joint positions and velocities ({run.controller})", fn))
        else:
            notes.append(f"{robot}: no {REFERENCE_CONTROLLER} log, joint figure not drawn")
        fn = f"path_{name}.png"
        if fig_path(plt, cmp, robot, cmp.root / fn):
            figures.append((f"{robot}: end-effector path", fn))
        else:
            notes.append(f"{robot}: no logged end-effector positions, path figure not drawn")
        fn = f"torques_{name}.png"
        if fig_torques(plt, cmp, robot, cmp.root / fn):
            figures.append((f"{robot}: joint torques", fn))
        elif any(cmp.run_plant(r) == "mujoco" for c in cmp.controllers
                 if (r := cmp.run(robot, c)) is not None):
            notes.append(f"{robot}: no tau_j columns in any log, torque figure not drawn")
    return figures, notes


# ------------------------------------------------------------------------ report


def compute_stats(cmp: Compare) -> dict:
    return {key: run_stats(run) for key, run in cmp.runs.items() if not run.failed}


def write_report(cmp: Compare, with_figures: bool = True) -> Path:
    stats = compute_stats(cmp)
    figures, fig_notes = make_figures(cmp, stats) if with_figures else (None, ["figures skipped"])
    lines = [f"# hmpc controller comparison: task {cmp.task}", ""]
    lines.append(f"Robots: {', '.join(cmp.robots) or 'none'}. "
                 f"Controllers: {', '.join(cmp.controllers) or 'none'}.")
    lines.append("")
    lines += plant_markdown(cmp)
    lines += settings_markdown(cmp)
    lines.append("## Results")
    lines.append("")
    lines.append(
        "Position errors are |p - p_ref| per control step in mm (norm = Euclidean norm of the "
        "per-axis errors), orientation error is |log(R R_ref^T)| in degrees, limit violations "
        "are position + velocity + acceleration counts. Every figure of this report is the "
        "runs' summary.json's (the library's statistics of the per-step values: quantiles by "
        "linear interpolation, whiskers by the 1.5 IQR rule); log.csv is read only to draw."
    )
    if physics_plant(cmp):
        lines[-1] += (
            " From summary.json, over every 1 kHz servo tick: max torque / limit is the largest "
            "applied |tau_j| / effort limit_j over the joints with a limit (\"unbounded\": no "
            "joint has one), saturated steps counts the control periods in which some joint's "
            "torque was clamped at its limit, plant diverged says whether the physics went "
            "non-finite (the run ended there)."
        )
    lines.append("")
    lines.append(results_table(cmp, stats))
    lines.append("")
    problems = []
    for (robot, ctrl), run in cmp.runs.items():
        for p in run.problems:
            problems.append(f"- {robot}/{ctrl}: {p}")
        st = stats.get((robot, ctrl))
        if st and st.completed is False:
            problems.append(f"- {robot}/{ctrl}: the run did not complete the task "
                            f"(statistics cover the {fmt(st.steps)} steps that ran)")
        if run.summary is None and not run.failed:
            problems.append(f"- {robot}/{ctrl}: no summary.json, so no figures in the tables")
        if st and st.plant_diverged:
            problems.append(f"- {robot}/{ctrl}: the plant diverged (the physics went non-finite; "
                            "the run ended there)")
    for robot in cmp.robots:
        for ctrl in cmp.controllers:
            if (robot, ctrl) not in cmp.runs:
                problems.append(f"- {robot}/{ctrl}: no run recorded")
    if problems or cmp.notes:
        lines += ["### Missing or incomplete runs", ""] + [f"- {n}" for n in cmp.notes] + problems
        lines.append("")
    mism = [f"- {r}/{c}: {m}" for (r, c), st in stats.items() for m in st.mismatches]
    lines += ["### Consistency of summary.json and log.csv", ""]
    if mism:
        lines.append("These log.csv files do not have one row per step of their summary.json "
                     "(the tables are summary.json's; the figures draw the log):")
        lines.append("")
        lines += mism
    else:
        lines.append("Every log.csv has one row per step of its summary.json.")
    lines.append("")

    if ORACLE in cmp.controllers:
        lines += ["## Gap to the oracle", "", oracle_markdown(oracle_gap(cmp, stats)), ""]

    lines += ["## Paper claims (position, per robot and axis)", ""]
    if REFERENCE_CONTROLLER in cmp.controllers and len(set(cmp.controllers) - {ORACLE}) > 1:
        lines.append(claims_markdown(claims(cmp, stats)))
        lines += ["", "Per-controller box statistics behind these cells:", ""]
        lines.append(detail_markdown(cmp, stats))
    else:
        lines.append(f"Not checked: needs {REFERENCE_CONTROLLER} and at least one other controller.")
    lines.append("")

    lines += ["## Figures", ""]
    if figures is None or not with_figures:
        lines += [f"No figures: {n}." for n in fig_notes]
    else:
        for title, fn in figures:
            lines += [f"### {title}", "", f"![{title}]({fn})", ""]
        if fig_notes:
            lines += [f"- {n}" for n in fig_notes]
    lines.append("")
    out = cmp.root / "report.md"
    _atomic_write_text(out, "\n".join(lines))
    # The same text as a web page, with links to the 3-D replays (report_html.py).
    if str(Path(__file__).resolve().parent) not in sys.path:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
    from report_html import write_report_html

    single = len(cmp.runs) == 1 and next(iter(cmp.runs.values())).path == cmp.root
    write_report_html(cmp.root, "\n".join(lines), lines[0].lstrip("# "), cmp.robots, single)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", type=Path, help="compare (or single run) output directory")
    ap.add_argument("--table", action="store_true", help="print only the markdown table")
    ap.add_argument("--no-figures", action="store_true", help="write report.md without figures")
    args = ap.parse_args(argv)
    if not args.dir.is_dir():
        print(f"report.py: {args.dir} is not a directory", file=sys.stderr)
        return 2
    try:
        cmp = load(args.dir)
    except (OSError, ValueError) as e:
        print(f"report.py: cannot read {args.dir}/summary.json: {e}", file=sys.stderr)
        return 2
    if args.table:
        print(results_table(cmp, compute_stats(cmp)))
        return 0
    out = write_report(cmp, with_figures=not args.no_figures)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
