"""Markdown table of `hmpc tune` results (docs/tuning.md): one row per
LABEL=TUNE_JSON[:start|:tuned] argument, the training and held-out sets side
by side. Per set: the geometric mean over cases of the median high-priority
position error (um) and of the median low-priority orientation error (deg),
the cases completed, and the cases with a limit violation.

    .venv/bin/python python/tune_table.py "hmpc default=results/tune/hmpc/tune.json:start" ...
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

FLOOR_M = 1e-9  # as TuneObjective::floor


def set_row(cases: list) -> list:
    if not cases:
        return ["-", "-", "-", "-"]
    n = len(cases)
    gh = math.exp(sum(math.log(max(c["high_median_m"], FLOOR_M)) for c in cases) / n)
    gl = math.exp(sum(math.log(max(c["low_median_rad"], FLOOR_M)) for c in cases) / n)
    done = sum(1 for c in cases if c["completed"])
    viol = sum(1 for c in cases if c["violations"] > 0)
    return [f"{gh * 1e6:.3g}", f"{math.degrees(gl):.3g}", f"{done}/{n}", str(viol)]


def table(rows: list[tuple[str, dict, str]]) -> str:
    head = ["settings", "training pos. [um]", "training ori. [deg]", "training completed",
            "training with violations", "held-out pos. [um]", "held-out ori. [deg]",
            "held-out completed", "held-out with violations"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for label, j, which in rows:
        train = j.get("training", {}).get(f"{which}_cases", [])
        hold = j.get("holdout", {}).get(f"{which}_cases", [])
        out.append("| " + " | ".join([label] + set_row(train) + set_row(hold)) + " |")
    return "\n".join(out)


def parse(arg: str) -> tuple[str, dict, str]:
    label, _, rest = arg.partition("=")
    which = "tuned"
    if rest.endswith(":start") or rest.endswith(":tuned"):
        rest, which = rest.rsplit(":", 1)
    return label, json.loads(Path(rest).read_text()), which


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or any("=" not in a for a in argv):
        print(__doc__, file=sys.stderr)
        return 2
    print(table([parse(a) for a in argv]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
