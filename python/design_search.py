"""The objective and the searches of `hmpc design` (docs/design.md).

Objective (minimised, the same for every candidate; terms per run r, one run
per task and speed, R runs):

    J = 30 * failed + mean_r(E_r + G_r + 0.5 L_r) + T + 0.001 B

  failed  runs hmpc did not complete (summary.json `completed`);
  E_r     the run's high-priority error: the largest over its phases of
          max_high_position_error_m / 0.01 m and
          max_high_orientation_error_rad / 0.1 rad (the completion
          statistic: <= 1 when completed), capped at 10;
  G_r     the gap to the oracle: max(0, E_r - the oracle's E_r) on a run hmpc
          completed (the oracle plans on the kinematic plant, docs/oracle.md);
          0 on a run hmpc failed, where the oracle is not run: its plan for
          an arm that cannot follow the task costs about ten feasible ones,
          and the failure already costs 30;
  L_r     distance to limits, as use: (1 - 2 m_r + u_r) / 2 with m_r the
          smallest position margin of any joint over the run, as a fraction
          of its range (0.5 = always mid-range), and u_r the largest
          |qdot| / v_max; capped at 2;
  a run not run (faster than a speed the task failed at, design_eval)
          counts as failed with E = 10, G = 0 (no oracle ran), L = 2;
  T       --plant mujoco only: the largest torque ratio |tau| / effort
          limit of any run (summary.json torque.max_ratio), capped at 5;
  B       the tie-breakers: (modules / M + mass / W + cost / C) / 3, with
          M, W, C the catalogue's whole holding (count, mass and cost of
          every module it lists).
The terms after the failures add up to at most 10 + 10 + 1 + 5 = 26 < 30,
so each failed run costs more than any other difference: a candidate that
completes every run scores below 30 (below 8 in fact), and one with k
failed runs scores in [30 k, 30 k + 26]. Completing comes first. A rejected candidate (not buildable) or
one whose evaluation failed is not scored (None); the optimiser is told
REJECTED instead.

Searches: CatCMAwM of the `cmaes` package (the optimiser), and uniform
random sampling of the same genotype (the baseline), each with the same
budget of candidates (rejected ones count), proposed in generations of the
CMA's population size so both move in step. The driver evaluates the
generations of every search (method x seed) of a round together.
"""
from __future__ import annotations

import math

import numpy as np

REJECTED = 1000.0  # what the optimiser is told for a candidate that was not scored
FAIL_WEIGHT = 30.0
LIMIT_WEIGHT = 0.5
TIE_WEIGHT = 1e-3
TERM_CAP = 10.0
TORQUE_CAP = 5.0
LIMIT_CAP = 2.0


def score(result, totals, holdings, plant):
    """(J, terms) of an evaluation result (design_eval.evaluate), or (None,
    None) when it was not scored. totals: (modules, mass, cost) of the
    candidate; holdings: the catalogue's (modules, mass, cost)."""
    if result is None or result.get("status") != "scored" or not result["runs"]:
        return None, None
    runs = result["runs"]
    failed = sum(1 for r in runs if not r["completed"])
    ran = [r for r in runs if not r.get("skipped")]
    skipped = len(runs) - len(ran)
    E = [min(r["error"], TERM_CAP) for r in ran] + [TERM_CAP] * skipped
    G = [min(max(0.0, r["error"] - r["oracle_error"]), TERM_CAP) if r["oracle_error"] is not None else 0.0
         for r in ran] + [0.0] * skipped
    L = [min((1 - 2 * r["position_margin"] + r["velocity_use"]) / 2, LIMIT_CAP) for r in ran] \
        + [LIMIT_CAP] * skipped
    T = 0.0
    if plant == "mujoco" and ran:
        T = min(max((r["torque_ratio"] or 0.0) for r in ran), TORQUE_CAP)
    B = sum(t / h if h > 0 else 0.0 for t, h in zip(totals, holdings)) / 3
    n = len(runs)
    terms = {"failed": failed, "skipped": skipped, "error": sum(E) / n, "oracle_gap": sum(G) / n,
             "limits": sum(L) / n, "torque": T, "tie": B,
             "modules": totals[0], "mass_kg": totals[1], "cost": totals[2]}
    J = (FAIL_WEIGHT * failed + terms["error"] + terms["oracle_gap"] + LIMIT_WEIGHT * terms["limits"]
         + T + TIE_WEIGHT * B)
    return J, terms


class RandomSearch:
    """Uniform samples of the space, `batch` per generation, seeded."""

    method = "random"

    def __init__(self, space, seed, budget, batch):
        self.space, self.budget, self.batch = space, budget, batch
        self.rng = np.random.default_rng([seed, 1])
        self.proposed = 0

    def ask(self):
        n = min(self.batch, self.budget - self.proposed)
        out = []
        for _ in range(n):
            out.append((None, self.space.sample(self.rng)))
        self.proposed += n
        return out

    def tell(self, handles, values):
        pass

    def done(self):
        return self.proposed >= self.budget


class CmaSearch:
    """cmaes.CatCMAwM over the genotype (x continuous, z integer, c
    categorical); population = the package's default for the dimension
    unless given. The last generation may be cut to the budget; it is then
    evaluated but not told (tell needs a whole population)."""

    method = "cma"

    def __init__(self, space, seed, budget, population=None):
        from cmaes import CatCMAwM
        self.space, self.budget = space, budget
        kw = {"x_space": space.x_space, "seed": seed}
        if space.z_space:
            kw["z_space"] = space.z_space
        if space.c_space:
            kw["c_space"] = space.c_space
        if population:
            kw["population_size"] = population
        self.opt = CatCMAwM(**kw)
        self.batch = self.opt.population_size
        self.proposed = 0

    def ask(self):
        n = min(self.batch, self.budget - self.proposed)
        sols = [self.opt.ask() for _ in range(self.batch)] if n else []
        out = []
        for s in sols[:n]:
            z = np.asarray(s.z, dtype=float) if self.space.z_space else np.zeros(0)
            c = np.argmax(np.asarray(s.c), axis=1) if self.space.c_space else np.zeros(0, dtype=int)
            out.append((s, (np.asarray(s.x, dtype=float), z, c)))
        self.proposed += n
        self._full = n == self.batch
        return out

    def tell(self, handles, values):
        if self._full and handles:
            self.opt.tell(list(zip(handles, values)))

    def done(self):
        return self.proposed >= self.budget


def best_so_far(values):
    """Running minimum of a sequence with None for unscored (math.inf until the first score)."""
    out, best = [], math.inf
    for v in values:
        if v is not None and v < best:
            best = v
        out.append(best)
    return out
