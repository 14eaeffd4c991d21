"""python/tune_table.py on a fabricated tune.json: geometric means, counts."""
import json
import math
import sys
import tempfile
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import tune_table  # noqa: E402


def case(h, lo, done=True, viol=0):
    return {"case": "r/t", "completed": done, "violations": viol, "high_median_m": h,
            "high_max_m": h, "low_median_rad": lo, "low_bound_rad": 1.0}


class TuneTable(unittest.TestCase):
    def test_geometric_means_and_counts(self):
        j = {"training": {"start_cases": [case(1e-6, 0.01), case(4e-6, 0.04, done=False)],
                          "tuned_cases": [case(1e-7, 0.01)]},
             "holdout": {"start_cases": [case(1e-5, 0.1, viol=2)], "tuned_cases": []}}
        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "tune.json"
            p.write_text(json.dumps(j))
            rows = [tune_table.parse(f"a={p}:start"), tune_table.parse(f"b={p}")]
        md = tune_table.table(rows).splitlines()
        a = [c.strip() for c in md[2].strip("|").split("|")]
        b = [c.strip() for c in md[3].strip("|").split("|")]
        self.assertEqual(a[1], "2")  # sqrt(1 * 4) um
        self.assertEqual(a[2], f"{math.degrees(0.02):.3g}")
        self.assertEqual(a[3:5], ["1/2", "0"])
        self.assertEqual(a[5:9], ["10", f"{math.degrees(0.1):.3g}", "1/1", "1"])
        self.assertEqual(b[1], "0.1")
        self.assertEqual(b[5:9], ["-"] * 4)

    def test_usage_without_arguments(self):
        self.assertEqual(tune_table.main([]), 2)


if __name__ == "__main__":
    unittest.main()
