"""Your own control loop, in Python with numpy.

Teaches one thing: hmpc's controller inside a loop you write. Each period
you give it the measured joint state and the task reference; it returns a
joint acceleration (rad/s^2), which your loop applies. Here the "arm" is a
joint double integrator integrated by hand in numpy; on a real arm it is
your joint interface.

    .venv/bin/python examples/own_loop.py [robots/D.yaml] [tasks/spiral.yaml] [seconds]
"""

import sys

import numpy as np

import hmpc


def main(robot_file="robots/D.yaml", task_file="tasks/spiral.yaml", seconds=None):
    robot = hmpc.RobotModel.from_file(robot_file)
    task = hmpc.load_task(task_file)
    settings = hmpc.ControllerSettings()  # the same defaults for every arm
    controller = hmpc.make_controller("hmpc", robot, settings)
    # The task starts at the arm's home pose.
    reference = hmpc.home_anchored_reference(robot, task)

    dt = settings.dt
    duration = task.duration if seconds is None else min(float(seconds), task.duration)
    q = robot.home.copy()  # rad
    v = np.zeros(robot.nv)  # rad/s
    kin = hmpc.KinematicsData(robot)
    sample = hmpc.TaskSample()
    errors = []
    for k in range(int(round(duration / dt)) + 1):
        t = k * dt
        a, status = controller.step(t, q, v, reference)  # a: rad/s^2, a view
        if status != hmpc.ControlStatus.ok:
            print(f"t = {t:.2f} s: {status} ({controller.reason})")
        # Exact integration of the acceleration over one period.
        q += dt * v + 0.5 * dt * dt * a
        v += dt * a
        hmpc.compute_pose_jacobian(robot, kin, q)
        reference.sample_into(t + dt, sample)
        errors.append(np.linalg.norm(kin.p - sample.p))
    print(f"{robot.name} on {task.name}: {len(errors)} steps, median position error "
          f"{np.median(errors) * 1e6:.1f} um, max {np.max(errors) * 1e6:.1f} um")
    return np.median(errors)


if __name__ == "__main__":
    main(*sys.argv[1:])
