"""Run directories for the replay tests, made by the CLI under test.

HMPC_CLI names the hmpc binary (CTest sets it; default build/apps/hmpc).
Everything goes into one temporary folder per test module; KEEP_VIEW_TMP=1
keeps it (its path is printed).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CLI = os.environ.get("HMPC_CLI", str(ROOT / "build" / "apps" / "hmpc"))
PYTHON = str(ROOT / ".venv" / "bin" / "python")
# D's spiral shortened for test speed: the same path in 8 s (the arm lags it,
# which changes nothing the tests look at).
SHORT_SECONDS = 8


def cli(*args, check=True, env=None) -> subprocess.CompletedProcess:
    p = subprocess.run([CLI, *map(str, args)], cwd=ROOT, capture_output=True, text=True,
                       env={**os.environ, **(env or {})}, timeout=600)
    if check and p.returncode != 0:
        raise AssertionError(f"hmpc {' '.join(map(str, args))}: exit {p.returncode}\n"
                             f"{p.stdout}\n{p.stderr}")
    return p


class TempDir:
    def __init__(self, tag: str):
        self.path = Path(tempfile.mkdtemp(prefix=f"hmpc_{tag}_"))

    def cleanup(self):
        if os.environ.get("KEEP_VIEW_TMP"):
            print(f"kept {self.path}", file=sys.stderr)
        else:
            shutil.rmtree(self.path, ignore_errors=True)


def short_spiral(tmp: Path) -> Path:
    task = tmp / "spiral_short.yaml"
    text = (ROOT / "tasks" / "spiral.yaml").read_text()
    assert "duration: 30" in text
    task.write_text(text.replace("duration: 30", f"duration: {SHORT_SECONDS}"))
    return task


def run(tmp: Path, name: str, robot: str, task: Path | str, *extra) -> Path:
    out = tmp / name
    cli("run", "--robot", robot, "--task", task, "--out", out, *extra)
    return out


def read_meta(page: Path) -> dict:
    """The page's #hmpc-meta JSON."""
    import json
    import re

    text = page.read_text(encoding="utf-8")
    m = re.search(r'<script id="hmpc-meta" type="application/json">(.*?)</script>', text, re.S)
    assert m, f"{page} has no #hmpc-meta"
    return json.loads(m.group(1).replace("<\\/", "</").replace("<\\!--", "<!--"))
