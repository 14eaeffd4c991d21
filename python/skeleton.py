"""Skeleton pictures of robots at their home configuration.

Usage: python/skeleton.py DIR
Reads every DIR/<robot>.json written by `hmpc robots --out DIR` (the world
positions of the base, each joint frame and the end effector at home) and
writes DIR/<robot>.png: the chain as a 3-D polyline, joints as dots, the end
effector marked, equal axes.
"""
import json
import os
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def draw(info, png):
    pts = info["chain_points"]
    xs, ys, zs = zip(*pts)
    fig = plt.figure(figsize=(4.5, 4.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(xs, ys, zs, "-", color="0.3", lw=3)
    ax.scatter(xs[1:-1], ys[1:-1], zs[1:-1], s=40, color="tab:blue", label="joints", depthshade=False)
    ax.scatter([xs[0]], [ys[0]], [zs[0]], s=60, marker="s", color="k", label="base")
    ax.scatter([xs[-1]], [ys[-1]], [zs[-1]], s=70, marker="*", color="tab:red", label="end effector")
    span = max(max(v) - min(v) for v in (xs, ys, zs)) / 2 or 0.5
    mids = [(max(v) + min(v)) / 2 for v in (xs, ys, zs)]
    ax.set_xlim(mids[0] - span, mids[0] + span)
    ax.set_ylim(mids[1] - span, mids[1] + span)
    ax.set_zlim(mids[2] - span, mids[2] + span)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(f"{info['robot']} ({info['dof']} DoF) at home")
    ax.legend(loc="upper left", fontsize=7)
    fig.tight_layout()
    # A temporary file renamed into place: never half a picture.
    tmp = png.with_name(f".{png.name}.tmp.{os.getpid()}")
    try:
        fig.savefig(tmp, format="png", dpi=110)
        os.replace(tmp, png)
    finally:
        tmp.unlink(missing_ok=True)
    plt.close(fig)


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = pathlib.Path(argv[1])
    files = sorted(out.glob("*.json"))
    if not files:
        print(f"skeleton.py: no robot JSON in {out}", file=sys.stderr)
        return 2
    for f in files:
        draw(json.loads(f.read_text()), f.with_suffix(".png"))
        print(f"wrote {f.with_suffix('.png')}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
