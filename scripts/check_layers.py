#!/usr/bin/env python3
"""The layers of hmpc and their include graph: no include from a lower layer
to a higher one, and no include cycle between files.

Usage: scripts/check_layers.py [--graph]   (exit 1 on a violation)

A file's layer is its directory under include/hmpc/ or src/ (common.hpp and
the files at the top of include/hmpc/ are `common`). LAYERS lists them from
the bottom up; a file may include its own layer's files and the public
headers (include/hmpc/) of the layers below it; a private header (src/) only
from its own layer. `--root DIR` checks another tree of the same shape.
"""
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if "--root" in sys.argv:
    ROOT = Path(sys.argv[sys.argv.index("--root") + 1]).resolve()
LAYERS = ["common", "math", "robot", "task", "qp", "planning", "control", "sim", "eval", "io"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def layer_of(rel: str) -> str:
    parts = rel.split("/")
    return parts[0] if len(parts) > 1 and parts[0] in LAYERS else "common"


def files():
    """{node: (layer, path)}: node is 'hmpc/<rel>' for public headers, 'src/<rel>' otherwise."""
    out = {}
    for p in sorted((ROOT / "include/hmpc").rglob("*.hpp")):
        rel = p.relative_to(ROOT / "include/hmpc").as_posix()
        out["hmpc/" + rel] = (layer_of(rel), p)
    for p in sorted((ROOT / "src").rglob("*.[ch]pp")):
        rel = p.relative_to(ROOT / "src").as_posix()
        out["src/" + rel] = (layer_of(rel), p)
    return out


def resolve(inc: str, nodes) -> str | None:
    """The node an include names: "hmpc/x.hpp" (public) or "layer/x.hpp" (src/)."""
    if inc in nodes:
        return inc
    if "src/" + inc in nodes:
        return "src/" + inc
    return None  # third-party or generated


def main() -> int:
    nodes = files()
    edges = {n: [] for n in nodes}
    bad = []
    for n, (layer, path) in nodes.items():
        text = path.read_text(errors="replace")
        for m in INCLUDE.finditer(text):
            t = resolve(m.group(1), nodes)
            if t is None or t == n:
                continue
            edges[n].append(t)
            tl = nodes[t][0]
            line = text.count("\n", 0, m.start()) + 1
            where = f"{path.relative_to(ROOT)}:{line}"
            if LAYERS.index(tl) > LAYERS.index(layer):
                bad.append(f"{where}: {layer} includes {tl} ({m.group(1)})")
            elif t.startswith("src/") and tl != layer:
                bad.append(f"{where}: {layer} includes {tl}'s private header ({m.group(1)})")
    # Cycles: depth-first search, reporting each back edge's cycle once.
    state, stack, cycles = {}, [], set()

    def visit(n):
        state[n] = 1
        stack.append(n)
        for t in edges[n]:
            if state.get(t) == 1:
                cyc = stack[stack.index(t):] + [t]
                cycles.add(" -> ".join(cyc))
            elif t not in state:
                visit(t)
        stack.pop()
        state[n] = 2

    sys.setrecursionlimit(10000)
    for n in nodes:
        if n not in state:
            visit(n)
    bad += [f"include cycle: {c}" for c in sorted(cycles)]
    if "--graph" in sys.argv:
        pairs = sorted({(nodes[a][0], nodes[b][0]) for a in edges for b in edges[a]
                        if nodes[a][0] != nodes[b][0]})
        for a, b in pairs:
            print(f"{a} -> {b}")
    for b in bad:
        print(b)
    print(f"check_layers: {len(nodes)} files, {sum(map(len, edges.values()))} includes, "
          f"{len(bad)} violations ({' < '.join(LAYERS)})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
