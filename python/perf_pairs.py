#!/usr/bin/env python3
"""Two builds of libhmpc timed in turn by `hmpc bench`, for a comparison that
holds on a machine whose speed drifts (docs/performance.md, "Before and
after").

Usage: perf_pairs.py --build NAME=LIBDIR [--build NAME=LIBDIR ...] --runs N
                     --out FILE.json [--hmpc BIN] -- [hmpc bench arguments]

Each round runs `BIN bench ARGS --json` once per build, in the order given,
with LD_LIBRARY_PATH=LIBDIR (the same CLI binary, each build's library), so
the builds see the same drift. FILE.json keeps every run's per-controller
median, p99, p99.9 and max (us) and stage medians, and the command; the
table in docs/performance.md is generated from it (make results-doc).
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from datetime import datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main(argv):
    if "--" in argv:
        i = argv.index("--")
        argv, bench_args = argv[:i], argv[i + 1:]
    else:
        bench_args = []
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", action="append", required=True, metavar="NAME=LIBDIR")
    ap.add_argument("--runs", type=int, default=8)
    ap.add_argument("--out", required=True)
    ap.add_argument("--hmpc", default=str(ROOT / "build" / "apps" / "hmpc"))
    a = ap.parse_args(argv)
    if a.runs < 1 or a.runs > 100:
        ap.error("--runs must be in 1..100")
    builds = []
    for b in a.build:
        name, sep, lib = b.partition("=")
        if not sep or not name or not Path(lib).is_dir():
            ap.error(f"--build {b!r}: expected NAME=LIBDIR with an existing LIBDIR")
        if name in [n for n, _ in builds]:
            ap.error(f"--build {name!r} given twice")
        builds.append((name, str(Path(lib).resolve())))
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.runs):
            for name, lib in builds:
                out = Path(tmp) / f"{name}_{r}.json"
                env = dict(os.environ, LD_LIBRARY_PATH=lib)
                cmd = [a.hmpc, "bench", *bench_args, "--json", str(out)]
                p = subprocess.run(cmd, env=env, capture_output=True, text=True)
                if p.returncode != 0:
                    sys.stderr.write(p.stdout + p.stderr)
                    raise SystemExit(f"perf_pairs: {' '.join(cmd)} failed ({p.returncode})")
                j = json.loads(out.read_text())
                runs.append({"build": name, "round": r, "results": j["results"],
                             "stage_median_us": j["stage_median_us"]})
                h, m = j["results"]["hmpc"]["median_us"], j["results"]["mpc"]["median_us"]
                print(f"round {r + 1}/{a.runs} {name}: hmpc {h:.1f} us, mpc {m:.1f} us", flush=True)
    doc = {"command": " ".join(["python/perf_pairs.py"] + [f"--build {n}=LIBDIR" for n, _ in builds]
                               + [f"--runs {a.runs}", "--out", Path(a.out).name, "--"] + bench_args),
           "builds": [n for n, _ in builds], "machine": platform.processor() or platform.machine(),
           "date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"), "runs": runs}
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    part = out.with_name(out.name + ".part")  # complete or absent
    part.write_text(json.dumps(doc, indent=1) + "\n")
    part.replace(out)
    print(f"perf_pairs: wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
