"""hmpc design on both engines (docs/design.md, "Engines"): the same seed
gives the same ranking on the local pool and on Ray (a local single-node
cluster started by the test), and a worker process killed mid-search
(SIGKILL, found as the parent of a running `hmpc run`) loses no candidate:
every one has a result and the ranking equals the undisturbed run's."""
import os
import signal
import threading
import time
import unittest

import psutil

from design_common import temp_dir, tiny_args

import design
import design_engine as engine
from test_design_unit import dies_once, square


def kill_one_worker_when_busy(stop, killed, worker_pids):
    """SIGKILL the first engine worker seen running an evaluation (the
    parent of an `hmpc run` of design_eval's temporary folders)."""
    while not stop.is_set() and not killed:
        pids = set(worker_pids())
        for p in psutil.process_iter(["cmdline", "ppid"]):
            cmd = p.info["cmdline"] or []
            if len(cmd) > 1 and cmd[1] == "run" and any("hmpc_design_eval_" in c for c in cmd) \
                    and p.info["ppid"] in pids:
                try:
                    os.kill(p.info["ppid"], signal.SIGKILL)
                    killed.append(p.info["ppid"])
                except ProcessLookupError:
                    continue
                return
        time.sleep(0.02)


class Engines(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import tempfile
        cls.folder = tempfile.mkdtemp(prefix="hmpc_design_engines_")
        cls.args = tiny_args(cls.folder, budget=8, seeds=("3",))
        cls.ctx = design.prepare(cls.args)
        local = engine.LocalEngine(2)
        try:
            cls.local_records, _, _ = design.search_all(cls.ctx, cls.args, local, log=lambda m: None)
        finally:
            local.close()
        cls.local_ranking = design.ranking_of(cls.local_records)
        cls.ray = engine.RayEngine(workers=2, python_path=str(design.HERE),
                                   temp_dir=tempfile.mkdtemp(prefix="hmpc_ray_"))

    @classmethod
    def tearDownClass(cls):
        cls.ray.close()
        import shutil
        shutil.rmtree(cls.folder, ignore_errors=True)

    def every_candidate_has_a_result(self, records):
        allrec = [r for rs in records.values() for r in rs]
        self.assertEqual(len(allrec), 2 * self.args.budget)
        for r in allrec:
            self.assertIn(r["result"]["status"], ("scored", "rejected"), (r["id"], r["result"]))

    def test_the_search_scores_candidates(self):
        self.every_candidate_has_a_result(self.local_records)
        self.assertGreaterEqual(len(self.local_ranking), 2)

    def test_ray_gives_the_local_ranking(self):
        records, _, _ = design.search_all(self.ctx, self.args, self.ray, log=lambda m: None)
        self.every_candidate_has_a_result(records)
        self.assertEqual(design.ranking_of(records), self.local_ranking)

    def test_a_killed_ray_worker_loses_no_candidate(self):
        stop, killed = threading.Event(), []
        t = threading.Thread(target=kill_one_worker_when_busy, args=(stop, killed, self.ray.worker_pids))
        t.start()
        try:
            records, _, _ = design.search_all(self.ctx, self.args, self.ray, log=lambda m: None)
        finally:
            stop.set()
            t.join()
        self.assertEqual(len(killed), 1, "no Ray worker was seen running an evaluation")
        self.assertFalse(psutil.pid_exists(killed[0]) and psutil.Process(killed[0]).status() != "zombie")
        self.every_candidate_has_a_result(records)
        self.assertEqual(design.ranking_of(records), self.local_ranking)

    def test_a_killed_local_worker_loses_no_candidate(self):
        local = engine.LocalEngine(2)
        stop, killed = threading.Event(), []
        t = threading.Thread(target=kill_one_worker_when_busy, args=(stop, killed, local.worker_pids))
        t.start()
        try:
            records, _, _ = design.search_all(self.ctx, self.args, local, log=lambda m: None)
        finally:
            stop.set()
            t.join()
            local.close()
        self.assertEqual(len(killed), 1, "no pool worker was seen running an evaluation")
        self.every_candidate_has_a_result(records)
        self.assertEqual(design.ranking_of(records), self.local_ranking)

    def test_ray_engine_retries_and_keeps_order(self):
        d = temp_dir(self)
        jobs = [{"x": x, "marker": os.path.join(d, f"m{x}"), "die": x == 2} for x in range(6)]
        out = self.ray.map(dies_once, jobs, retries=1)
        self.assertTrue(os.path.exists(os.path.join(d, "m2")))
        self.assertEqual([o.value for o in out], [x * x for x in range(6)])
        self.assertEqual([o.value for o in self.ray.map(square, [{"x": 3}, {"x": 4}])], [9, 16])


if __name__ == "__main__":
    unittest.main()
