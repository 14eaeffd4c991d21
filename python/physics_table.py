#!/usr/bin/env python3
"""Markdown tables of a physics evaluation (scripts/physics_matrix.sh).

Usage:
    physics_table.py DIR    DIR/<condition>/summary.json, one `hmpc compare`
                            directory per condition; prints markdown to stdout

For each condition: per robot and controller the position and orientation
error (median and max over the steps, of the true state against the
reference), the joint-limit violations counted on the true state (position +
velocity + acceleration), the largest |tau|/limit and the steps with a
clamped torque; then whether the paper's claim (hmpc has the lowest median
position error on every robot) holds, as measured. Every figure is read from
the runs' summary.json files.

Dependencies: stdlib only.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

CONDITIONS = ("nominal", "delay", "noise", "model_error", "payload")
M_TO_MM = 1000.0
RAD_TO_DEG = 180.0 / math.pi


def _load(cond_dir: Path) -> dict:
    with open(cond_dir / "summary.json", encoding="utf-8") as f:
        return json.load(f)


def _disturbance_text(summary: dict) -> str:
    d = summary.get("disturbances", {})
    parts = []
    if d.get("delay"):
        parts.append("one-period delay")
    if d.get("noise_q_rad") or d.get("noise_v_rad_s"):
        parts.append(f"noise {d['noise_q_rad']:g} rad / {d['noise_v_rad_s']:g} rad/s")
    if d.get("model_error"):
        parts.append(f"model error {100 * d['model_error']:g} %")
    if d.get("payload_kg"):
        parts.append(f"payload {d['payload_kg']:g} kg")
    text = ", ".join(parts) if parts else "none"
    if parts and not d.get("controller_informed", True):
        text += " (controller not told)"
    return text


def condition_table(name: str, top: dict) -> list[str]:
    runs = top["runs"]
    first = runs[0]["summary"] if runs else {}
    lines = [
        f"### {name}",
        "",
        f"Plant `{top.get('plant', first.get('plant', '?'))}`, task `{top['task']}`, "
        f"disturbances: {_disturbance_text(first)}.",
        "",
        "| robot | controller | completed | pos median mm | pos max mm | ori median deg "
        "| ori max deg | violations | max tau/limit | saturated steps |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for run in runs:
        s = run["summary"]
        v = s["joint_limit_violations"]
        viol = v["position"] + v["velocity"] + v["acceleration"]
        t = s.get("torque", {})
        lines.append(
            f"| {run['robot']} | {run['controller']} | {'yes' if s['completed'] else 'no'} "
            f"| {M_TO_MM * s['position_error_m']['norm']['median']:.4f} "
            f"| {M_TO_MM * s['position_error_m']['norm']['max']:.3f} "
            f"| {RAD_TO_DEG * s['orientation_error_rad']['norm']['median']:.2f} "
            f"| {RAD_TO_DEG * s['orientation_error_rad']['norm']['max']:.2f} "
            f"| {viol} | {t.get('max_ratio', 0.0):.3f} | {t.get('saturated_steps', 0)} |"
        )
    lines.append("")
    lines.append(claim_line(runs))
    lines.append("")
    return lines


def claim_line(runs: list[dict]) -> str:
    """Whether hmpc has the lowest median position error on every robot."""
    by_robot: dict[str, dict[str, float]] = {}
    for run in runs:
        by_robot.setdefault(run["robot"], {})[run["controller"]] = run["summary"][
            "position_error_m"
        ]["norm"]["median"]
    lost = []
    for robot, errs in by_robot.items():
        if "hmpc" not in errs:
            continue
        best = min(errs, key=errs.get)
        if best != "hmpc":
            lost.append(
                f"{robot} ({best} {M_TO_MM * errs[best]:.4f} mm against hmpc "
                f"{M_TO_MM * errs['hmpc']:.4f} mm)"
            )
    if not lost:
        return (
            f"Paper's claim (lowest median position error): **holds** on all "
            f"{len(by_robot)} robots."
        )
    return (
        f"Paper's claim (lowest median position error): **does not hold** on "
        f"{len(lost)} of {len(by_robot)} robots: " + "; ".join(lost) + "."
    )


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    root = Path(argv[1])
    out: list[str] = []
    found = 0
    for cond in CONDITIONS:
        d = root / cond
        if not (d / "summary.json").is_file():
            continue
        found += 1
        out += condition_table(cond, _load(d))
    if found == 0:
        print(f"physics_table.py: no <condition>/summary.json under {root}", file=sys.stderr)
        return 1
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
