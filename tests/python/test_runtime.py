"""What the bindings promise at run time: no C++ allocation per step after
the first, the GIL released during a run, Ctrl-C ending a run."""

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import hmpc

COUNT_STEPS = textwrap.dedent("""
    import ctypes, os, sys
    import numpy as np
    import hmpc
    counter = ctypes.CDLL(os.environ["HMPC_ALLOC_COUNTER"])
    counter.hmpc_alloc_counter_stop.restype = ctypes.c_long
    robot = hmpc.RobotModel.from_file("robots/" + sys.argv[1] + ".yaml")
    task = hmpc.load_task("tasks/spiral.yaml")
    ref = hmpc.home_anchored_reference(robot, task)
    c = hmpc.make_controller(sys.argv[2], robot)
    p = hmpc.make_plant(sys.argv[3], robot, 0.01)
    q, v = p.measured_q, p.measured_v
    a, _ = c.step(0.0, q, v, ref)   # first call: may allocate
    p.step(a)
    counter.hmpc_alloc_counter_start()
    for k in range(1, 400):
        a, status = c.step(k * 0.01, q, v, ref)
        p.step(a)
    n = counter.hmpc_alloc_counter_stop()
    # The counter works: operator new (a controller's setup) and malloc
    # (Eigen copies of the prediction) made through the module are seen.
    counter.hmpc_alloc_counter_start()
    hmpc.make_controller("hmpc", robot)
    seen_new = counter.hmpc_alloc_counter_stop()
    counter.hmpc_alloc_counter_start()
    c.prediction
    seen_malloc = counter.hmpc_alloc_counter_stop()
    print(n, seen_new, seen_malloc)
""")


@pytest.mark.parametrize("robot, kind, plant", [
    ("D", "hmpc", "kinematic"), ("D", "hmpc", "mujoco"), ("B", "mpc", "kinematic"),
    ("A", "hqp", "kinematic")])
def test_step_allocates_nothing_after_the_first_call(root, robot, kind, plant):
    lib = os.environ.get("HMPC_ALLOC_COUNTER")
    assert lib, "HMPC_ALLOC_COUNTER is not set: run through ctest (python_bindings)"
    env = dict(os.environ, LD_PRELOAD=lib)
    out = subprocess.run([sys.executable, "-c", COUNT_STEPS, robot, kind, plant], cwd=root,
                         env=env, capture_output=True, text=True, check=True).stdout.split()
    allocations, seen_new, seen_malloc = map(int, out)
    assert seen_new > 0 and seen_malloc > 0, "the counter sees nothing"
    # operator new of the whole process and malloc of the C++ side over 399
    # controller and plant steps.
    assert allocations == 0


def test_run_releases_the_gil(robot_d, spiral):
    ticks = []
    done = threading.Event()

    def ticker():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    t = threading.Thread(target=ticker)
    t.start()
    t0 = time.monotonic()
    hmpc.run_closed_loop(robot_d, spiral)
    t1 = time.monotonic()
    done.set()
    t.join()
    during = [x for x in ticks if t0 < x < t1]
    # A held GIL would starve the ticker for the whole run (about a second).
    assert len(during) >= 0.5 * (t1 - t0) / 0.01 * 0.5


def test_ctrl_c_stops_a_run(robot_d, spiral):
    opt = hmpc.RunOptions(settle_time=600.0)  # ten minutes of loop unless stopped
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        hmpc.run_closed_loop(robot_d, spiral, opt)
    assert time.monotonic() - t0 < 30
    timer.join()
    # Python's own SIGINT handling is back.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_ctrl_c_during_a_run_in_another_thread_goes_to_the_main_thread(robot_d, spiral):
    result = {}

    def worker():
        result["run"] = hmpc.run_closed_loop(robot_d, spiral)

    t = threading.Thread(target=worker)
    with pytest.raises(KeyboardInterrupt):
        t.start()
        time.sleep(0.3)
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(5)
    t.join()
    # The worker's run was not the one interrupted.
    assert result["run"].summary.ran_to_end is True
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
