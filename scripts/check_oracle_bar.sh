#!/usr/bin/env bash
# The oracle bar: `hmpc sweep --count N --seed S --oracle` with the default
# settings loses no arm that the oracle completes, exceeds no joint limit
# and falls back nowhere. Seed 1's 200 arms (whose first ten are in the
# benchmark's training split, docs/benchmark.md), seed 3's first 100,
# which no tuning has looked at and no default was chosen on, except that
# planner_margin_weight 0.01 was ruled out because it lost seed-3 arm 46
# (docs/formulation.md, "Planner"), and seed 101's first 100, the
# benchmark's held-out random arms, which nothing has looked at. Run by CI
# (a sweep takes minutes, so it is not part of make test).
# Usage: scripts/check_oracle_bar.sh [SEED:COUNT ...] (default 1:200 3:100 101:100);
# HMPC=path overrides the binary.
set -euo pipefail
cd "$(dirname "$0")/.."
hmpc=${HMPC:-build/apps/hmpc}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(1:200 3:100 101:100)
for c in "${cases[@]}"; do
  seed=${c%%:*} count=${c#*:}
  "$hmpc" sweep --count "$count" --seed "$seed" --oracle --out "$out/sweep_$seed" > "$out/sweep_$seed.log"
  .venv/bin/python - "$out/sweep_$seed/summary.json" "$seed" "$count" <<'PY'
import json
import sys

j = json.load(open(sys.argv[1]))
seed, count = int(sys.argv[2]), int(sys.argv[3])
classes = j["classes"]
lost = [a["index"] for a in j["arms"] if a["class"] == "lost"]
print(f"oracle bar, seed {seed}, {count} arms: {classes}, "
      f"violations {j['joint_limit_violations']}, fallbacks {j['fallbacks']}")
bad = []
if j["count"] != count or len(j["arms"]) != count:
    bad.append(f"{len(j['arms'])} arms instead of {count}")
if lost:
    bad.append(f"lost arms (the oracle completes them): {lost}")
if j["joint_limit_violations"] != 0:
    bad.append("joint-limit violations")
if j["fallbacks"] != 0:
    bad.append("fallbacks")
if sum(classes.values()) != count:
    bad.append(f"classes do not add up to {count}")
if bad:
    sys.exit(f"oracle bar not met on seed {seed}: " + "; ".join(bad))
PY
done
