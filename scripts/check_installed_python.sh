#!/usr/bin/env bash
# The Python package as `make python` installed it into .venv: imported from
# outside the source tree (no PYTHONPATH), it is the installed one, finds its
# shipped data, and runs one closed loop. Run by .ci/run after `make python`.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
env -u PYTHONPATH "$root/.venv/bin/python" - <<'PY'
import pathlib, sys
import hmpc
here = pathlib.Path(hmpc.__file__).resolve()
assert "site-packages" in here.parts, f"hmpc imported from {here}, not the installed package"
robot = hmpc.RobotModel.from_file(hmpc.shipped_path("robots/D.yaml"))
task = hmpc.load_task(hmpc.shipped_path("tasks/spiral.yaml"))
run = hmpc.run_closed_loop(robot, task)
median = run.summary.position_error_m.norm.median
assert run.summary.completed and median < 1e-3, run.summary_json()
print(f"installed hmpc at {here.parent}: D spiral median position error {median * 1e6:.1f} um")
PY
