#!/usr/bin/env bash
# The oracle bar on seed 1 (docs/results.md at commit 389aa1e, "The defaults with the
# planner"): `hmpc sweep --count 200 --seed 1 --oracle` with the default
# settings loses no arm that the oracle completes, exceeds no joint limit
# and falls back nowhere. Run by CI (a whole sweep takes minutes, so it is
# not part of make test). Usage: scripts/check_oracle_bar.sh; HMPC=path
# overrides the binary.
set -euo pipefail
cd "$(dirname "$0")/.."
hmpc=${HMPC:-build/apps/hmpc}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$hmpc" sweep --count 200 --seed 1 --oracle --out "$out/sweep" > "$out/sweep.log"
.venv/bin/python - "$out/sweep/summary.json" <<'PY'
import json
import sys

j = json.load(open(sys.argv[1]))
classes = j["classes"]
lost = [a["index"] for a in j["arms"] if a["class"] == "lost"]
print(f"oracle bar, seed 1: {classes}, violations {j['joint_limit_violations']}, "
      f"fallbacks {j['fallbacks']}")
bad = []
if j["count"] != 200 or len(j["arms"]) != 200:
    bad.append(f"{len(j['arms'])} arms instead of 200")
if lost:
    bad.append(f"lost arms (the oracle completes them): {lost}")
if j["joint_limit_violations"] != 0:
    bad.append("joint-limit violations")
if j["fallbacks"] != 0:
    bad.append("fallbacks")
if sum(classes.values()) != 200:
    bad.append("classes do not add up to 200")
if bad:
    sys.exit("oracle bar not met: " + "; ".join(bad))
PY
