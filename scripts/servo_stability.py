"""The ideal servo's discrete stability at an arm's home (docs/plant.md,
"Known problem"): the largest eigenvalue modulus of h M^-1 Kd, with M the
joint-space inertia at the home (Pinocchio's CRBA of `hmpc urdf ARM`) plus
the rotor inertia, Kd_j = 2 zeta (M_jj + rotor inertia) w the ideal
servo's damping gains and h the servo tick. Explicit Euler's damping bound
is 2; above it the servo's PD, applied explicitly, diverges.

Usage: .venv/bin/python scripts/servo_stability.py [--hmpc build/apps/hmpc] ARM.yaml...
Prints one line per arm: its name and the eigenvalue; an arm that cannot be
read is exit 2 with one line naming it. The constants are
ServoSettings' defaults (include/hmpc/sim/plant.hpp)."""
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


def eigenvalue(hmpc, arm):
    urdf = subprocess.run([hmpc, "urdf", str(arm)], capture_output=True, text=True, check=True).stdout
    with tempfile.NamedTemporaryFile("w", suffix=".urdf") as f:
        f.write(urdf)
        f.flush()
        model = pin.buildModelFromUrdf(f.name)
    home = np.asarray(yaml.safe_load(Path(arm).read_text())["home"], dtype=float)
    M = pin.crba(model, model.createData(), home)
    M = np.triu(M) + np.triu(M, 1).T + ARMATURE * np.eye(home.size)
    kd = np.diag(2.0 * DAMPING_RATIO * np.diag(M) * BANDWIDTH)
    return float(np.max(np.abs(np.linalg.eigvals(TICK * np.linalg.solve(M, kd)))))


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hmpc", default="build/apps/hmpc")
    ap.add_argument("arms", nargs="+")
    a = ap.parse_args(argv)
    for arm in a.arms:
        try:
            value = eigenvalue(a.hmpc, arm)
        except subprocess.CalledProcessError as e:
            lines = (e.stderr or "").strip().splitlines()
            print(f"servo_stability: {arm}: hmpc urdf failed: {lines[-1] if lines else e}",
                  file=sys.stderr)
            return 2
        except (OSError, ValueError, KeyError, TypeError, yaml.YAMLError) as e:
            print(f"servo_stability: {arm}: {type(e).__name__}: {e}", file=sys.stderr)
            return 2
        print(f"{Path(arm).stem:20s} {value:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
