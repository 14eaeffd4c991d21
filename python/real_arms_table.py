"""The real-arm table of scripts/real_arms.sh: for each arm, task and
controller, whether the run completed, its median and max high-priority
position error and its position-limit violations, as shipped and with the
joint-limit margin off (limit_margin_fraction 0). When the shipped
run has the oracle (docs/oracle.md), its column is given once, followed by
whether hmpc meets the bar: a median within 2x the oracle's or under 0.1 mm.

Usage: real_arms_table.py OUT   (OUT/TASK and OUT/TASK_off hold the
summary.json of one `hmpc compare` each); prints Markdown.
"""
import json
import sys
from pathlib import Path


def runs(path):
    """{(robot, controller): summary} of one compare directory."""
    top = json.loads((path / "summary.json").read_text())
    return {(r["robot"], r["controller"]): r["summary"] for r in top["runs"]}


def cell(s):
    """'yes 0.012 / 0.345' (completed, median / max position error in mm), or 'no ...'."""
    if s is None:
        return "-"
    p = s["position_error_m"]["norm"]
    done = "yes" if s["completed"] else "**no**"
    v = s["joint_limit_violations"]["position"] + s["joint_limit_violations"]["velocity"]
    viol = "" if v == 0 else f", {v} violations"
    return f"{done} {1e3 * p['median']:.3f} / {1e3 * p['max']:.3f}{viol}"


def oracle_cell(s):
    """The oracle's 'yes 3e-06 / 0.00262' (medians in mm to 3 significant digits)."""
    if s is None:
        return "-"
    p = s["position_error_m"]["norm"]
    done = "yes" if s["completed"] else "**no**"
    return f"{done} {1e3 * p['median']:.3g} / {1e3 * p['max']:.3g}"


def meets(hmpc, oracle):
    """hmpc's median within 2x the oracle's or under 0.1 mm: 'yes' / '**no**' / '-'."""
    if hmpc is None or oracle is None:
        return "-"
    m = hmpc["position_error_m"]["norm"]["median"]
    o = oracle["position_error_m"]["norm"]["median"]
    return "yes" if (m <= 2 * o or m < 1e-4) else "**no**"


def table(out, task):
    shipped = runs(out / task)
    off = runs(out / f"{task}_off")
    keys = list(shipped) + list(off)  # every run of either, shipped order first
    robots = list(dict.fromkeys(r for r, _ in keys))
    controllers = [c for c in dict.fromkeys(c for _, c in keys) if c != "oracle"]
    oracle = any(c == "oracle" for _, c in keys)
    head = " | ".join(f"{c} | {c} (margin off)" for c in controllers)
    if oracle:
        head += " | oracle | hmpc meets"
    lines = [f"### {task}", "", "| arm | " + head + " |",
             "|---|" + "---|" * (2 * len(controllers) + (2 if oracle else 0))]
    for r in robots:
        cells = []
        for c in controllers:
            cells += [cell(shipped.get((r, c))), cell(off.get((r, c)))]
        if oracle:
            o = shipped.get((r, "oracle"))
            cells += [oracle_cell(o), meets(shipped.get((r, "hmpc")), o)]
        lines.append(f"| {r} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv):
    if len(argv) != 2:
        sys.stderr.write(__doc__)
        return 2
    out = Path(argv[1])
    print("Cells: completed, median / max high-priority position error (mm).\n")
    for task in ("spiral", "square"):
        print(table(out, task))
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
