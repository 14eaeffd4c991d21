#!/usr/bin/env bash
# A physics evaluation: robots A-E x {hmpc, mpc, hqp} on
# the shipped spiral, on the MuJoCo plant, under five conditions (nominal,
# one-period delay, noise 1e-4 rad / 1e-3 rad/s, model error 20 %, payload
# 1 kg), then the table. Usage: scripts/physics_matrix.sh [OUT] (default
# results/physics); HMPC=path/to/hmpc overrides the binary; TUNED=DIR runs
# every controller with its tuned settings from DIR (hmpc compare --tuned;
# default none: the untuned defaults those tables were measured with).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/physics}
hmpc=${HMPC:-build/apps/hmpc}
tuned=${TUNED:-none}
declare -A flags=(
  [nominal]=""
  [delay]="--delay"
  [noise]="--noise-q 1e-4 --noise-v 1e-3"
  [model_error]="--model-error 0.2"
  [payload]="--payload 1"
)
for c in nominal delay noise model_error payload; do
  # shellcheck disable=SC2086  # the flags are words
  "$hmpc" compare --plant mujoco --tuned "$tuned" ${flags[$c]} --no-report --out "$out/$c"
done
.venv/bin/python python/physics_table.py "$out" > "$out/table.md"
echo "table: $out/table.md"
