"""The ideal servo's discrete stability on an arm (docs/plant.md, "The joint
layer"): the largest eigenvalue modulus of h (M + armature I)^-1 Kd, with M
the joint-space inertia (Pinocchio's CRBA of `hmpc urdf ARM`) and h the
servo tick, at the arm's home and the largest over seeded random
configurations inside its position limits. Explicit Euler's damping bound
is 2; above it the servo's PD, applied explicitly, diverges.

Two gain rules, Kd_j = 2 zeta I_j w:
  servo     I_j = 1 / ((M(q) + armature I)^-1)_jj at the configuration q
            (the ideal servo's, refreshed every period; bounded by
            2 zeta w h nv);
  diagonal  I_j = M_jj(home) + armature, for comparison (docs/decisions.md,
            "The ideal servo's gains on the diagonal inertia").

Usage: .venv/bin/python scripts/servo_stability.py [--hmpc build/apps/hmpc]
       [--samples 100] ARM.yaml...
Prints one line per arm: its name, then servo at home, servo worst,
diagonal at home, diagonal worst. An arm that cannot be read is exit 2 with
one line naming it. The constants are ServoSettings' defaults
(include/hmpc/sim/plant.hpp)."""
import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin
import yaml

BANDWIDTH = 50.0        # rad/s, ServoSettings::bandwidth
DAMPING_RATIO = 1.0     # ServoSettings::damping_ratio
ARMATURE = 0.1          # kg m^2, ServoSettings::armature
TICK = 1e-3             # s, the 1 kHz servo rate


def eigenvalues(hmpc, arm, samples):
    urdf = subprocess.run([hmpc, "urdf", str(arm)], capture_output=True, text=True, check=True).stdout
    with tempfile.NamedTemporaryFile("w", suffix=".urdf") as f:
        f.write(urdf)
        f.flush()
        model = pin.buildModelFromUrdf(f.name)
    data = model.createData()
    home = np.asarray(yaml.safe_load(Path(arm).read_text())["home"], dtype=float)
    if home.size != model.nq:
        raise ValueError(f"home has {home.size} values, the URDF {model.nq} joints "
                         "(an arm with joints off its chain, as a gripper's, is not supported)")

    def inertia(q):
        M = pin.crba(model, data, q)
        return np.triu(M) + np.triu(M, 1).T + ARMATURE * np.eye(q.size)

    def damping(M, i):
        kd = np.diag(2.0 * DAMPING_RATIO * BANDWIDTH * i)
        return float(np.max(np.abs(np.linalg.eigvals(TICK * np.linalg.solve(M, kd)))))

    lo = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    hi = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
    rng = np.random.default_rng(0)
    M0 = inertia(home)
    diagonal = np.diag(M0)
    servo, diag = [], []
    for k in range(samples + 1):
        M = M0 if k == 0 else inertia(rng.uniform(lo, hi))
        servo.append(damping(M, 1.0 / np.diag(np.linalg.inv(M))))
        diag.append(damping(M, diagonal))
    return servo[0], max(servo), diag[0], max(diag)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hmpc", default="build/apps/hmpc")
    ap.add_argument("--samples", type=int, default=100,
                    help="random configurations inside the limits (seed 0), besides home")
    ap.add_argument("arms", nargs="+")
    a = ap.parse_args(argv)
    if a.samples < 0:
        ap.error("--samples must be >= 0")
    for arm in a.arms:
        try:
            values = eigenvalues(a.hmpc, arm, a.samples)
        except subprocess.CalledProcessError as e:
            lines = (e.stderr or "").strip().splitlines()
            print(f"servo_stability: {arm}: hmpc urdf failed: {lines[-1] if lines else e}",
                  file=sys.stderr)
            return 2
        except (OSError, ValueError, KeyError, TypeError, yaml.YAMLError) as e:
            print(f"servo_stability: {arm}: {type(e).__name__}: {e}", file=sys.stderr)
            return 2
        print(f"{Path(arm).stem:20s} " + " ".join(f"{v:.2f}" for v in values))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
