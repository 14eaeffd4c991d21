"""hmpc driving an arm in MuJoCo's own Python simulator.

Teaches one thing: how hmpc's acceleration command becomes torques on a
simulated arm that is not hmpc's. Each control period (10 ms) hmpc returns
joint accelerations from the state MuJoCo measures; a joint layer you own
integrates them into a joint reference and, at every 1 ms physics step,
sends the torque of inverse dynamics (MuJoCo's mj_inverse) plus PD feedback
on the reference. hmpc's C++ plant (make_plant("mujoco")) does the same
inside the library; here it is written out with the `mujoco` package.

Headless by default (CI runs it); with a display and --viewer it opens
MuJoCo's passive viewer.

    .venv/bin/python examples/mujoco_loop.py [robots/D.yaml] [tasks/spiral.yaml] [seconds] [--viewer]
"""

import importlib
import os
import sys

import mujoco
import numpy as np

import hmpc


def main(robot_file="robots/D.yaml", task_file="tasks/spiral.yaml", seconds="5", viewer=False):
    robot = hmpc.RobotModel.from_file(robot_file)
    task = hmpc.load_task(task_file)
    settings = hmpc.ControllerSettings()
    controller = hmpc.make_controller("hmpc", robot, settings)
    reference = hmpc.home_anchored_reference(robot, task)

    # The arm in MuJoCo, from the same URDF (fixed base, gravity on). Its
    # geometry is dropped: the physics needs the inertias, and real URDFs
    # name meshes by package:// URIs MuJoCo does not resolve.
    spec = mujoco.MjSpec.from_string(robot.urdf)
    for element in list(spec.geoms) + list(spec.meshes):
        spec.delete(element)
    model = spec.compile()
    model.opt.timestep = 0.001
    model.opt.gravity[:] = (0, 0, -9.81)
    data = mujoco.MjData(model)
    scratch = mujoco.MjData(model)
    qadr = [model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n)]
            for n in robot.joint_names]
    dadr = [model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n)]
            for n in robot.joint_names]
    data.qpos[qadr] = robot.home
    mujoco.mj_forward(model, data)

    dt, h = settings.dt, model.opt.timestep
    ticks = int(round(dt / h))
    w = 50.0  # servo bandwidth, rad/s: PD gains from the inertia at home
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    inertia = np.diag(M)[dadr]
    kp, kd = inertia * w * w, 2.0 * inertia * w

    qr, vr = robot.home.copy(), np.zeros(robot.nv)  # the joint reference
    kin = hmpc.KinematicsData(robot)
    sample = hmpc.TaskSample()
    errors = []
    view = None
    if viewer and os.environ.get("DISPLAY"):
        view = importlib.import_module("mujoco.viewer").launch_passive(model, data)
    for k in range(int(round(float(seconds) / dt)) + 1):
        t = k * dt
        q, v = data.qpos[qadr].copy(), data.qvel[dadr].copy()
        hmpc.compute_pose_jacobian(robot, kin, q)
        reference.sample_into(t, sample)
        errors.append(np.linalg.norm(kin.p - sample.p))
        a, status = controller.step(t, q, v, reference)
        for i in range(ticks):  # the 1 kHz joint layer
            s = i * h
            qs, vs = qr + s * vr + 0.5 * s * s * a, vr + s * a
            scratch.qpos[qadr], scratch.qvel[dadr], scratch.qacc[dadr] = qs, vs, a
            mujoco.mj_inverse(model, scratch)
            tau = scratch.qfrc_inverse[dadr] + kp * (qs - data.qpos[qadr]) + kd * (
                vs - data.qvel[dadr])
            data.qfrc_applied[dadr] = tau
            mujoco.mj_step(model, data)
        qr, vr = qr + dt * vr + 0.5 * dt * dt * a, vr + dt * a
        if view is not None:
            view.sync()
    if view is not None:
        view.close()
    print(f"{robot.name} in MuJoCo {mujoco.__version__}: {len(errors)} periods, median "
          f"position error {np.median(errors) * 1e6:.1f} um, max {np.max(errors) * 1e6:.1f} um")
    return np.median(errors)


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--viewer"]
    main(*args, viewer="--viewer" in sys.argv)
