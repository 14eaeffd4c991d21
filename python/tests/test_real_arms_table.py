"""python/real_arms_table.py on fabricated compare directories: cells, the
column order (shipped settings first, then the margin off), a missing run."""
import json
import sys
import tempfile
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import real_arms_table  # noqa: E402


def summary(done, median, mx, pos=0, vel=0):
    return {"completed": done,
            "position_error_m": {"norm": {"median": median, "max": mx}},
            "joint_limit_violations": {"position": pos, "velocity": vel}}


def write(d, runs):
    d.mkdir(parents=True)
    (d / "summary.json").write_text(json.dumps(
        {"runs": [{"robot": r, "controller": c, "summary": s} for r, c, s in runs]}))


class RealArmsTable(unittest.TestCase):
    def test_cells_and_columns(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp)
            for task in ("spiral", "square"):
                write(out / task, [("ur3", "hmpc", summary(True, 1e-5, 2e-3)),
                                   ("ur3", "hqp", summary(False, 5e-4, 5e-2, pos=3))])
                write(out / f"{task}_off", [("ur3", "hmpc", summary(True, 2e-5, 1e-3))])
            md = real_arms_table.table(out, "spiral").splitlines()
        self.assertIn("hmpc | hmpc (margin off) | hqp | hqp (margin off)", md[2])
        cells = [c.strip() for c in md[4].strip("|").split("|")]
        self.assertEqual(cells[0], "ur3")
        self.assertEqual(cells[1], "yes 0.010 / 2.000")
        self.assertEqual(cells[2], "yes 0.020 / 1.000")
        self.assertEqual(cells[3], "**no** 0.500 / 50.000, 3 violations")
        self.assertEqual(cells[4], "-")

    def test_oracle_column_and_the_bar(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp)
            write(out / "spiral", [("ur3", "hmpc", summary(True, 3e-4, 2e-3)),
                                   ("ur3", "oracle", summary(True, 1e-4, 1e-3)),
                                   ("so100", "hmpc", summary(True, 5e-4, 2e-3)),
                                   ("so100", "oracle", summary(True, 1e-9, 1e-3)),
                                   ("ur5", "hmpc", summary(True, 5e-5, 2e-3))])
            write(out / "spiral_off", [])
            md = real_arms_table.table(out, "spiral").splitlines()
        self.assertIn("hmpc | hmpc (margin off) | oracle | hmpc meets", md[2])
        rows = {l.split("|")[1].strip(): [c.strip() for c in l.strip("|").split("|")]
                for l in md[4:]}
        self.assertEqual(rows["ur3"][3], "yes 0.1 / 1")
        self.assertEqual(rows["ur3"][4], "**no**")   # 0.3 mm: above 2x 0.1 mm and above 0.1 mm
        self.assertEqual(rows["so100"][4], "**no**")
        self.assertEqual(rows["ur5"][3], "-")        # no oracle run
        self.assertEqual(rows["ur5"][4], "-")

    def test_usage_without_arguments(self):
        self.assertEqual(real_arms_table.main(["real_arms_table.py"]), 2)


if __name__ == "__main__":
    unittest.main()
