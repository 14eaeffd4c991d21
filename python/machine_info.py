"""The machine a measurement ran on, for the conditions of the tables that
docs/results.md generates (python/results_doc.py): CPU model, cores,
operating system, the load average when it started, hmpc's commit.

Usage: machine_info.py OUT.json   (make demo writes results/machine.json)
"""
from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def git_commit(where=ROOT):
    """The checked-out commit (12 digits), '+dirty' when tracked files differ; None outside git."""
    try:
        p = subprocess.run(["git", "-C", str(where), "rev-parse", "--short=12", "HEAD"],
                           capture_output=True, text=True, timeout=10)
        if p.returncode != 0:
            return None
        d = subprocess.run(["git", "-C", str(where), "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True, timeout=10)
        return p.stdout.strip() + ("+dirty" if d.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return None


def machine():
    cpu = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        load = None
    return {"cpu": cpu or platform.processor() or "unknown", "cores": os.cpu_count(),
            "os": f"{platform.system()} {platform.release()}", "load_average_at_start": load,
            "hmpc_commit": git_commit()}


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: machine_info.py OUT.json")
    Path(sys.argv[1]).parent.mkdir(parents=True, exist_ok=True)
    Path(sys.argv[1]).write_text(json.dumps(machine(), indent=1, sort_keys=True) + "\n")
