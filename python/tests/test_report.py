"""Tests of python/report.py on fabricated `hmpc compare` directories.

The synthetic per-axis errors are built so that every box statistic is known by
construction: each axis of each run is `n - k` evenly spaced values in [lo, hi]
plus `k` spikes far above hi. So the whiskers are exactly lo..hi, there are
exactly k outliers, and the quartiles/medians follow from the design. Which
controller "wins" each claim is therefore decided by the design table below,
not by report.py, and the expected yes/no/tie cells are written out by hand.

Run: .venv/bin/python -m unittest discover -s python/tests
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path
from unittest import mock

import numpy as np

HERE = Path(__file__).resolve().parent
REPORT = HERE.parent / "report.py"
sys.path.insert(0, str(HERE.parent))

import report  # noqa: E402

STEPS = 200
DT = 0.05
CONTROLLERS = ["hmpc", "mpc", "hqp"]
# robot -> (dof, {controller: {axis: (lo_mm, hi_mm, n_outliers)}})
DESIGN = {
    "armA": (
        6,
        {
            "hmpc": {"x": (0.1, 0.3, 1), "y": (1.0, 3.0, 0), "z": (0.2, 0.6, 2)},
            "mpc": {"x": (0.5, 1.5, 4), "y": (0.5, 1.5, 2), "z": (0.35, 0.55, 2)},
            "hqp": {"x": (0.4, 2.0, 3), "y": (2.0, 2.5, 2), "z": (0.5, 0.9, 5)},
        },
    ),
    "armB": (
        5,
        {
            "hmpc": {"x": (1.0, 2.0, 3), "y": (0.01, 0.02, 0), "z": (0.05, 0.5, 1)},
            "mpc": {"x": (0.5, 0.8, 1), "y": (0.1, 0.5, 1), "z": (0.1, 0.3, 1)},
            "hqp": {"x": (0.6, 1.0, 0), "y": (1.0, 5.0, 3), "z": (0.2, 0.4, 2)},
        },
    ),
}
# Expected claim cells: (lowest median, narrower IQR, fewer outliers, shorter whiskers).
EXPECTED_CLAIMS = {
    ("armA", "x"): ("yes", "yes", "yes", "yes"),
    ("armA", "y"): ("no", "no", "yes", "no"),
    ("armA", "z"): ("yes", "no", "tie", "no"),
    ("armB", "x"): ("no", "no", "no", "no"),
    ("armB", "y"): ("yes", "yes", "yes", "yes"),
    ("armB", "z"): ("no", "no", "tie", "no"),
}


def axis_errors_mm(lo, hi, k, rng):
    base = np.linspace(lo, hi, STEPS - k)
    spikes = hi + 10.0 * (hi - lo) * (1.0 + np.arange(k))
    e = np.concatenate([base, spikes])
    rng.shuffle(e)
    return e


def tukey(x):
    """Independent re-implementation of the box statistics used for checking."""
    q1, med, q3 = np.percentile(x, [25, 50, 75])
    iqr = q3 - q1
    inside = x[(x >= q1 - 1.5 * iqr) & (x <= q3 + 1.5 * iqr)]
    return med, iqr, int(x.size - inside.size), inside.max() - inside.min()


def stat_block(x):
    q1, med, q3 = np.percentile(x, [25, 50, 75])
    iqr = q3 - q1
    inside = x[(x >= q1 - 1.5 * iqr) & (x <= q3 + 1.5 * iqr)]
    return {
        "median": med, "p25": q1, "p75": q3, "p95": np.percentile(x, 95), "max": x.max(),
        "rms": float(np.sqrt(np.mean(x**2))), "whisker_low": inside.min(),
        "whisker_high": inside.max(), "outliers": int(x.size - inside.size),
    }


def make_run(run_dir: Path, robot, dof, ctrl, axes_design, seed, completed=True):
    """Writes summary.json + log.csv like `hmpc run`; returns (summary, ep_m, eo_rad)."""
    rng = np.random.default_rng(seed)
    run_dir.mkdir(parents=True, exist_ok=True)
    t = np.arange(STEPS) * DT
    s = np.linspace(0, 1, STEPS)
    pref = np.column_stack([0.4 + 0.1 * np.cos(4 * np.pi * s), 0.1 * np.sin(4 * np.pi * s),
                            0.3 + 0.2 * s])
    ep = np.column_stack([axis_errors_mm(*axes_design[a], rng) for a in "xyz"]) / 1000.0
    sign = rng.choice([-1.0, 1.0], size=ep.shape)
    p = pref + sign * ep
    eo = np.abs(rng.normal(0.0, 0.01, size=(STEPS, 3)))
    rvref = np.column_stack([np.zeros(STEPS), np.zeros(STEPS), 0.5 * s])
    rv = rvref + eo
    qmin, qmax = [-2.0 - 0.1 * j for j in range(dof)], [2.0 + 0.1 * j for j in range(dof)]
    vmax, amax = [1.5] * dof, [5.0] * dof
    q = np.column_stack([1.5 * np.sin(2 * np.pi * (0.1 + 0.02 * j) * t + j) for j in range(dof)])
    qd = np.gradient(q, DT, axis=0)
    qdd = np.gradient(qd, DT, axis=0)
    phase = (s > 0.5).astype(int)
    solve = 50.0 + 10.0 * rng.random(STEPS)
    status = np.zeros(STEPS, dtype=int)
    status[17] = 2
    header = (["t", "phase"] + [f"q_{j}" for j in range(dof)] + [f"qd_{j}" for j in range(dof)]
              + [f"qdd_{j}" for j in range(dof)] + ["p_x", "p_y", "p_z", "pref_x", "pref_y",
              "pref_z", "rv_x", "rv_y", "rv_z", "rvref_x", "rvref_y", "rvref_z", "ep_x", "ep_y",
              "ep_z", "eo_x", "eo_y", "eo_z", "solve_us", "status"])
    with open(run_dir / "log.csv", "w") as f:
        f.write(",".join(header) + "\n")
        for i in range(STEPS):
            row = ([t[i], phase[i]] + list(q[i]) + list(qd[i]) + list(qdd[i]) + list(p[i])
                   + list(pref[i]) + list(rv[i]) + list(rvref[i]) + list(ep[i]) + list(eo[i])
                   + [solve[i], status[i]])
            f.write(",".join(repr(float(v)) if not isinstance(v, (int, np.integer)) else str(v)
                             for v in row) + "\n")

    def errs(e):
        d = {a: stat_block(e[:, i]) for i, a in enumerate("xyz")}
        d["norm"] = stat_block(np.linalg.norm(e, axis=1))
        return {k: {kk: float(vv) for kk, vv in v.items()} for k, v in d.items()}

    summary = {
        "robot": robot, "dof": dof, "controller": ctrl, "task": "spiral",
        "preset": "paper" if ctrl == "hmpc" else "default", "hierarchy_mode": "paper",
        "completed": completed, "steps": STEPS, "dt": DT,
        "position_error_m": errs(ep), "orientation_error_rad": errs(eo),
        "joint_limit_violations": {"position": 0, "velocity": 3, "acceleration": 1,
                                   "worst_excess": {"position": 0.0, "velocity": 0.1,
                                                    "acceleration": 0.2}},
        "peak": {"qdot": 1.0, "qddot": 2.0, "jerk": 3.0},
        "solve_time_us": {"median": float(np.median(solve)),
                          "p99": float(np.percentile(solve, 99)), "max": float(solve.max())},
        "fallbacks": 1,
        "limits": {"q_min": qmin, "q_max": qmax, "v_max": vmax, "a_max": amax},
    }
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary, ep, eo


def make_compare(root: Path):
    """Fabricates DIR like `hmpc compare`; returns {(robot, ctrl): (ep_m, eo_rad)}."""
    runs, data = [], {}
    for r_i, (robot, (dof, design)) in enumerate(DESIGN.items()):
        for c_i, ctrl in enumerate(CONTROLLERS):
            summary, ep, eo = make_run(root / robot / ctrl, robot, dof, ctrl, design[ctrl],
                                       seed=10 * r_i + c_i)
            runs.append({"robot": robot, "controller": ctrl, "dir": f"{robot}/{ctrl}",
                         "summary": summary})
            data[(robot, ctrl)] = (ep, eo)
    top = {"task": "spiral", "robots": list(DESIGN), "controllers": CONTROLLERS, "runs": runs,
           "tuned_settings": {"hmpc": None, "mpc": "/x/settings/tuned/mpc.yaml",
                              "hqp": "/x/settings/tuned/hqp.yaml"}}
    (root / "summary.json").write_text(json.dumps(top, indent=1))
    return data


# Physics-plant fixture: joint j of a run logs tau_j = TAU_PEAKS[j] * scale *
# cos(2 pi (j + 1) t / T), so |tau_j| peaks at t = 0 at exactly TAU_PEAKS[j] * scale.
TAU_PEAKS = [40.0, 30.0, 20.0, 10.0, 5.0, 2.0]
TAU_SCALE = {"hmpc": 1.0, "mpc": 0.8, "hqp": 0.6}
# armA joint 2 peaks at 80 % of its limit (so its limit is in view), every other joint
# below half of its limit (off scale); armB has unbounded joints.
EFFORT = {"armA": [100.0, 100.0, 25.0, 50.0, 20.0, 20.0], "armB": [100.0, None, 50.0, None, 12.0]}
DISTURBANCES = {"delay": True, "noise_q_rad": 0.002, "noise_v_rad_s": 0.0, "model_error": 0.1,
                "payload_kg": 0.5, "seed": 7, "controller_informed": False}
DIVERGED = {("armB", "hqp")}
TORQUE_COLUMNS = ["max torque / limit", "saturated steps", "plant diverged"]


def add_torques(run_dir: Path, dof, scale):
    """Appends tau_0..tau_{dof-1} to run_dir/log.csv; returns the (STEPS, dof) array."""
    log = run_dir / "log.csv"
    lines = log.read_text().splitlines()
    t = np.arange(STEPS) * DT
    tau = np.column_stack([TAU_PEAKS[j] * scale * np.cos(2 * np.pi * (j + 1) * t / (STEPS * DT))
                           for j in range(dof)])
    out = [lines[0] + "," + ",".join(f"tau_{j}" for j in range(dof))]
    out += [line + "," + ",".join(repr(float(v)) for v in tau[i])
            for i, line in enumerate(lines[1:])]
    log.write_text("\n".join(out) + "\n")
    return tau


def make_physics_compare(root: Path, effort=None):
    """make_compare on the mujoco plant: tau columns in every log, plant, disturbances,
    torque and plant_diverged in every summary. Returns {(robot, ctrl): expected}, with
    the summary's torque object, plant_diverged and the logged tau array."""
    effort = EFFORT if effort is None else effort
    make_compare(root)
    top = json.loads((root / "summary.json").read_text())
    top["plant"] = "mujoco"
    expected = {}
    for k, entry in enumerate(top["runs"]):
        robot, ctrl = entry["robot"], entry["controller"]
        dof = DESIGN[robot][0]
        tau = add_torques(root / robot / ctrl, dof, TAU_SCALE[ctrl])
        lim = effort[robot]
        ratios = [np.abs(tau[:, j]).max() / lim[j] for j in range(dof) if lim[j] is not None]
        # The summary sees every servo tick, the log one per period: its ratio is higher.
        max_ratio = 1.05 * max(ratios) if ratios else 0.0
        torque = {"max_ratio": max_ratio, "max_demanded_ratio": 1.3 * max_ratio,
                  "saturated_steps": 3 * k + 1, "clamps": 7 * k, "effort_limit_Nm": lim}
        diverged = (robot, ctrl) in DIVERGED
        summary = entry["summary"]
        summary.update(plant="mujoco", disturbances=dict(DISTURBANCES), torque=torque,
                       plant_diverged=diverged,
                       controller_limits={key: summary["limits"][key]
                                          for key in ("q_min", "q_max", "v_max")})
        if diverged:
            summary["completed"] = False
        (root / robot / ctrl / "summary.json").write_text(json.dumps(summary, indent=1))
        expected[(robot, ctrl)] = {"torque": torque, "diverged": diverged, "tau": tau}
    (root / "summary.json").write_text(json.dumps(top, indent=1))
    return expected


def make_kinematic_compare(root: Path):
    """make_compare with the fields the kinematic plant writes: plant "kinematic", no
    disturbances, a torque object with null limits, no tau columns."""
    make_compare(root)
    top = json.loads((root / "summary.json").read_text())
    top["plant"] = "kinematic"
    for entry in top["runs"]:
        dof = DESIGN[entry["robot"]][0]
        entry["summary"].update(
            plant="kinematic", plant_diverged=False,
            disturbances={"delay": False, "noise_q_rad": 0.0, "noise_v_rad_s": 0.0,
                          "model_error": 0.0, "payload_kg": 0.0, "seed": 1,
                          "controller_informed": True},
            torque={"max_ratio": 0.0, "max_demanded_ratio": 0.0, "saturated_steps": 0,
                    "clamps": 0, "effort_limit_Nm": [None] * dof})
    (root / "summary.json").write_text(json.dumps(top, indent=1))


def header_of(md: str) -> str:
    """report.md up to its "## Results" heading."""
    return md.split("## Results", 1)[0]


def run_report(*args, pre=""):
    env = dict(os.environ, MPLBACKEND="Agg")
    if pre:
        cmd = [sys.executable, "-c", pre + f"import runpy, sys; sys.argv = {[str(REPORT), *args]!r}; "
               f"runpy.run_path({str(REPORT)!r}, run_name='__main__')"]
    else:
        cmd = [sys.executable, str(REPORT), *args]
    return subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)


def parse_table(md: str, first_header_cell: str):
    """Rows (as lists of cells) of the first markdown table whose header starts with
    `| first_header_cell |`."""
    lines = md.splitlines()
    for i, line in enumerate(lines):
        if line.startswith(f"| {first_header_cell} |"):
            header = [c.strip() for c in line.strip().strip("|").split("|")]
            rows = []
            for row in lines[i + 2:]:
                if not row.startswith("|"):
                    break
                rows.append([c.strip() for c in row.strip().strip("|").split("|")])
            return header, rows
    raise AssertionError(f"no table starting with {first_header_cell!r}")


def png_ok(path: Path) -> bool:
    data = path.read_bytes()
    return data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


class ReportDirCase(unittest.TestCase):
    """A fabricated directory made once per class by `make(tmp)` (its return
    value kept as `data`), report.py run on it; removed afterwards unless
    KEEP_REPORT_TMP is set."""

    prefix = "hmpc_report_"

    @staticmethod
    def make(tmp: Path):
        raise NotImplementedError

    @classmethod
    def setUpClass(cls):
        cls.tmp = Path(tempfile.mkdtemp(prefix=cls.prefix))
        cls.data = cls.make(cls.tmp)
        cls.proc = run_report(str(cls.tmp))
        cls.md = (cls.tmp / "report.md").read_text() if (cls.tmp / "report.md").exists() else ""

    @classmethod
    def tearDownClass(cls):
        if not os.environ.get("KEEP_REPORT_TMP"):
            shutil.rmtree(cls.tmp, ignore_errors=True)
        else:
            print("kept", cls.tmp)


class FullCompare(ReportDirCase):
    make = staticmethod(make_compare)

    def test_settings_of_each_controller_in_header(self):
        head = header_of(self.md)
        self.assertIn("- hmpc: preset paper, untuned, hierarchy mode paper.", head)
        self.assertIn("- mpc: preset default, tuned fields from `mpc.yaml`", head)
        self.assertIn("- hqp: preset default, tuned fields from `hqp.yaml`", head)

    def test_exit_and_files(self):
        self.assertEqual(self.proc.returncode, 0, self.proc.stderr)
        names = ["report.md", "box_position_error.png"] + [
            f"{kind}_{r}.png" for r in DESIGN for kind in ("joints", "path")]
        for name in names:
            self.assertTrue((self.tmp / name).is_file(), name)
        for name in names[1:]:
            self.assertTrue(png_ok(self.tmp / name), f"{name} is not a non-trivial PNG")
            self.assertIn(f"]({name})", self.md, f"{name} not linked from report.md")

    def test_table_numbers_match_synthetic_data(self):
        header, rows = parse_table(self.md, "robot")
        col = {h: i for i, h in enumerate(header)}
        self.assertEqual(len(rows), len(DESIGN) * len(CONTROLLERS))
        seen = set()
        for row in rows:
            robot, ctrl = row[col["robot"]], row[col["controller"]]
            seen.add((robot, ctrl))
            ep, eo = self.data[(robot, ctrl)]
            ep_mm = ep * 1000.0
            norm = np.sqrt((ep_mm**2).sum(axis=1))
            expect = {
                "pos. err. norm median [mm]": np.median(norm),
                "p75 [mm]": np.percentile(norm, 75),
                "max [mm]": norm.max(),
                "median x [mm]": np.median(ep_mm[:, 0]),
                "median y [mm]": np.median(ep_mm[:, 1]),
                "median z [mm]": np.median(ep_mm[:, 2]),
                "ori. err. norm median [deg]": np.degrees(np.median(np.linalg.norm(eo, axis=1))),
            }
            for name, value in expect.items():
                got = float(row[col[name]])
                self.assertAlmostEqual(got, value, delta=1e-3 * abs(value) + 1e-12,
                                       msg=f"{robot}/{ctrl} {name}")
            self.assertEqual(row[col["dof"]], str(DESIGN[robot][0]))
            self.assertEqual(row[col["completed"]], "yes")
            self.assertEqual(row[col["steps"]], str(STEPS))
            self.assertEqual(row[col["limit violations"]], "4")
        self.assertEqual(seen, {(r, c) for r in DESIGN for c in CONTROLLERS})

    def test_design_is_what_the_claims_expect(self):
        # Guard on the fixture itself: the hand-written expectations follow from the data.
        for (robot, axis), cells in EXPECTED_CLAIMS.items():
            a = "xyz".index(axis)
            mine = tukey(self.data[(robot, "hmpc")][0][:, a])
            others = [tukey(self.data[(robot, c)][0][:, a]) for c in ("mpc", "hqp")]
            for k, cell in enumerate(cells):
                best = min(o[k] for o in others)
                want = "yes" if mine[k] < best - 1e-12 else ("tie" if abs(mine[k] - best) <= 1e-12
                                                             else "no")
                self.assertEqual(want, cell, f"fixture {robot} {axis} claim {k}")

    def test_claims_section(self):
        header, rows = parse_table(self.md, "robot | axis")
        col = {h: i for i, h in enumerate(header)}
        got = {}
        for row in rows:
            got[(row[col["robot"]], row[col["axis"]])] = tuple(
                row[col[h]] for h in ("lowest median", "narrower IQR", "fewer outliers",
                                      "shorter whiskers"))
            self.assertEqual(row[col["compared with"]], "mpc, hqp")
        self.assertEqual(got, EXPECTED_CLAIMS)
        yes = sum(c == "yes" for cells in EXPECTED_CLAIMS.values() for c in cells)
        self.assertEqual(yes, 10)
        m = re.search(r"overall: the statement holds in (\d+) of (\d+) comparisons", self.md)
        self.assertIsNotNone(m)
        self.assertEqual((int(m.group(1)), int(m.group(2))), (yes, 24))
        m = re.search(r"fewer outliers: yes in (\d+) of (\d+)", self.md)
        self.assertEqual((int(m.group(1)), int(m.group(2))), (3, 6))

    def test_logs_belong_to_their_summaries(self):
        self.assertIn("Every log.csv has one row per step of its summary.json.", self.md)

    def test_table_mode_prints_only_the_table(self):
        proc = run_report("--table", str(self.tmp))
        self.assertEqual(proc.returncode, 0, proc.stderr)
        out = proc.stdout.strip().splitlines()
        self.assertTrue(out[0].startswith("| robot | dof | controller |"))
        self.assertEqual(len(out), 2 + len(DESIGN) * len(CONTROLLERS))
        self.assertTrue(all(line.startswith("|") for line in out))
        self.assertIn("\n".join(out), self.md)


class PhysicsPlant(ReportDirCase):
    prefix = "hmpc_report_mj_"
    make = staticmethod(make_physics_compare)

    def test_torque_figures_written_and_linked(self):
        self.assertEqual(self.proc.returncode, 0, self.proc.stderr)
        figures = self.md.split("## Figures", 1)[1]
        for robot in DESIGN:
            name = f"torques_{robot}.png"
            self.assertTrue(png_ok(self.tmp / name), f"{name} missing or trivial")
            self.assertIn(f"]({name})", figures, f"{name} not linked from report.md")
        # The other figures are still there.
        for name in ["box_position_error.png"] + [f"{k}_{r}.png" for r in DESIGN
                                                  for k in ("joints", "path")]:
            self.assertTrue(png_ok(self.tmp / name), name)

    def test_plant_and_disturbances_in_header(self):
        head = header_of(self.md)
        self.assertIn("task spiral", head)
        self.assertIn("Plant: **mujoco** (MuJoCo rigid-body physics", head)
        m = re.search(r"^Disturbances: (.*)\.$", head, re.M)
        self.assertIsNotNone(m, head)
        dist = m.group(1)
        for text in ("each command applied one period late",
                     "measured joint position noise std 0.002 rad",
                     "model error 0.1", "[0.9, 1.1]", "payload 0.5 kg at the end effector",
                     "the controller is not told the delay and noise", "seed 7"):
            self.assertIn(text, dist)
        self.assertNotIn("velocity noise", dist)  # noise_v_rad_s is 0

    def test_torque_columns_match_summaries(self):
        header, rows = parse_table(self.md, "robot")
        self.assertEqual(header[:-3], [c.strip() for c in
                                       report.TABLE_HEADER.strip().strip("|").split("|")])
        self.assertEqual(header[-3:], TORQUE_COLUMNS)
        col = {h: i for i, h in enumerate(header)}
        self.assertEqual(len(rows), len(self.data))
        for row in rows:
            exp = self.data[(row[col["robot"]], row[col["controller"]])]
            ratio = float(row[col["max torque / limit"]])
            self.assertAlmostEqual(ratio, exp["torque"]["max_ratio"],
                                   delta=5e-3 * exp["torque"]["max_ratio"])
            self.assertEqual(row[col["saturated steps"]], str(exp["torque"]["saturated_steps"]))
            self.assertEqual(row[col["plant diverged"]], "yes" if exp["diverged"] else "no")
        # armA/hmpc: joint 2 logs 20 N m against 25 N m, the largest ratio of the run.
        a = next(r for r in rows if r[0] == "armA" and r[2] == "hmpc")
        self.assertEqual(a[col["max torque / limit"]], "0.84")
        self.assertIn("max torque / limit is the largest applied |tau_j|", self.md)

    def test_table_mode_has_the_torque_columns(self):
        proc = run_report("--table", str(self.tmp))
        self.assertEqual(proc.returncode, 0, proc.stderr)
        out = proc.stdout.strip().splitlines()
        self.assertTrue(out[0].startswith("| robot | dof | controller |"))
        self.assertTrue(out[0].endswith("| max torque / limit | saturated steps | "
                                        "plant diverged |"), out[0])
        self.assertEqual(len(out), 2 + len(self.data))
        self.assertIn("\n".join(out), self.md)

    def test_diverged_run_listed(self):
        self.assertIn("- armB/hqp: the plant diverged", self.md)
        self.assertNotIn("- armA/hqp: the plant diverged", self.md)
        self.assertIn("Every log.csv has one row per step of its summary.json.", self.md)


class TorqueFigure(unittest.TestCase):
    """The torque figure's content, drawn in-process and inspected before it is closed."""

    def setUp(self):
        self.tmp = Path(tempfile.mkdtemp(prefix="hmpc_report_tau_"))

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def draw(self, robot):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        cmp = report.load(self.tmp)
        figs = []
        save = report._atomic_savefig

        def capture(fig, path, **kwargs):
            figs.append(fig)
            save(fig, path, **kwargs)

        with mock.patch.object(report, "_atomic_savefig", capture):
            drawn = report.fig_torques(plt, cmp, robot, self.tmp / f"torques_{robot}.png")
        return drawn, (figs[0] if figs else None)

    @staticmethod
    def split_lines(ax):
        data = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-"]
        dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
        return data, dashed

    def test_lines_limits_and_legend(self):
        expected = make_physics_compare(self.tmp)
        for robot, (dof, _) in DESIGN.items():
            drawn, fig = self.draw(robot)
            self.assertTrue(drawn)
            axes = [ax for ax in fig.axes if ax.get_visible()]
            self.assertEqual(len(axes), dof, robot)
            for j, ax in enumerate(axes):
                data, dashed = self.split_lines(ax)
                self.assertEqual([ln.get_color() for ln in data],
                                 [report.CONTROLLER_COLOURS[c] for c in CONTROLLERS])
                for ln, ctrl in zip(data, CONTROLLERS):
                    np.testing.assert_allclose(ln.get_ydata(), expected[(robot, ctrl)]["tau"][:, j])
                lim = EFFORT[robot][j]
                if lim is None:
                    self.assertEqual(dashed, [], f"{robot} joint {j}")
                    self.assertIn("no effort limit", ax.get_title())
                    continue
                self.assertEqual(sorted(ln.get_ydata()[0] for ln in dashed), [-lim, lim])
                lo, hi = ax.get_ylim()
                in_view = TAU_PEAKS[j] >= report.TORQUE_LIMIT_IN_VIEW * lim
                self.assertEqual(lo <= -lim and hi >= lim, in_view, f"{robot} joint {j}")
                self.assertEqual(ax.get_title(), f"joint {j}: effort limit \u00b1{lim:g} N m"
                                 + ("" if in_view else " (off scale)"))
            labels = [t.get_text() for t in fig.legends[0].get_texts()]
            # The ratio is the summary's (over every servo tick), not the log's peak.
            want = [f"{c}: max |tau| / limit "
                    + report.fmt(expected[(robot, c)]["torque"]["max_ratio"], 3)
                    + (" (plant diverged)" if (robot, c) in DIVERGED else "")
                    for c in CONTROLLERS]
            # Only armA joint 2 is drawn with its limit in view.
            want += ["\u00b1effort limit"] if robot == "armA" else []
            self.assertEqual(labels, want)

    def test_all_limits_null(self):
        make_physics_compare(self.tmp, effort={r: [None] * d for r, (d, _) in DESIGN.items()})
        drawn, fig = self.draw("armA")
        self.assertTrue(drawn)
        for ax in fig.axes:
            self.assertEqual(self.split_lines(ax)[1], [])
            self.assertEqual(len(self.split_lines(ax)[0]), len(CONTROLLERS))
        proc = run_report(str(self.tmp))
        self.assertEqual(proc.returncode, 0, proc.stderr)
        md = (self.tmp / "report.md").read_text()
        header, rows = parse_table(md, "robot")
        col = header.index("max torque / limit")
        self.assertEqual({r[col] for r in rows}, {"unbounded"})
        self.assertTrue(png_ok(self.tmp / "torques_armB.png"))

    def test_kinematic_logs_draw_nothing(self):
        make_kinematic_compare(self.tmp)
        drawn, fig = self.draw("armA")
        self.assertFalse(drawn)
        self.assertIsNone(fig)
        self.assertFalse((self.tmp / "torques_armA.png").exists())


class KinematicPlant(ReportDirCase):
    prefix = "hmpc_report_kin_"
    make = staticmethod(make_kinematic_compare)

    def test_no_torque_figure_and_unchanged_table(self):
        self.assertEqual(self.proc.returncode, 0, self.proc.stderr)
        self.assertEqual(list(self.tmp.glob("torques_*.png")), [])
        self.assertNotIn("torques_", self.md)
        self.assertNotIn("torque figure", self.md)
        self.assertTrue(png_ok(self.tmp / "joints_armA.png"))
        proc = run_report("--table", str(self.tmp))
        self.assertEqual(proc.stdout.splitlines()[0], report.TABLE_HEADER)
        self.assertNotIn("max torque / limit", self.md)

    def test_plant_and_disturbances_in_header(self):
        head = header_of(self.md)
        self.assertIn("Plant: **kinematic** (joint double integrator", head)
        self.assertIn("Disturbances: none.", head)


# A compare whose logs disagree with their summaries: each controller's logged
# errors, solve times and torques are its summary's samples times this factor
# (hmpc's up, the others' down, so that claims judged from the logs would flip).
LOG_SCALE = {"hmpc": 3.0, "mpc": 1.0 / 3.0, "hqp": 1.0 / 3.0}
SCALED_COLUMNS = ("ep_", "eo_", "solve_us", "tau_")


def make_disagreeing_compare(root: Path):
    """make_physics_compare with every log.csv's SCALED_COLUMNS times LOG_SCALE;
    returns {(robot, ctrl): (summary, {axis: logged |position error| in mm})}."""
    make_physics_compare(root)
    top = json.loads((root / "summary.json").read_text())
    out = {}
    for entry in top["runs"]:
        log = root / entry["dir"] / "log.csv"
        lines = log.read_text().splitlines()
        header = lines[0].split(",")
        scaled = [i for i, c in enumerate(header) if c.startswith(SCALED_COLUMNS)]
        rows = [line.split(",") for line in lines[1:]]
        for cells in rows:
            for i in scaled:
                cells[i] = repr(LOG_SCALE[entry["controller"]] * float(cells[i]))
        log.write_text("\n".join([lines[0]] + [",".join(c) for c in rows]) + "\n")
        logged = {a: 1000.0 * np.array([abs(float(c[header.index(f"ep_{a}")])) for c in rows])
                  for a in "xyz"}
        out[(entry["robot"], entry["controller"])] = (entry["summary"], logged)
    return out


class SummaryIsTheSource(ReportDirCase):
    """Every statistic of the report is summary.json's, whatever log.csv says."""

    prefix = "hmpc_report_src_"
    make = staticmethod(make_disagreeing_compare)

    def test_results_table_is_the_summaries(self):
        self.assertEqual(self.proc.returncode, 0, self.proc.stderr)
        header, rows = parse_table(self.md, "robot")
        col = {h: i for i, h in enumerate(header)}
        self.assertEqual(len(rows), len(self.data))
        for row in rows:
            s, _ = self.data[(row[col["robot"]], row[col["controller"]])]
            pe, mm = s["position_error_m"], report.M_TO_MM
            want = {
                "pos. err. norm median [mm]": report.fmt(pe["norm"]["median"] * mm),
                "p75 [mm]": report.fmt(pe["norm"]["p75"] * mm),
                "max [mm]": report.fmt(pe["norm"]["max"] * mm),
                "median x [mm]": report.fmt(pe["x"]["median"] * mm),
                "median y [mm]": report.fmt(pe["y"]["median"] * mm),
                "median z [mm]": report.fmt(pe["z"]["median"] * mm),
                "ori. err. norm median [deg]": report.fmt(
                    s["orientation_error_rad"]["norm"]["median"] * report.RAD_TO_DEG),
                "solve median [us]": report.fmt(s["solve_time_us"]["median"], 3),
                "solve p99 [us]": report.fmt(s["solve_time_us"]["p99"], 3),
                "max torque / limit": report.fmt(s["torque"]["max_ratio"], 3),
                "steps": str(s["steps"]),
            }
            self.assertEqual({k: row[col[k]] for k in want}, want)

    def test_claims_and_their_box_statistics_are_the_summaries(self):
        header, rows = parse_table(self.md, "robot | axis")
        col = {h: i for i, h in enumerate(header)}
        got = {(r[col["robot"]], r[col["axis"]]): tuple(r[3:7]) for r in rows}
        self.assertEqual(got, EXPECTED_CLAIMS)
        header, rows = parse_table(self.md.split("behind these cells", 1)[1], "robot | axis")
        self.assertEqual(len(rows), len(self.data) * 3)
        for robot, axis, ctrl, median, iqr, whiskers, outliers, n in rows:
            s, _ = self.data[(robot, ctrl)]
            b = {k: v * report.M_TO_MM if k != "outliers" else v
                 for k, v in s["position_error_m"][axis].items()}
            self.assertEqual(
                [median, iqr, whiskers, outliers, n],
                [report.fmt(b["median"]), report.fmt(b["p75"] - b["p25"]),
                 f"{report.fmt(b['whisker_low'])} .. {report.fmt(b['whisker_high'])}",
                 str(int(b["outliers"])), str(s["steps"])], f"{robot}/{ctrl} {axis}")

    def test_box_plot_draws_the_summaries_with_the_logs_outliers(self):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.axes import Axes

        cmp = report.load(self.tmp)
        drawn = []
        bxp = Axes.bxp

        def spy(ax, stats, *args, **kwargs):
            drawn.append(stats[0])
            return bxp(ax, stats, *args, **kwargs)

        with mock.patch.object(Axes, "bxp", spy), \
                mock.patch.object(report, "_atomic_savefig", lambda *a, **k: None):
            report.fig_box(plt, cmp, report.compute_stats(cmp), self.tmp / "box.png")
        plt.close("all")
        want = [(r, c, a) for r in cmp.robots for c in cmp.controllers for a in "xyz"]
        self.assertEqual(len(drawn), len(want))
        for box, (robot, ctrl, axis) in zip(drawn, want):
            s, logged = self.data[(robot, ctrl)]
            st = {k: v * report.M_TO_MM for k, v in s["position_error_m"][axis].items()}
            self.assertEqual((box["med"], box["q1"], box["q3"], box["whislo"], box["whishi"]),
                             (st["median"], st["p25"], st["p75"], st["whisker_low"],
                              st["whisker_high"]))
            # Beyond the whiskers by more than the log's 9 printed digits.
            x = logged[axis]
            beyond = x[(x < st["whisker_low"] * (1 - 1e-8)) | (x > st["whisker_high"] * (1 + 1e-8))]
            np.testing.assert_allclose(np.sort(box["fliers"]), np.sort(beyond), rtol=1e-12)


class Robustness(unittest.TestCase):
    def setUp(self):
        self.tmp = Path(tempfile.mkdtemp(prefix="hmpc_report_rb_"))
        make_compare(self.tmp)

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def _edit_top(self, fn):
        path = self.tmp / "summary.json"
        top = json.loads(path.read_text())
        fn(top)
        path.write_text(json.dumps(top))

    def test_failed_and_incomplete_runs(self):
        shutil.rmtree(self.tmp / "armB" / "hqp")  # hqp on armB crashed: no files at all

        def edit(top):
            for run in top["runs"]:
                if run["robot"] == "armB" and run["controller"] == "hqp":
                    run["summary"] = None
                if run["robot"] == "armB" and run["controller"] == "mpc":
                    run["summary"]["completed"] = False

        self._edit_top(edit)
        # armB/mpc stopped early: keep the first 80 log rows.
        log = self.tmp / "armB" / "mpc" / "log.csv"
        log.write_text("".join(log.read_text().splitlines(keepends=True)[:81]))
        proc = run_report(str(self.tmp))
        self.assertEqual(proc.returncode, 0, proc.stderr)
        md = (self.tmp / "report.md").read_text()
        header, rows = parse_table(md, "robot")
        col = {h: i for i, h in enumerate(header)}
        by = {(r[col["robot"]], r[col["controller"]]): r for r in rows}
        self.assertEqual(len(by), 6)
        failed = by[("armB", "hqp")]
        self.assertIn("run failed", failed[col["completed"]])
        self.assertEqual(failed[col["dof"]], "5")
        self.assertEqual(by[("armB", "mpc")][col["completed"]], "no")
        self.assertIn("armB/mpc: the run did not complete", md)
        self.assertIn("- armB/mpc: steps: summary 200, log.csv has 80 rows", md)
        _, crow = parse_table(md, "robot | axis")
        for row in crow:
            if row[0] == "armB":
                self.assertEqual(row[2], "mpc")
                self.assertIn("no data for hqp", row[-1])
                self.assertIn("did not complete: mpc", row[-1])
        self.assertTrue(png_ok(self.tmp / "box_position_error.png"))

    def test_planted_summary_values_are_the_reports(self):
        # Values no log.csv of the fixture holds, planted in armB/hqp's summary (the
        # compare's summary.json and the run's own): the report must show them.
        def plant(s):
            s["position_error_m"]["norm"].update(median=0.0271828, p75=0.0314159, max=0.0577215)
            s["position_error_m"]["z"].update(median=0.00123457, outliers=4321)
            s["orientation_error_rad"]["norm"]["median"] = 0.0271828
            s["solve_time_us"].update(median=98765.4, p99=123456.7)

        def edit(top):
            for run in top["runs"]:
                if run["robot"] == "armB" and run["controller"] == "hqp":
                    plant(run["summary"])

        self._edit_top(edit)
        own = self.tmp / "armB" / "hqp" / "summary.json"
        s = json.loads(own.read_text())
        plant(s)
        own.write_text(json.dumps(s))
        proc = run_report(str(self.tmp))
        self.assertEqual(proc.returncode, 0, proc.stderr)
        md = (self.tmp / "report.md").read_text()
        header, rows = parse_table(md, "robot")
        col = {h: i for i, h in enumerate(header)}
        row = next(r for r in rows if r[0] == "armB" and r[col["controller"]] == "hqp")
        got = {k: row[col[k]] for k in ("pos. err. norm median [mm]", "p75 [mm]", "max [mm]",
                                        "median z [mm]", "ori. err. norm median [deg]",
                                        "solve median [us]", "solve p99 [us]")}
        self.assertEqual(got, {"pos. err. norm median [mm]": "27.18", "p75 [mm]": "31.42",
                               "max [mm]": "57.72", "median z [mm]": "1.235",
                               "ori. err. norm median [deg]": "1.557",
                               "solve median [us]": "98765", "solve p99 [us]": "123457"})
        _, detail = parse_table(md.split("behind these cells", 1)[1], "robot | axis")
        z = next(r for r in detail if r[:3] == ["armB", "z", "hqp"])
        self.assertEqual((z[3], z[6]), ("1.235", "4321"))
        proc = run_report("--table", str(self.tmp))
        self.assertIn("| armB | 5 | hqp |", proc.stdout)
        self.assertIn("| 27.18 | 31.42 | 57.72 |", proc.stdout)

    def test_missing_hmpc_run(self):
        # hmpc on armA absent from the compare summary and from disk.
        shutil.rmtree(self.tmp / "armA" / "hmpc")

        def edit(top):
            top["runs"] = [r for r in top["runs"]
                           if not (r["robot"] == "armA" and r["controller"] == "hmpc")]

        self._edit_top(edit)
        proc = run_report(str(self.tmp))
        self.assertEqual(proc.returncode, 0, proc.stderr)
        md = (self.tmp / "report.md").read_text()
        _, rows = parse_table(md, "robot")
        row = next(r for r in rows if r[0] == "armA" and r[2] == "hmpc")
        self.assertIn("run missing", row[3])
        _, crow = parse_table(md, "robot | axis")
        for r in crow:
            if r[0] == "armA":
                self.assertEqual(r[3:7], ["n/a"] * 4)
        self.assertIn("overall: the statement holds in", md)
        self.assertFalse((self.tmp / "joints_armA.png").exists())
        self.assertTrue(png_ok(self.tmp / "joints_armB.png"))

    def test_without_matplotlib(self):
        proc = run_report(str(self.tmp), pre="import sys; sys.modules['matplotlib'] = None; ")
        self.assertEqual(proc.returncode, 0, proc.stderr)
        md = (self.tmp / "report.md").read_text()
        self.assertIn("matplotlib is not available", md)
        self.assertEqual(list(self.tmp.glob("*.png")), [])
        self.assertNotIn("](", md)
        _, rows = parse_table(md, "robot")
        self.assertEqual(len(rows), 6)

    def test_plant_not_recorded_and_differing_disturbances(self):
        def edit(top):
            for run in top["runs"]:
                if run["robot"] == "armB":
                    run["summary"]["disturbances"] = {"delay": False, "payload_kg": 2.0}

        self._edit_top(edit)
        proc = run_report(str(self.tmp))
        self.assertEqual(proc.returncode, 0, proc.stderr)
        head = header_of((self.tmp / "report.md").read_text())
        self.assertIn("Plant: not recorded in summary.json.", head)
        self.assertIn("Disturbances (differ between runs):", head)
        self.assertIn("- not recorded: armA/hmpc, armA/mpc, armA/hqp", head)
        self.assertIn("- payload 2 kg at the end effector: armB/hmpc, armB/mpc, armB/hqp", head)
        self.assertEqual(list(self.tmp.glob("torques_*.png")), [])

    def test_single_run_directory(self):
        run_dir = self.tmp / "armA" / "mpc"
        proc = run_report(str(run_dir))
        self.assertEqual(proc.returncode, 0, proc.stderr)
        md = (run_dir / "report.md").read_text()
        _, rows = parse_table(md, "robot")
        self.assertEqual([(r[0], r[2]) for r in rows], [("armA", "mpc")])
        self.assertIn("Not checked", md)
        self.assertTrue(png_ok(run_dir / "box_position_error.png"))


class Units(unittest.TestCase):
    def test_box_of_a_summary_block(self):
        block = {"median": 2.0, "p25": 1.0, "p75": 4.0, "p95": 6.0, "max": 9.0, "rms": 3.0,
                 "whisker_low": 0.5, "whisker_high": 8.0, "outliers": 2}
        b = report.box_of(block, 50, scale=1000.0)
        self.assertEqual((b["median"], b["iqr"], b["whisker_span"]), (2000.0, 3000.0, 7500.0))
        self.assertEqual((b["outliers"], b["n"]), (2, 50))
        self.assertIsNone(report.box_of(dict(block, p75=None), 50))
        self.assertIsNone(report.box_of(None, 50))
        # The dots: the finite samples beyond the whiskers; on a whisker within the
        # log's 9 printed digits is on it.
        np.testing.assert_array_equal(
            report.fliers([0.1, 0.5, 0.5 * (1 - 1e-10), 3.0, 8.0 * (1 + 1e-10), 8.5, np.nan],
                          {"whisker_low": 0.5, "whisker_high": 8.0}), [0.1, 8.5])
        self.assertEqual(report.fliers(None, block).size, 0)

    def test_read_log_fallback_paths(self):
        with tempfile.TemporaryDirectory() as d:
            path = Path(d) / "log.csv"
            path.write_text("t,phase,ep_x\n0.0,approach,1e-3\n0.1,approach,\n0.2,spiral,3e-3\n")
            log = report.read_log(path)
            self.assertEqual(list(log["phase"]), ["approach", "approach", "spiral"])
            np.testing.assert_array_equal(log["t"], [0.0, 0.1, 0.2])
            self.assertTrue(np.isnan(log["ep_x"][1]))
            self.assertEqual(log["ep_x"][2], 3e-3)
            path.write_text("t,ep_x\n")
            self.assertEqual(len(report.read_log(path)["t"]), 0)

    def test_describe_disturbances(self):
        self.assertEqual(report.describe_disturbances(None), "not recorded")
        off = {"delay": False, "noise_q_rad": 0.0, "noise_v_rad_s": 0.0, "model_error": 0.0,
               "payload_kg": 0.0, "seed": 3, "controller_informed": True}
        self.assertEqual(report.describe_disturbances(off), "none")
        self.assertEqual(
            report.describe_disturbances(dict(off, noise_v_rad_s=0.05)),
            "measured joint velocity noise std 0.05 rad/s; the controller is told the delay "
            "and noise (compensation, margins); seed 3")
        # Neither delay nor noise: whether the controller is informed does not matter.
        self.assertEqual(report.describe_disturbances(dict(off, payload_kg=1.5, friction=0.2)),
                         "payload 1.5 kg at the end effector; friction = 0.2")

    def test_log_scale_rule(self):
        def box(lo, hi):
            return {"whisker_low": lo, "p25": lo, "median": lo, "max": hi}

        self.assertFalse(report._use_log_scale([box(1.0, 50.0)]))
        self.assertTrue(report._use_log_scale([box(0.01, 5.0)]))


if __name__ == "__main__":
    unittest.main()
