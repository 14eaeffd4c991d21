"""hmpc design's parts on their own: the catalogue's checks, the genotype's
decoding, the capsule checks against hmpc's own kinematics, the objective's
order, and the local engine's retries (docs/design.md)."""
import json
import os
import signal
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np
import psutil

from design_common import CATALOGUE, HMPC, ROOT, temp_dir

import design_engine as engine
import design_eval
import design_geometry as geo
import design_search as search
from design_space import InputError, Space, load_catalogue


def write(folder, name, text):
    p = Path(folder) / name
    p.write_text(text)
    return str(p)


class Catalogue(unittest.TestCase):
    def test_shipped_catalogue_loads(self):
        c = load_catalogue(CATALOGUE)
        self.assertEqual(c.kind("elbow").count, 4)
        self.assertAlmostEqual(c.kind("yaw").mass, 3.587 + 0.567)
        self.assertEqual([k.param for k in c.of_type("link")], [0.1, 0.2, 0.3])

    def bad(self, text, field, line=None, what=""):
        d = temp_dir(self)
        with self.assertRaises(InputError) as e:
            load_catalogue(write(d, "cat's \"file\".yaml", text))
        self.assertEqual(e.exception.field, field, str(e.exception))
        if line:
            self.assertEqual(e.exception.line, line, str(e.exception))
        self.assertIn(what, str(e.exception))
        self.assertIn("cat's \"file\".yaml", str(e.exception))
        self.assertEqual(len(str(e.exception).splitlines()), 1)

    def test_bad_catalogues_name_file_line_and_field(self):
        self.bad("modules:\n  yaw: {count: -1, mass: 4, cost: 1}\n", "modules.yaw.count", 2, "must be in")
        self.bad("modules:\n  ebow: {count: 1, mass: 4, cost: 1}\n", "modules.ebow", 2, "did you mean 'elbow'")
        self.bad("modules:\n  yaw: {count: 1.5, mass: 4, cost: 1}\n", "modules.yaw.count", 2, "whole number")
        self.bad("modules:\n  yaw: {count: many, mass: 4, cost: 1}\n", "modules.yaw.count", 2, "expected a number")
        self.bad("modules:\n  yaw: {count: .nan, mass: 4, cost: 1}\n", "modules.yaw.count", 2, "finite")
        self.bad("modules:\n  yaw: {count: 1e9, mass: 4, cost: 1}\n", "modules.yaw.count", 2, "must be in")
        self.bad("modules:\n  yaw: {count: 1, cost: 1}\n", "modules.yaw", 2, "'mass'")
        self.bad("modules:\n  yaw: {count: 0, mass: 4, cost: 1}\n", "modules", 2, "no active module")
        self.bad("modules:\n  yaw: {count: 1, mass: 4, cost: 1}\n  link: [{length: -0.1, count: 1, mass: 1, cost: 1}]\n",
                 "modules.link[0].length", 3)
        self.bad("modules:\n  yaw: {count: 1, mass: 4, cost: 1}\n  link: [{length: 0.1, count: 1, mass: 1, cost: 1},"
                 " {length: 0.1, count: 1, mass: 1, cost: 1}]\n", "modules.link[1].length", 3, "already")
        self.bad("modules: {yaw: {count: 1, mass: 4, cost: 1}}\nmounting: {position: {x: [1, -1]}}\n",
                 "mounting.position.x", 2, "above upper")
        self.bad("modules: {yaw: {count: 1, mass: 4, cost: 1}}\nhome: {range: 3}\n", "home.range", 2)
        self.bad("modules: {yaw: {count: 1, mass: 4, cost: 1}\n", "yaml")
        self.bad("", "yaml", None, "empty")
        self.bad("name: x\n", "modules", None, "missing")

    def test_missing_file_and_directory(self):
        d = temp_dir(self)
        with self.assertRaises(InputError) as e:
            load_catalogue(Path(d) / "none.yaml")
        self.assertIn("does not exist", str(e.exception))
        with self.assertRaises(InputError) as e:
            load_catalogue(d)
        self.assertIn("is a directory", str(e.exception))


class Genotype(unittest.TestCase):
    def test_decoding_is_deterministic_and_within_the_space(self):
        space = Space(load_catalogue(CATALOGUE), 4, 6)
        rng = np.random.default_rng(5)
        for _ in range(50):
            g = space.sample(rng)
            a, b = space.decode(*g), space.decode(*g)
            self.assertEqual(a, b)
            self.assertTrue(4 <= a.dof <= 6)
            self.assertEqual(len(a.home), a.dof)
            self.assertEqual(a.modules[-1][0], "end_effector")
            self.assertTrue(all(abs(q) <= 2.0 for q in a.home))
            self.assertIn(a.modules[0][0], ("yaw", "elbow"))
            self.assertEqual(a.modules[0][2], 0.0)  # the first module's twist is the mounting yaw's

    def test_catalogue_counts_reject(self):
        space = Space(load_catalogue(CATALOGUE), 4, 6)
        from design_space import Candidate
        c = Candidate([("elbow", 0.0, 0.0)] * 5 + [("end_effector", 0.189, 0.0)], [0.0] * 5, [0, 0, 0], [0, 0, 0])
        self.assertIn("needs 5 x elbow, the catalogue holds 4", space.over_catalogue(c))
        c.modules = c.modules[1:]
        self.assertEqual(space.over_catalogue(c), "")


class Geometry(unittest.TestCase):
    """The numpy FK of the mounted URDF against hmpc's own (hmpc robots)."""

    def robot_json(self, robot, d):
        out = Path(d) / "robots"
        subprocess.run([HMPC, "robots", str(robot), "--out", str(out)], check=True, capture_output=True)
        return json.loads(next(out.glob("*.json")).read_text())

    def test_fk_of_the_mounted_urdf_equals_hmpcs(self):
        d = temp_dir(self)
        cand = {"modules_yaml": "[yaw, {type: elbow, twist: 90}, {type: bend, angle: 45, twist: -90}, elbow, "
                                "{type: link, length: 0.2}, yaw, {end_effector: 0.189}]",
                "describe": "test", "home": [0.3, -0.7, 1.1, 0.4],
                "mount_xyz": [0.1, -0.2, 0.3], "mount_rpy": [0.4, -0.3, 1.2]}
        robot, chain = design_eval.build(cand, HMPC, d)
        info = self.robot_json(robot, d)
        ee = chain.ee_position(cand["home"])
        np.testing.assert_allclose(ee, info["chain_points"][-1], atol=1e-9)
        np.testing.assert_allclose(chain.frames(cand["home"])["base_link"][:3, 3], [0.1, -0.2, 0.3], atol=1e-12)

    def test_shipped_arms_at_home_pass_and_a_folded_arm_collides(self):
        d = temp_dir(self)
        import yaml
        for name in "ABCDE":
            spec = yaml.safe_load((ROOT / "robots" / f"{name}.yaml").read_text())
            mods = json.dumps(spec["modules"]).replace('"', "")
            cand = {"modules_yaml": mods, "describe": name, "home": spec["home"],
                    "mount_xyz": [0, 0, 0.3], "mount_rpy": [0, 0, 0]}
            _, chain = design_eval.build(cand, HMPC, Path(d))
            self.assertEqual(geo.home_problems(chain, spec["home"]), "", name)
        # Two elbows folded opposite ways: the second link comes back onto the base.
        cand = {"modules_yaml": "[yaw, elbow, {link: 0.3}, elbow, {link: 0.3}, elbow, {end_effector: 0.189}]",
                "describe": "folded", "home": [0, 2.7, -2.7, 0], "mount_xyz": [0, 0, 1.0], "mount_rpy": [0, 0, 0]}
        _, chain = design_eval.build(cand, HMPC, Path(d))
        self.assertIn("self-collision", geo.home_problems(chain, cand["home"]))
        # The same arm upright, hung low and tilted over: the floor.
        cand.update(home=[0, 0, 0, 0], mount_xyz=[0, 0, 0.0], mount_rpy=[1.5, 0, 0])
        _, chain = design_eval.build(cand, HMPC, Path(d))
        self.assertIn("floor contact", geo.home_problems(chain, cand["home"]))

    def test_segment_distance(self):
        z = np.zeros(3)
        self.assertAlmostEqual(geo.segment_distance(z, np.array([1., 0, 0]), np.array([0.5, 1, 0]),
                                                    np.array([0.5, 2, 0])), 1.0)
        self.assertAlmostEqual(geo.segment_distance(z, np.array([1., 0, 0]), np.array([2., 0, 1]),
                                                    np.array([3., 0, 1])), 2 ** 0.5)
        self.assertAlmostEqual(geo.segment_distance(z, np.array([1., 0, 0]), np.array([0.5, -1, 0.3]),
                                                    np.array([0.5, 1, 0.3])), 0.3)


class Objective(unittest.TestCase):
    def run_(self, completed=True, error=0.01, oracle=0.0, margin=0.3, vuse=0.5, torque=None, skipped=False):
        if skipped:
            return {"skipped": True, "completed": False}
        return {"skipped": False, "completed": completed, "error": error, "oracle_error": oracle,
                "position_margin": margin, "velocity_use": vuse, "torque_ratio": torque}

    def test_one_failed_run_costs_more_than_any_other_difference(self):
        best_failing = {"status": "scored", "runs": [self.run_(), self.run_(False, 1.0001, 1.0001, 0.5, 0.0)]}
        worst_completing = {"status": "scored", "runs": [self.run_(True, 1.0, 0.0, 0.0, 1.0)] * 2}
        a, _ = search.score(best_failing, (1, 1, 1), (1, 1, 1), "kinematic")
        b, _ = search.score(worst_completing, (1, 1, 1), (1, 1, 1), "mujoco")
        self.assertLess(b, a)
        # Every term at its cap beside one failure, against two failures with nothing else.
        worst_one_failure = {"status": "scored", "runs": [self.run_(True, 1.0, 0.0, 0.0, 3.0, 99),
                                                          self.run_(False, 99, 0, 0, 9, 99)]}
        best_two = {"status": "scored", "runs": [self.run_(False, 1.0001, None, 0.5, 0.0)] * 2}
        self.assertLess(search.score(worst_one_failure, (9, 9, 9), (1, 1, 1), "mujoco")[0],
                        search.score(best_two, (0, 0, 0), (1, 1, 1), "kinematic")[0])
        best_skipped = {"status": "scored", "runs": [self.run_(False, 1.0001, None, 0.5, 0.0), self.run_(skipped=True)]}
        self.assertLess(search.score(worst_one_failure, (9, 9, 9), (1, 1, 1), "mujoco")[0],
                        search.score(best_skipped, (0, 0, 0), (1, 1, 1), "kinematic")[0])

    def test_terms_and_tie_breakers(self):
        r = {"status": "scored", "runs": [self.run_(True, 0.2, 0.05, 0.25, 0.5)]}
        J, t = search.score(r, (5, 20.0, 1000.0), (10, 40.0, 2000.0), "kinematic")
        self.assertAlmostEqual(t["error"], 0.2)
        self.assertAlmostEqual(t["oracle_gap"], 0.15)
        self.assertAlmostEqual(t["limits"], 0.5)
        self.assertAlmostEqual(t["tie"], 0.5)
        self.assertAlmostEqual(J, 0.2 + 0.15 + 0.25 + 0.0005)
        lighter, _ = search.score(r, (5, 10.0, 1000.0), (10, 40.0, 2000.0), "kinematic")
        self.assertLess(lighter, J)

    def test_not_scored(self):
        self.assertEqual(search.score({"status": "rejected", "runs": []}, (1, 1, 1), (1, 1, 1), "kinematic"),
                         (None, None))
        self.assertEqual(search.score({"status": "failed", "runs": []}, (1, 1, 1), (1, 1, 1), "kinematic"),
                         (None, None))


# Jobs for the engine tests (module level: the pool's workers import them).
def square(job):
    return job["x"] ** 2


def dies_once(job):
    """SIGKILLs its own worker the first time it runs (a marker file says so)."""
    marker = Path(job["marker"])
    if job.get("die") and not marker.exists():
        marker.write_text("died")
        os.kill(os.getpid(), signal.SIGKILL)
    return job["x"] ** 2


def always_dies(job):
    os.kill(os.getpid(), signal.SIGKILL)


def raises(job):
    if job["x"] == 2:
        raise ValueError("two is bad")
    if job["x"] == 3:
        raise engine.Transient("flaky")
    return job["x"]


class LocalEngine(unittest.TestCase):
    def setUp(self):
        self.e = engine.LocalEngine(2)
        self.addCleanup(self.e.close)

    def test_results_in_job_order(self):
        out = self.e.map(square, [{"x": x} for x in range(9)])
        self.assertEqual([o.value for o in out], [x * x for x in range(9)])
        self.assertTrue(all(o.ok and o.attempts == 1 for o in out))

    def test_a_killed_worker_is_retried_and_its_job_not_lost(self):
        d = temp_dir(self)
        jobs = [{"x": x, "marker": str(Path(d) / f"m{x}"), "die": x == 4} for x in range(8)]
        out = self.e.map(dies_once, jobs, retries=1)
        self.assertTrue((Path(d) / "m4").exists())
        self.assertEqual([o.value for o in out], [x * x for x in range(8)])
        self.assertEqual(out[4].attempts, 2)

    def test_a_job_that_always_kills_its_worker_fails_with_its_reason(self):
        out = self.e.map(always_dies, [{"x": 0}], retries=1)
        self.assertFalse(out[0].ok)
        self.assertIn("gave up after 2 attempts", out[0].error)

    def test_errors_final_and_transient(self):
        out = self.e.map(raises, [{"x": x} for x in range(5)], retries=2)
        self.assertEqual(out[2].error, "ValueError: two is bad")
        self.assertEqual(out[2].attempts, 1)
        self.assertFalse(out[3].ok)
        self.assertEqual(out[3].attempts, 3)
        self.assertEqual([out[i].value for i in (0, 1, 4)], [0, 1, 4])

    def test_workers_die_with_their_driver(self):
        # A driver SIGKILLed mid-map (no handler runs) takes its pool workers
        # with it (PR_SET_PDEATHSIG), instead of leaving them waiting forever.
        code = ("import sys; sys.path.insert(0, %r); import design_engine as e, test_design_unit as t; "
                "eng = e.LocalEngine(2); eng.map(t.square, [{'x': 1}, {'x': 2}]); "
                "print(*eng.worker_pids(), flush=True); eng.map(t.sleeps, [{'x': 9}] * 4)"
                % str(Path(__file__).parent))
        p = subprocess.Popen([sys.executable, "-c", code], cwd=Path(__file__).parent, stdout=subprocess.PIPE,
                             text=True, env=dict(os.environ, PYTHONPATH=str(ROOT / "python")))
        workers = [psutil.Process(int(w)) for w in p.stdout.readline().split()]
        self.assertEqual(len(workers), 2)
        p.kill()
        p.wait()
        gone, alive = psutil.wait_procs(workers, timeout=20)
        self.assertFalse(alive, "a worker outlived its driver")


def sleeps(job):
    import time
    time.sleep(job["x"])
    return job["x"]


class StaleStaging(unittest.TestCase):
    """A search killed by SIGKILL leaves its staging folder; the next one
    into the same --out removes it when its owner is gone, and nothing else."""

    def test_only_the_folders_of_dead_owners_on_this_host_are_removed(self):
        import design
        import socket
        d = Path(temp_dir(self))
        out = d / "out"
        host = socket.gethostname()
        dead = subprocess.Popen(["true"])
        dead.wait()
        stale = d / f".out.partial-{host}-{dead.pid}-ab3_x9zq"
        (stale / "best").mkdir(parents=True)
        (stale / "best" / "robot.yaml").write_text("x")
        live = d / f".out.partial-{host}-{os.getpid()}-livelive"          # this process: alive
        other_host = d / f".out.partial-{host}x-{dead.pid}-otherhst"     # another machine's
        legacy = d / ".out.partial-3j6odmqk"                             # no owner in the name
        other_out = d / f".other.partial-{host}-{dead.pid}-otherout"     # another --out's
        for f in (live, other_host, legacy, other_out):
            f.mkdir()
        a_file = d / f".out.partial-{host}-{dead.pid}-justfile"
        a_file.write_text("")
        # A pid reused by a process that started after the folder: not its owner.
        later = subprocess.Popen(["sleep", "30"])
        self.addCleanup(later.kill)
        reused = d / f".out.partial-{host}-{later.pid}-reusedpd"
        reused.mkdir()
        old = psutil.Process(later.pid).create_time() - 60
        os.utime(reused, (old, old))
        log = []
        removed = design.remove_stale_staging(out, log=log.append)
        self.assertEqual(sorted(removed), sorted([stale, reused]))
        self.assertFalse(stale.exists() or reused.exists())
        for f in (live, other_host, legacy, other_out, a_file):
            self.assertTrue(f.exists(), f)
        self.assertEqual(len(log), 2)
        self.assertIn(str(dead.pid), " ".join(log))
        # The prefix a search names its own staging folder with parses back to it.
        self.assertTrue(design.staging_prefix(out).startswith(f".out.partial-{host}-{os.getpid()}-"))


class Docs(unittest.TestCase):
    def test_ranking_json_is_one_candidate_per_line(self):
        # The same JSON as an indented dump, each candidate on its own line.
        import design_report
        cands = [{"id": f"cma-s1-{i:05d}", "score": 0.1 * i + 1e-17, "runs": [{"x": [1.5, None]}]}
                 for i in range(3)]
        ranking = {"objective": {"formula": "J"}, "info": {"seeds": [1, 2]}, "candidates": cands}
        text = design_report.ranking_json_text(ranking)
        self.assertEqual(json.loads(text), ranking)
        lines = text.splitlines()
        for c in cands:
            self.assertEqual(sum(1 for line in lines if c["id"] in line), 1)
        self.assertEqual(json.loads(design_report.ranking_json_text(dict(ranking, candidates=[]))),
                         dict(ranking, candidates=[]))

    def test_the_asked_check_says_when_the_search_lost(self):
        import design_report as r

        def best(J, done=True):
            return {"J": J, "best_completed": done}
        info = {"dof": [4, 6], "budget": 200}
        won = {("cma", 1): best(0.1), ("random", 1): best(0.2), ("cma", 2): best(0.1), ("random", 2): best(0.3),
               ("cma", 3): best(0.1), ("random", 3): best(None)}
        text = r._asked_md(won, info, [1, 2, 3], ["cma", "random"])[0]
        self.assertIn("as asked", text)
        self.assertIn("beat the best random arm on every seed", text)
        self.assertNotIn("did not", text)
        lost = {**won, ("random", 2): best(0.05), ("cma", 3): best(0.01, done=False)}
        text = r._asked_md(lost, dict(info, budget=84), [1, 2, 3], ["cma", "random"])[0]
        self.assertIn("not the asked run** (budget differs)", text)
        self.assertIn("On seed 2 it did not", text)
        self.assertIn("On seed 3 it did not**: CatCMAwM's best J 0.0100 (it did not complete every run)", text)
        self.assertIn("did not beat the best random arm on every seed** (2 of 3 not)", text)

    def test_measured_is_generated(self):
        # docs/design.md's Measured section is the report of the committed
        # search, never typed: regenerate it with the command in its mark.
        import design_report
        command = ".venv/bin/python python/design_report.py --markdown results/design_spiral"
        begin, end = f"<!-- table: {command} -->\n", "<!-- end of table -->"
        doc = (ROOT / "docs" / "design.md").read_text()
        self.assertIn(begin, doc)
        b = doc.index(begin) + len(begin)
        e = doc.index(end, b)
        cwd = os.getcwd()
        os.chdir(ROOT)
        try:
            text = design_report.measured_markdown("results/design_spiral")
        finally:
            os.chdir(cwd)
        self.assertEqual(doc[b:e], text, f"regenerate docs/design.md's Measured section with `{command}`")


if __name__ == "__main__":
    unittest.main()
