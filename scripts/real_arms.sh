#!/usr/bin/env bash
# The real arms of example-robot-data (robots/ur3 ... kinova_j2s6s200, beside
# ur5 and panda) x {spiral, square} x {hmpc, mpc, hqp}, default settings
# (--tuned none), kinematic plant; once as shipped (with the oracle beside
# them: docs/oracle.md) and once with the joint-limit margin off
# (limit_margin_fraction: 0, the default before the look-ahead margin), into
# OUT (default results/real_arms): OUT/TASK[_off]/summary.json per compare,
# and OUT/table.md (python/real_arms_table.py).
set -euo pipefail
cd "$(dirname "$0")/.."
HMPC=${HMPC:-build/apps/hmpc}
OUT=${OUT:-results/real_arms}
ARMS=(ur3 ur5 ur10 panda so100 tiago_arm baxter_left kinova_j2s6s200)
robots=()
for a in "${ARMS[@]}"; do robots+=("robots/$a.yaml"); done
mkdir -p "$OUT"
printf 'limit_margin_fraction: 0\n' > "$OUT/off.yaml"
for task in spiral square; do
  "$HMPC" compare --robots "${robots[@]}" --task "tasks/$task.yaml" --tuned none --no-report \
    --controllers hmpc mpc hqp oracle --out "$OUT/$task"
  "$HMPC" compare --robots "${robots[@]}" --task "tasks/$task.yaml" --tuned none --no-report \
    --settings "$OUT/off.yaml" --out "$OUT/${task}_off"
done
.venv/bin/python python/real_arms_table.py "$OUT" > "$OUT/table.md"
cat "$OUT/table.md"
