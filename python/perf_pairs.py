#!/usr/bin/env python3
"""Two builds of libhmpc timed in turn by `hmpc bench`, for a comparison that
holds on a machine whose speed drifts (docs/performance.md, "Before and
after").

Usage: perf_pairs.py --build NAME=LIBDIR [--build NAME=LIBDIR ...] --runs N
                     --out FILE.json [--hmpc BIN] -- [hmpc bench arguments]

Each round runs `BIN bench ARGS --json` once per build, in the order given,
with LD_LIBRARY_PATH=LIBDIR (the same CLI binary, each build's library), so
the builds see the same drift. FILE.json keeps every run's per-controller
median, p99, p99.9 and max (us) and stage medians, the command, and the
machine (CPU, cores, load average at the start and at the end); the table
in docs/performance.md is generated from it (make results-doc). A LIBDIR
must hold the libhmpc the binary loads, and the binary must load it from
there (checked with readelf and ldd).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from datetime import datetime, timezone
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import machine_info  # noqa: E402

NAME = re.compile(r"^[A-Za-z0-9._-]+$")


def libhmpc_soname(binary):
    """The libhmpc soname BINARY needs (readelf -d), or None."""
    try:
        p = subprocess.run(["readelf", "-d", binary], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    m = re.search(r"Shared library: \[(libhmpc\.so[^\]]*)\]", p.stdout)
    return m.group(1) if m else None


def loaded_from(binary, env):
    """The folder BINARY's libhmpc resolves to under ENV (ldd), or None."""
    try:
        p = subprocess.run(["ldd", binary], env=env, capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    m = re.search(r"libhmpc\.so\S* => (\S+)", p.stdout)
    return str(Path(m.group(1)).resolve().parent) if m else None


def with_lib(lib):
    """The environment with LIB first on LD_LIBRARY_PATH."""
    old = os.environ.get("LD_LIBRARY_PATH", "")
    return dict(os.environ, LD_LIBRARY_PATH=lib + (os.pathsep + old if old else ""))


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
    if not (Path(a.hmpc).is_file() and os.access(a.hmpc, os.X_OK)):
        ap.error(f"--hmpc {a.hmpc!r}: not an executable file")
    soname = libhmpc_soname(a.hmpc)
    builds = []
    for b in a.build:
        name, sep, lib = b.partition("=")
        if not sep or not NAME.match(name) or not Path(lib).is_dir():
            ap.error(f"--build {b!r}: expected NAME=LIBDIR, NAME of letters, digits, '.', '_', '-', "
                     "and an existing LIBDIR")
        if name in [n for n, _ in builds]:
            ap.error(f"--build {name!r} given twice")
        lib = str(Path(lib).resolve())
        # A LIBDIR without the library would fall back to the binary's own
        # RUNPATH, and two "builds" would time one library.
        if soname is not None:
            if not (Path(lib) / soname).exists():
                ap.error(f"--build {b!r}: {lib} has no {soname}, which {a.hmpc} loads")
            got = loaded_from(a.hmpc, with_lib(lib))
            if got is not None and got != lib:
                ap.error(f"--build {b!r}: {a.hmpc} loads {soname} from {got}, not from {lib}")
        builds.append((name, lib))
    machine_start = machine_info.machine()
    try:
        flags = next(ln for ln in Path("/proc/cpuinfo").read_text().splitlines()
                     if ln.startswith("flags")).split()
        machine_start["avx2_fma"] = "avx2" in flags and "fma" in flags
    except (OSError, StopIteration):
        machine_start["avx2_fma"] = None
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.runs):
            for name, lib in builds:
                out = Path(tmp) / f"{name}_{r}.json"
                cmd = [a.hmpc, "bench", *bench_args, "--json", str(out)]
                try:
                    p = subprocess.run(cmd, env=with_lib(lib), capture_output=True, text=True)
                    if p.returncode != 0:
                        sys.stderr.write(p.stdout + p.stderr)
                        raise SystemExit(f"perf_pairs: {' '.join(cmd)} failed ({p.returncode})")
                    j = json.loads(out.read_text())
                    h, m = j["results"]["hmpc"]["median_us"], j["results"]["mpc"]["median_us"]
                    runs.append({"build": name, "round": r, "results": j["results"],
                                 "stage_median_us": j["stage_median_us"]})
                except (OSError, ValueError, KeyError, TypeError) as e:
                    raise SystemExit(f"perf_pairs: {' '.join(cmd)}: no usable --json output ({e})")
                print(f"round {r + 1}/{a.runs} {name}: hmpc {h:.1f} us, mpc {m:.1f} us", flush=True)
    doc = {"command": " ".join(["python/perf_pairs.py"] + [f"--build {n}=LIBDIR" for n, _ in builds]
                               + [f"--runs {a.runs}", "--out", Path(a.out).name, "--"] + bench_args),
           "builds": [n for n, _ in builds], "machine": machine_start,
           "load_average_end": list(os.getloadavg()),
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
