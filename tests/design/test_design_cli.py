"""`hmpc design` as a user runs it (docs/design.md): its outputs, its exit
statuses on bad input (2, one line naming the file or flag and the field),
on SIGINT / SIGTERM mid-search (130 / 143, no output left), when the CLI
itself dies (the search stops, no output left), and after a SIGKILL (the
next search removes the staging folder left behind)."""
import json
import os
import signal
import subprocess
import time
import unittest

import psutil
from pathlib import Path

from design_common import CATALOGUE, HMPC, ROOT, short_task, temp_dir


def design(*args, **kw):
    return subprocess.run([HMPC, "design", *args], capture_output=True, text=True, cwd=ROOT, **kw)


class Cli(unittest.TestCase):
    def tiny(self, d, *extra, **flags):
        """A tiny search's flags; keyword arguments replace one (budget="40")."""
        f = {"task": short_task(d), "speeds": "1,3", "modules": CATALOGUE, "dof": "4..5", "budget": "4",
             "seed": "2", "population": "4", "workers": "2", "out": str(Path(d) / "out")}
        f.update(flags)
        return [x for k, v in f.items() for x in (f"--{k}", v)] + list(extra)

    def test_help_lists_the_flags(self):
        p = design("--help")
        self.assertEqual(p.returncode, 0)
        for flag in ("--task", "--modules", "--dof", "--budget", "--seed", "--engine", "--plant", "--servo"):
            self.assertIn(flag, p.stdout)

    def test_a_search_writes_the_ranking_and_the_best_arms(self):
        d = temp_dir(self)
        p = design(*self.tiny(d, "--top", "1"))
        self.assertEqual(p.returncode, 0, p.stderr)
        out = Path(d) / "out"
        for f in ("ranking.md", "ranking.json", "search.json", "convergence.png"):
            self.assertTrue((out / f).is_file(), f)
        r = json.loads((out / "ranking.json").read_text())
        self.assertEqual(len(r["candidates"]), 8)  # budget 4 x (cma, random)
        for c in r["candidates"]:
            self.assertIn(c["status"], ("scored", "rejected"))
            self.assertTrue(c["status"] == "scored" or c["reason"])
        best = [c for c in r["candidates"] if c["rank"] == 1][0]
        folder = out / "best" / f"rank1_{best['id']}"
        for f in ("robot.yaml", "robot.urdf", "robots/robot.png", "robots/robot.urdf",
                  "run_short_spiral_x1/tracking.png", "run_short_spiral_x3/summary.json"):
            self.assertTrue((folder / f).is_file(), f)
        # The exported arm runs as it was scored.
        p = subprocess.run([HMPC, "run", "--robot", str(folder / "robot.yaml"), "--task", short_task(d),
                            "--speed", "3", "--out", str(Path(d) / "again")], capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        again = json.loads((Path(d) / "again" / "summary.json").read_text())
        scored = [x for x in best["runs"] if x["speed"] == 3][0]
        if not scored["skipped"]:
            self.assertEqual(again["completed"], scored["completed"])
            self.assertAlmostEqual(again["phases"][0]["max_high_position_error_m"] / 0.01, scored["error"],
                                   places=12)
        self.assertIn("| rank |", (out / "ranking.md").read_text())
        self.assertFalse(list(Path(d).glob(".out.partial-*")))

    def refused(self, args, *expect):
        p = design(*args)
        self.assertEqual(p.returncode, 2, p.stdout + p.stderr)
        lines = [l for l in p.stderr.splitlines() if l.strip()]
        # One line; a flag the command line parser refuses gets hmpc's usual hint after it.
        self.assertEqual(len([l for l in lines if l != "Run with --help for more information."]), 1,
                         p.stderr)
        for e in expect:
            self.assertIn(e, lines[0])
        return lines[0]

    def test_bad_input_is_exit_2_with_one_line(self):
        d = temp_dir(self)
        cat = Path(d) / "it's a \"cat\".yaml"
        cat.write_text("modules:\n  yaw: {count: -2, mass: 4, cost: 1}\n")
        self.refused(self.tiny(d, modules=str(cat)), str(cat) + ":2", "modules.yaw.count")
        cat.write_text("modules:\n  wrist: {count: 2, mass: 4, cost: 1}\n")
        self.refused(self.tiny(d, modules=str(cat)), "modules.wrist", "unknown key")
        cat.write_text("modules:\n  yaw: {count: 2, mass: 4, cost: 1}\n")
        self.refused(self.tiny(d, modules=str(cat)), "--dof asks for at least 4")
        self.refused(self.tiny(d, budget="1000000000000"), "--budget")
        self.refused(self.tiny(d, budget="lots"), "--budget")
        self.refused(self.tiny(d, dof="6..3"), "--dof")
        self.refused(self.tiny(d, speeds="1,0"), "--speeds")
        self.refused(self.tiny(d, engine="spark"), "--engine")
        self.refused(self.tiny(d, task=str(Path(d) / "none.yaml")), "none.yaml", "does not exist")
        bad_task = Path(d) / "bad task.yaml"
        bad_task.write_text("name: x\nspiral: {radius: -1, pitch: 0, turns: 1, duration: 2}\n")
        self.refused(self.tiny(d, task=str(bad_task)), "bad task.yaml", "radius")
        (Path(d) / "file").write_text("")
        self.refused(self.tiny(d, out=str(Path(d) / "file")), "--out", "not a directory")
        self.assertFalse((Path(d) / "out").exists())

    def test_servo_only_when_hmpc_run_has_it(self):
        d = temp_dir(self)
        has = "--servo" in subprocess.run([HMPC, "run", "--help"], capture_output=True, text=True).stdout
        if has:
            self.skipTest("this hmpc run has --servo: it is passed through")
        self.refused(self.tiny(d, "--servo", "module"), "--servo", "no --servo option")

    def stopped_by(self, sig):
        d = temp_dir(self)
        p = subprocess.Popen([HMPC, "design", *self.tiny(d, budget="40")], cwd=ROOT, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        # Mid-search: once the first generation is under way.
        line = p.stdout.readline() if sig == signal.SIGTERM else ""
        if not line:
            time.sleep(4)
        helpers = psutil.Process(p.pid).children(recursive=True)
        self.assertTrue(helpers, "nothing was running")
        p.send_signal(sig)
        _, err = p.communicate(timeout=120)
        self.assertEqual(p.returncode, 128 + sig, err)
        self.assertIn("no output written", err)
        self.assertFalse((Path(d) / "out").exists())
        self.assertEqual(sorted(x.name for x in Path(d).iterdir()), ["short_spiral.yaml"])
        time.sleep(0.5)
        alive = [h for h in helpers if h.is_running() and h.status() != psutil.STATUS_ZOMBIE]
        self.assertFalse(alive, "a helper outlived it")

    def mid_search(self, d, tmp):
        """An `hmpc design` of 40 candidates, with TMPDIR=tmp, once its first
        generation is done: (the Popen, its design.py process, every helper
        process)."""
        p = subprocess.Popen([HMPC, "design", *self.tiny(d, budget="40")], cwd=ROOT, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=dict(os.environ, TMPDIR=tmp))
        self.assertIn("candidates", p.stdout.readline())
        helpers = psutil.Process(p.pid).children(recursive=True)
        driver = [h for h in helpers if "design.py" in " ".join(h.cmdline())]
        self.assertEqual(len(driver), 1, helpers)
        return p, driver[0], helpers

    def test_the_search_stops_when_hmpc_design_dies(self):
        # SIGKILL, or a SIGHUP that the CLI does not catch: the script is
        # told (PR_SET_PDEATHSIG) and stops as on SIGTERM, leaving nothing.
        for sig in (signal.SIGKILL, signal.SIGHUP):
            d, tmp = temp_dir(self), temp_dir(self)
            p, driver, helpers = self.mid_search(d, tmp)
            p.send_signal(sig)
            p.communicate(timeout=120)
            self.assertEqual(p.returncode, -sig)
            driver.wait(timeout=120)   # not our child: its status is not ours to read
            self.assertEqual(sorted(x.name for x in Path(d).iterdir()), ["short_spiral.yaml"],
                             signal.Signals(sig).name)
            _, alive = psutil.wait_procs(helpers, timeout=10)
            self.assertFalse([h for h in alive if h.status() != psutil.STATUS_ZOMBIE], "a helper outlived it")
            # The workers killed mid-evaluation left no folder in TMPDIR.
            self.assertEqual(list(Path(tmp).iterdir()), [], signal.Signals(sig).name)

    def test_a_sigkilled_search_leaves_its_staging_folder_to_the_next(self):
        # SIGKILL of the script itself: no handler runs, its staging folder
        # stays; its workers and runs die with it; the next search into the
        # same --out removes the folder (its owner is gone).
        d, tmp = temp_dir(self), temp_dir(self)
        p, driver, helpers = self.mid_search(d, tmp)
        driver.kill()
        p.communicate(timeout=120)
        _, alive = psutil.wait_procs(helpers, timeout=20)
        self.assertFalse([h for h in alive if h.status() != psutil.STATUS_ZOMBIE], "a helper outlived it")
        left = list(Path(d).glob(".out.partial-*"))
        self.assertEqual(len(left), 1)
        self.assertIn(f"-{driver.pid}-", left[0].name)
        q = design(*self.tiny(d))
        self.assertEqual(q.returncode, 0, q.stderr)
        self.assertIn(f"removed {left[0]}", q.stdout)
        self.assertFalse(list(Path(d).glob(".out.partial-*")))
        self.assertTrue((Path(d) / "out" / "ranking.json").is_file())
        self.assertFalse((Path(d) / "out" / "scratch").exists())
        self.assertEqual(list(Path(tmp).iterdir()), [])

    def test_sigint_mid_search_leaves_no_output(self):
        self.stopped_by(signal.SIGINT)

    def test_sigterm_mid_search_leaves_no_output(self):
        self.stopped_by(signal.SIGTERM)


if __name__ == "__main__":
    unittest.main()
