"""The statistics of `hmpc benchmark` (docs/benchmark.md, "Statistics"):
the speed ladder and the bisection of the edge speed on it, the seeded
bootstrap interval of a median, who is ahead when two intervals do not
overlap, and the Pareto front of two errors. Pure functions of their
arguments (numpy only), so that tests can check each against a known
answer (tests/benchmark/test_benchmark_stats.py)."""
from __future__ import annotations

import math
import zlib

import numpy as np

# The speed ladder: speed(k) = 2^(k/2), k in [LADDER_MIN, LADDER_MAX]
# (0.5 ... 16 times the task file's speed). One step is a factor sqrt(2).
LADDER_MIN, LADDER_MAX = -2, 8
LADDER_RATIO = math.sqrt(2.0)

# The bootstrap: percentile interval of the median over this many seeded
# resamples of the seeds' values.
BOOTSTRAP_RESAMPLES = 4000
CONFIDENCE = 0.95


def ladder_speed(k):
    """The ladder's speed at step k: 2^(k/2), exact for even k."""
    return 2.0 ** (k // 2) * (1.0 if k % 2 == 0 else LADDER_RATIO)


def ladder_steps(k_min=LADDER_MIN, k_max=LADDER_MAX):
    return list(range(k_min, k_max + 1))


def find_edge(completes, steps, start=None):
    """The largest ladder step k of `steps` (ascending) at which
    `completes(k)` is true, assuming it is monotone: true up to some step,
    false above it. Bisection: the first probe at `start` (default the
    middle), then the middle of what is still unknown, so at most
    ceil(log2(len(steps) + 1)) + 1 probes. Returns (k or None when it is
    false at every step, {k: result} of every probe in probe order)."""
    steps = list(steps)
    if not steps:
        raise ValueError("find_edge: no steps")
    if any(b <= a for a, b in zip(steps, steps[1:])):
        raise ValueError("find_edge: steps must be ascending")
    probes = {}
    lo, hi = -1, len(steps)  # completes at index lo (virtual), fails at hi (virtual)
    i = steps.index(start) if start is not None else (len(steps) - 1) // 2
    while hi - lo > 1:
        ok = bool(completes(steps[i]))
        probes[steps[i]] = ok
        if ok:
            lo = i
        else:
            hi = i
        i = (lo + hi) // 2  # strictly between lo and hi while they are 2 or more apart
    return (steps[lo] if lo >= 0 else None), probes


def stable_seed(*parts):
    """A 32-bit seed from the text of `parts`: the same cell gets the same
    resamples whatever the order in which cells are computed."""
    return zlib.crc32("/".join(str(p) for p in parts).encode())


def bootstrap_median(values, seed, resamples=BOOTSTRAP_RESAMPLES, confidence=CONFIDENCE):
    """(median, low, high): the sample median of `values` and the percentile
    bootstrap interval of it at `confidence` from `resamples` resamples
    with replacement, drawn by numpy's default generator seeded with
    `seed`. NaN values are refused. One value gives (v, v, v); with five
    values the 95 % interval is their range (a resample's median falls
    below the smallest value's rank with probability 0.058 > 0.025)."""
    x = np.asarray(values, dtype=float)
    if x.ndim != 1 or x.size == 0:
        raise ValueError("bootstrap_median: need a non-empty list of values")
    if np.isnan(x).any():
        raise ValueError("bootstrap_median: NaN in the values")
    med = float(np.median(x))
    if x.size == 1:
        return med, med, med
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, x.size, size=(resamples, x.size))
    meds = np.median(x[idx], axis=1)
    a = (1.0 - confidence) / 2.0
    lo, hi = np.quantile(meds, [a, 1.0 - a])
    return med, float(lo), float(hi)


def ahead(a, b):
    """Who has the smaller value when the intervals a = (median, lo, hi) and
    b do not overlap: 'a', 'b', or None (they overlap: no difference is
    counted)."""
    if a[2] < b[1]:
        return "a"
    if b[2] < a[1]:
        return "b"
    return None


def who_is_ahead(cells, runners, metric):
    """For every ordered pair (x, y) of `runners`, how many cells x is ahead
    of y on `metric` (lower is better), counted only where both have an
    interval and the two do not overlap. `cells` are dicts with
    cell['stats'][runner][metric] = [median, lo, hi] (missing runner or
    metric: the cell is not compared). Returns {x: {y: count}} and the
    number of cells compared per pair {x: {y: n}}."""
    wins = {x: {y: 0 for y in runners if y != x} for x in runners}
    compared = {x: {y: 0 for y in runners if y != x} for x in runners}
    for c in cells:
        st = c.get("stats", {})
        for i, x in enumerate(runners):
            for y in runners[i + 1:]:
                sx, sy = st.get(x, {}).get(metric), st.get(y, {}).get(metric)
                if sx is None or sy is None:
                    continue
                compared[x][y] += 1
                compared[y][x] += 1
                w = ahead(sx, sy)
                if w == "a":
                    wins[x][y] += 1
                elif w == "b":
                    wins[y][x] += 1
    return wins, compared


def pareto_front(points):
    """Indices of the points (x, y) that no other point dominates (another
    is <= in both and < in one): the front when both are to be small."""
    pts = [tuple(map(float, p)) for p in points]
    front = []
    for i, (x, y) in enumerate(pts):
        dominated = any((u <= x and v <= y) and (u < x or v < y) for j, (u, v) in enumerate(pts) if j != i)
        if not dominated:
            front.append(i)
    return front
