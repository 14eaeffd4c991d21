"""A generic parallel map with retries, on a local process pool or a Ray
cluster: the engine of `hmpc design` (docs/design.md, "Engines"), usable by
any driver that maps one picklable function over independent jobs (a sweep
of random arms, a tuning budget).

    engine = make_engine("local", workers=2)        # or "ray" [address]
    outcomes = engine.map(fn, jobs, retries=2)      # one Outcome per job, in job order
    engine.close()

Contract:
  * `fn(job)` runs in another process (a pool worker, or a Ray task); it
    must be importable there by module and name (a module-level function),
    and its result picklable.
  * Each job ends as exactly one Outcome: `ok` with `value`, or not `ok`
    with `error` (text) after 1 + retries attempts. A job is never dropped.
  * A job is retried when its worker process dies (killed by a signal, out
    of memory) or when `fn` raises Transient. Any other exception is the
    job's final error: it would fail the same way again.
  * Outcomes come back in job order whatever the order of completion, so a
    driver that sorts its results by job gets the same answer from every
    engine and every number of workers (given a deterministic `fn`).
  * `stop()` (from a signal handler's thread or another) makes `map` raise
    Stopped after cancelling what is queued and terminating what runs.
"""
from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import multiprocessing
import os
import signal
import threading


class Transient(Exception):
    """Raised by a job's function for a failure worth another attempt (its
    helper process was killed, say): the engine retries it."""


class Stopped(Exception):
    """map() was stopped (stop() called, e.g. on SIGINT/SIGTERM)."""


@dataclasses.dataclass
class Outcome:
    ok: bool
    value: object = None
    error: str = ""
    attempts: int = 0      # how many times the job was started (1 = no retry)


def _init_worker(driver_pid=None):
    # A pool worker leaves SIGINT to its driver, which stops the pool (a
    # Ctrl-C reaches the whole process group).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # It dies with its driver, even a SIGKILLed one (PR_SET_PDEATHSIG; the
    # pool starts workers from the driver's main thread), instead of waiting
    # for work forever; a driver already gone is the same.
    import ctypes
    ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)
    if driver_pid is not None and os.getppid() != driver_pid:
        os._exit(1)


class LocalEngine:
    """A process pool on this machine (`workers` processes, spawned fresh:
    no state of the driver leaks into them). A pool broken by a dead worker
    is replaced; the jobs it was running are retried, each counting one
    attempt. At most `workers` jobs are in flight, so a broken pool costs
    only the jobs that were running."""

    name = "local"

    def __init__(self, workers=None):
        self.workers = max(1, workers or os.cpu_count() or 1)
        self._ctx = multiprocessing.get_context("spawn")
        self._pool = None
        self._stop = threading.Event()

    def _new_pool(self):
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
        self._pool = cf.ProcessPoolExecutor(self.workers, mp_context=self._ctx,
                                            initializer=_init_worker, initargs=(os.getpid(),))

    def worker_pids(self):
        """PIDs of the pool's worker processes (for tests that kill one)."""
        return [p.pid for p in (self._pool._processes or {}).values()] if self._pool else []

    def map(self, fn, jobs, retries=2, on_done=None):
        jobs = list(jobs)
        out = [None] * len(jobs)
        attempts = [0] * len(jobs)
        todo = list(range(len(jobs)))[::-1]   # a stack: pop() gives job order
        running = {}
        if self._pool is None:
            self._new_pool()
        while todo or running:
            if self._stop.is_set():
                self._terminate()
                raise Stopped()
            while todo and len(running) < self.workers:
                i = todo.pop()
                attempts[i] += 1
                try:
                    running[self._pool.submit(fn, jobs[i])] = i
                except cf.BrokenExecutor:
                    attempts[i] -= 1
                    todo.append(i)
                    self._new_pool()
                    break
            done, _ = cf.wait(running, timeout=0.2, return_when=cf.FIRST_COMPLETED)
            broken = False
            for f in done:
                i = running.pop(f)
                try:
                    value = f.result()
                    out[i] = Outcome(True, value, "", attempts[i])
                except cf.process.BrokenProcessPool as e:
                    broken = True
                    self._retry_or_fail(i, f"worker process died ({e})", attempts, retries, todo, out)
                except Transient as e:
                    self._retry_or_fail(i, str(e), attempts, retries, todo, out)
                except Exception as e:  # the job's own, final error
                    out[i] = Outcome(False, None, f"{type(e).__name__}: {e}", attempts[i])
                if out[i] is not None and on_done:
                    on_done(i, out[i])
            if broken:
                # Every job still running on the broken pool fails with it:
                # collect them, then start a fresh pool.
                for f in list(running):
                    i = running.pop(f)
                    self._retry_or_fail(i, "worker pool broken by another job's worker", attempts,
                                        retries, todo, out)
                    if out[i] is not None and on_done:
                        on_done(i, out[i])
                self._new_pool()
        return out

    @staticmethod
    def _retry_or_fail(i, why, attempts, retries, todo, out):
        if attempts[i] <= retries:
            todo.append(i)
        else:
            out[i] = Outcome(False, None, f"gave up after {attempts[i]} attempts: {why}", attempts[i])

    def stop(self):
        self._stop.set()

    def _terminate(self):
        if self._pool is None:
            return
        procs = list((self._pool._processes or {}).values())
        for p in procs:
            if p.is_alive():
                p.terminate()
        self._pool.shutdown(wait=True, cancel_futures=True)
        self._pool = None

    def close(self):
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class RayEngine:
    """Ray tasks: each job one task (num_cpus=1), on the cluster at `address`
    (None: the one `ray start` runs on this machine, else a new local
    single-node cluster of `workers` CPUs, shut down by close()). Ray
    retries a task whose worker died (max_retries) and one whose function
    raised Transient (retry_exceptions); `python_path` is put on the
    workers' PYTHONPATH (every node must have it, as the same path)."""

    name = "ray"

    def __init__(self, address=None, workers=None, python_path=None, temp_dir=None):
        import ray  # imported here: the local engine needs no Ray
        self.ray = ray
        # A new local cluster's session folder (logs, sockets) goes with it at close().
        self._temp = temp_dir if not address else None
        self._stop = threading.Event()
        env = {"env_vars": {"PYTHONPATH": python_path}} if python_path else None
        kwargs = dict(runtime_env=env, include_dashboard=False, log_to_driver=False,
                      configure_logging=False)
        if address:
            ray.init(address=address, **kwargs)
        else:
            if workers:
                kwargs["num_cpus"] = workers
            if temp_dir:
                kwargs["_temp_dir"] = temp_dir
            ray.init(**kwargs)
        self.workers = int(ray.cluster_resources().get("CPU", 1))

    @staticmethod
    def worker_pids():
        """PIDs of the Ray worker processes on this machine (their process
        title starts with "ray::"; for tests that kill one)."""
        import psutil
        out = []
        for p in psutil.process_iter(["cmdline"]):
            cmd = p.info["cmdline"] or [""]
            if cmd and cmd[0].startswith("ray::"):
                out.append(p.pid)
        return out

    def map(self, fn, jobs, retries=2, on_done=None):
        ray = self.ray
        remote = ray.remote(fn).options(num_cpus=1, max_retries=retries,
                                        retry_exceptions=[Transient])
        jobs = list(jobs)
        refs = [remote.remote(j) for j in jobs]
        index = {r.hex(): i for i, r in enumerate(refs)}
        out = [None] * len(jobs)
        pending = list(refs)
        while pending:
            if self._stop.is_set():
                for r in pending:
                    ray.cancel(r, force=True)
                raise Stopped()
            ready, pending = ray.wait(pending, num_returns=1, timeout=0.2)
            for r in ready:
                i = index[r.hex()]
                try:
                    out[i] = Outcome(True, ray.get(r), "", 1)
                except ray.exceptions.WorkerCrashedError as e:
                    out[i] = Outcome(False, None, f"gave up after {1 + retries} attempts: worker died ({e})",
                                     1 + retries)
                except ray.exceptions.RayTaskError as e:
                    cause = e.cause if getattr(e, "cause", None) is not None else e
                    n = 1 + retries if isinstance(cause, Transient) else 1
                    out[i] = Outcome(False, None, f"{type(cause).__name__}: {cause}", n)
                except ray.exceptions.RayError as e:
                    out[i] = Outcome(False, None, f"{type(e).__name__}: {e}", 1 + retries)
                if on_done:
                    on_done(i, out[i])
        return out

    def stop(self):
        self._stop.set()

    def close(self):
        self.ray.shutdown()
        if self._temp:
            import shutil
            shutil.rmtree(self._temp, ignore_errors=True)


def make_engine(kind, workers=None, address=None, python_path=None, temp_dir=None):
    if kind == "local":
        return LocalEngine(workers)
    if kind == "ray":
        return RayEngine(address, workers, python_path, temp_dir)
    raise ValueError(f"engine: expected local or ray, got '{kind}'")
