"""The house's rules, checked on the tree and shown to fail on a bad one:
the layers' include order and no include cycle (scripts/check_layers.py),
every relative link of the docs resolving (scripts/check_links.py), and no
function in src/ or apps/ longer than LONGEST lines (lizard)."""
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PY = sys.executable
LONGEST = 120  # lines of a function, signature to closing brace


def run(*args):
    return subprocess.run([PY, *map(str, args)], cwd=ROOT, capture_output=True, text=True)


class Layers(unittest.TestCase):
    def test_the_tree_keeps_its_layers(self):
        r = run(ROOT / "scripts/check_layers.py")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("0 violations", r.stdout)

    def test_an_upward_include_a_private_header_and_a_cycle_are_found(self):
        with tempfile.TemporaryDirectory() as d:
            root = Path(d)
            for rel, text in {
                "include/hmpc/robot/a.hpp": '#include "hmpc/control/b.hpp"\n',
                "include/hmpc/control/b.hpp": '#include "hmpc/control/c.hpp"\n',
                "include/hmpc/control/c.hpp": '#include "hmpc/control/b.hpp"\n',
                "src/sim/s.cpp": '#include "robot/private.hpp"\n#include <vector>\n',
                "src/robot/private.hpp": "\n",
            }.items():
                (root / rel).parent.mkdir(parents=True, exist_ok=True)
                (root / rel).write_text(text)
            r = run(ROOT / "scripts/check_layers.py", "--root", root)
            self.assertEqual(r.returncode, 1, r.stdout)
            self.assertIn("include/hmpc/robot/a.hpp:1: robot includes control", r.stdout)
            self.assertIn("src/sim/s.cpp:1: sim includes robot's private header", r.stdout)
            self.assertIn("include cycle: hmpc/control/b.hpp -> hmpc/control/c.hpp -> "
                          "hmpc/control/b.hpp", r.stdout)
            self.assertIn("3 violations", r.stdout)


class Links(unittest.TestCase):
    def test_every_relative_link_of_the_docs_resolves(self):
        r = run(ROOT / "scripts/check_links.py")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)


class FunctionLength(unittest.TestCase):
    def lizard(self, *paths):
        return run("-m", "lizard", "-l", "cpp", "-L", LONGEST, "-C", 100000, "-a", 100, "-w",
                   *paths)

    def test_no_function_in_src_or_apps_is_longer_than_the_limit(self):
        r = self.lizard(ROOT / "src", ROOT / "apps")
        self.assertEqual(r.stdout.strip(), "", f"functions over {LONGEST} lines:\n{r.stdout}")

    def test_a_long_function_is_found(self):
        with tempfile.TemporaryDirectory() as d:
            body = "".join(f"  x += {i};\n" for i in range(LONGEST + 5))
            (Path(d) / "long.cpp").write_text(f"int f() {{\n  int x = 0;\n{body}  return x;\n}}\n")
            r = self.lizard(d)
            self.assertIn("f has", r.stdout)


if __name__ == "__main__":
    unittest.main()
