"""Shared by the tests of hmpc design (tests/design): paths, a short task,
and a tiny search's arguments."""
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))
HMPC = os.environ.get("HMPC_CLI", str(ROOT / "build" / "apps" / "hmpc"))
PYTHON = str(ROOT / ".venv" / "bin" / "python")
CATALOGUE = str(ROOT / "catalogues" / "modules.yaml")

# A short, gentle spiral (2 s, a quarter of the shipped one's radius): runs
# and oracle plans of a few hundred steps, so a search of a dozen candidates
# takes seconds.
SHORT_TASK = """name: short_spiral
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
spiral: {radius: 0.02, pitch: 0.01, turns: 0.5, axis: [0, 0, 1], duration: 2}
"""


def short_task(folder):
    p = Path(folder) / "short_spiral.yaml"
    p.write_text(SHORT_TASK)
    return str(p)


def tiny_args(folder, budget=6, seeds=("1",), engine="local", extra=()):
    import design
    return design.parse_args(["--hmpc", HMPC, "--task", short_task(folder), "--speeds", "1,3",
                              "--modules", CATALOGUE, "--dof", "4..5", "--budget", str(budget),
                              "--seed", *seeds, "--out", str(Path(folder) / "out"),
                              "--engine", engine, "--workers", "2", "--population", "6", *extra])


def temp_dir(test):
    d = tempfile.mkdtemp(prefix="hmpc_design_test_")
    import shutil
    test.addCleanup(shutil.rmtree, d, True)
    return d
