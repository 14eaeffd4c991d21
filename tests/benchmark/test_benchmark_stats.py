"""The statistics of hmpc benchmark (python/benchmark_stats.py) against
known answers: the bootstrap interval of a median on a known distribution,
the bisection on synthetic monotone predicates, who is ahead on overlapping
and disjoint intervals, the Pareto front."""
import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
import benchmark_stats as bs  # noqa: E402


# --- bootstrap ----------------------------------------------------------------

def test_bootstrap_covers_the_true_median_about_95_percent_of_the_time():
    # 400 samples of 41 values from N(3, 2): the true median is 3.
    rng = np.random.default_rng(12345)
    hits = 0
    for i in range(400):
        x = rng.normal(3.0, 2.0, size=41)
        _, lo, hi = bs.bootstrap_median(x, seed=i, resamples=1000)
        hits += lo <= 3.0 <= hi
    coverage = hits / 400
    # A binomial(400, 0.95) lies in [0.92, 0.975] with probability > 0.99;
    # the percentile bootstrap of a median is a little conservative at n = 41.
    assert 0.91 <= coverage <= 0.99, coverage


def test_bootstrap_width_matches_the_median_s_standard_error():
    # The sample median of n normal values has standard error
    # sigma sqrt(pi / (2 n)); a 95 % interval is about 2 x 1.96 of it.
    rng = np.random.default_rng(7)
    n, sigma = 401, 1.5
    widths = []
    for i in range(40):
        _, lo, hi = bs.bootstrap_median(rng.normal(0.0, sigma, size=n), seed=100 + i, resamples=2000)
        widths.append(hi - lo)
    expected = 2 * 1.959964 * sigma * math.sqrt(math.pi / (2 * n))
    assert abs(np.mean(widths) / expected - 1) < 0.15, (np.mean(widths), expected)


def test_bootstrap_of_an_exponential_median_is_centred_on_ln2():
    rng = np.random.default_rng(3)
    x = rng.exponential(1.0, size=2001)
    m, lo, hi = bs.bootstrap_median(x, seed=1)
    assert lo < math.log(2) < hi
    assert lo <= m <= hi


def test_bootstrap_is_seeded_and_five_values_give_their_range():
    x = [0.3, 0.1, 0.5, 0.2, 0.4]
    assert bs.bootstrap_median(x, seed=9) == bs.bootstrap_median(x, seed=9)
    # With 5 values a resample's median is the smallest one with probability
    # 0.058 > 0.025: the 95 % interval is the range.
    assert bs.bootstrap_median(x, seed=9) == (0.3, 0.1, 0.5)
    assert bs.bootstrap_median([2.5], seed=1) == (2.5, 2.5, 2.5)


def test_bootstrap_refuses_empty_and_nan():
    with pytest.raises(ValueError):
        bs.bootstrap_median([], seed=1)
    with pytest.raises(ValueError):
        bs.bootstrap_median([1.0, float("nan")], seed=1)


def test_stable_seed_depends_only_on_the_parts():
    assert bs.stable_seed("D", "spiral", 3, "hmpc") == bs.stable_seed("D", "spiral", 3, "hmpc")
    assert bs.stable_seed("D", "spiral", 3, "hmpc") != bs.stable_seed("D", "spiral", 3, "mpc")


# --- bisection ----------------------------------------------------------------

STEPS = bs.ladder_steps()


@pytest.mark.parametrize("threshold", range(bs.LADDER_MIN - 2, bs.LADDER_MAX + 3))
@pytest.mark.parametrize("start", [None, 0, bs.LADDER_MIN, bs.LADDER_MAX])
def test_bisection_finds_the_last_true_step_of_a_monotone_predicate(threshold, start):
    calls = []

    def completes(k):
        calls.append(k)
        return k <= threshold

    edge, probes = bs.find_edge(completes, STEPS, start=start)
    expected = None if threshold < STEPS[0] else min(threshold, STEPS[-1])
    assert edge == expected
    assert len(calls) == len(set(calls)), "a step was probed twice"
    assert list(probes) == calls
    assert all(probes[k] == (k <= threshold) for k in probes)
    assert len(calls) <= math.ceil(math.log2(len(STEPS) + 1)) + 1
    # The answer is pinned by the probes: the edge completed, the step above failed.
    if expected is not None:
        assert probes[expected] is True
        if expected < STEPS[-1]:
            assert probes[expected + 1] is False
    else:
        assert probes[STEPS[0]] is False


def test_bisection_on_a_speed_threshold():
    # The edge of "completes below 3.1 times the task's speed" on the ladder 2^(k/2): 2.83.
    edge, _ = bs.find_edge(lambda k: bs.ladder_speed(k) < 3.1, STEPS, start=0)
    assert bs.ladder_speed(edge) == pytest.approx(2 * math.sqrt(2))


def test_ladder_speeds():
    assert bs.ladder_speed(0) == 1.0 and bs.ladder_speed(2) == 2.0 and bs.ladder_speed(-2) == 0.5
    assert bs.ladder_speed(3) == pytest.approx(2 ** 1.5)
    with pytest.raises(ValueError):
        bs.find_edge(lambda k: True, [2, 1])


# --- who is ahead ----------------------------------------------------------------

def test_overlapping_intervals_count_no_difference():
    assert bs.ahead((1.0, 0.5, 1.5), (1.4, 1.2, 2.0)) is None
    # Touching counts as overlapping.
    assert bs.ahead((1.0, 0.5, 1.2), (1.4, 1.2, 2.0)) is None


def test_disjoint_intervals_count_for_the_lower():
    assert bs.ahead((1.0, 0.5, 1.1), (1.4, 1.2, 2.0)) == "a"
    assert bs.ahead((1.4, 1.2, 2.0), (1.0, 0.5, 1.1)) == "b"


def test_who_is_ahead_counts_only_disjoint_cells():
    cells = [
        {"stats": {"hmpc": {"e": [1, 0.9, 1.1]}, "mpc": {"e": [2, 1.9, 2.1]}, "hqp": {"e": [1, 0.5, 3]}}},
        {"stats": {"hmpc": {"e": [1, 0.9, 1.1]}, "mpc": {"e": [0.5, 0.4, 0.6]}, "hqp": {"e": [1, 0.95, 1.05]}}},
        {"stats": {"hmpc": {"e": [1, 0.9, 1.1]}, "mpc": {}, "hqp": {"e": [5, 4, 6]}}},
    ]
    wins, compared = bs.who_is_ahead(cells, ["hmpc", "mpc", "hqp"], "e")
    assert wins["hmpc"] == {"mpc": 1, "hqp": 1}
    assert wins["mpc"] == {"hmpc": 1, "hqp": 1}
    assert wins["hqp"] == {"hmpc": 0, "mpc": 0}
    assert compared["hmpc"]["mpc"] == 2 and compared["hmpc"]["hqp"] == 3 and compared["mpc"]["hqp"] == 2


# --- Pareto front -------------------------------------------------------------------

def test_pareto_front():
    pts = [(1, 5), (2, 2), (5, 1), (3, 3), (2, 2.5), (6, 6)]
    assert bs.pareto_front(pts) == [0, 1, 2]
    assert bs.pareto_front([(1, 1), (1, 1)]) == [0, 1]
