#!/usr/bin/env python3
"""The replay page(s) of a run or compare directory (`hmpc view`, docs/viewer.md).

Usage:
    view.py DIR --robots MANIFEST.json [--robot NAME] [--out FILE.html]

DIR is a run directory (hmpc run --out) or a compare directory (hmpc compare
--out). MANIFEST.json describes the robots as hmpc loaded them (written by
apps/cmd_view.cpp: {"package_roots": [...], "robots": [...]}, see
hmpc/viewer.py). Without --out, a run directory gets DIR/view.html and a
compare directory DIR/view_<robot>.html for each robot (or only --robot's).

Exit status: 0 written; 2 a run directory or robot that cannot be replayed,
with one line on stderr naming the file (for each robot of a compare
directory that has one: the other robots' pages are written); 1 anything
else.

The viewer module is loaded from hmpc/viewer.py beside this script without
importing the hmpc package, which needs the compiled extension.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path


def _viewer():
    here = Path(__file__).resolve().parent
    if "hmpc" not in sys.modules:
        # hmpc/viewer.py imports its page module as `from . import ...`: a
        # namespace-like parent package without the package's __init__.
        spec = importlib.util.spec_from_loader("hmpc", loader=None, is_package=True)
        pkg = importlib.util.module_from_spec(spec)
        pkg.__path__ = [str(here / "hmpc")]
        sys.modules["hmpc"] = pkg
    spec = importlib.util.spec_from_file_location("hmpc.viewer", here / "hmpc" / "viewer.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["hmpc.viewer"] = mod
    spec.loader.exec_module(mod)
    return mod


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", type=Path)
    ap.add_argument("--robots", type=Path, required=True, help="robot manifest (JSON)")
    ap.add_argument("--robot", help="the robot of a compare directory to show")
    ap.add_argument("--out", type=Path, help="the HTML file to write")
    args = ap.parse_args(argv)
    viewer = _viewer()
    errors = []
    try:
        manifest = viewer.read_manifest(args.robots)
        robots, roots = manifest["robots"], manifest.get("package_roots", [])
        if (args.robot is None and args.out is None and args.dir.is_dir()
                and len(viewer.compare_robots(args.dir)) > 1):
            written, errors = viewer.write_views(args.dir, robots, package_roots=roots)
        else:
            written = viewer.write_view(args.dir, robots, out=args.out, robot=args.robot,
                                        package_roots=roots)
    except viewer.ViewError as e:
        written, errors = [], [e]
    except Exception as e:  # a bug, not the input: exit 1 with what it was
        print(f"hmpc view: internal error: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    for path, meta in written:
        for w in meta["warnings"] + meta["notes"]:
            print(f"hmpc view: {meta['robot']}: {w}", file=sys.stderr)
        print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB)")
    for e in errors:
        print(f"hmpc view: error: {e}", file=sys.stderr)
    return 2 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
