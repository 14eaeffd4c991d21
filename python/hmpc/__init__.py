"""hmpc: hierarchical MPC for modular robot arms, from Python.

The C++ library's API (include/hmpc) through nanobind: robot models,
kinematics, tasks, controller settings, controllers, plants and the closed
loop. Arrays are float64 numpy arrays; sizes, units and frames are those of
the C++ headers (nq, nv joints; metres, radians, seconds; world frame).

Five lines::

    import hmpc
    robot = hmpc.RobotModel.from_file("robots/D.yaml")
    task = hmpc.load_task("tasks/spiral.yaml")
    run = hmpc.run_closed_loop(robot, task)
    print(run.summary.position_error_m.norm.median)  # m

`hmpc.view(run_dir)` writes a run's 3-D replay page (docs/viewer.md).

Errors: bad input raises hmpc.InputError (a ValueError with file, field,
line and message); settings out of range raise ValueError naming the field.
"""

from ._hmpc import *  # noqa: F401,F403
from . import _hmpc

__all__ = [name for name in dir(_hmpc) if not name.startswith("_")] + ["view"]
__version__ = "0.1.0"


def view(run_dir, out=None, robot=None, robot_files=None):
    """Writes the 3-D replay page(s) of a run or compare directory, as
    `hmpc view` does (docs/viewer.md); returns the paths written.

    run_dir: `hmpc run --out` or `hmpc compare --out` directory. out: the
    HTML file (default RUN_DIR/view.html; a compare directory gets
    view_<robot>.html per robot). robot: the robot of a compare directory
    to show (its name). robot_files: the robot YAMLs of the runs (default:
    the shipped robots/*.yaml, matched by the runs' robot names).

    Needs the packages of requirements.txt beside the compiled module
    (pinocchio from `pin`, meshcat, pycollada). A run directory that
    cannot be replayed raises hmpc.viewer.ViewError (a ValueError) naming
    the file; a robot file that does not load, hmpc.InputError.
    """
    from pathlib import Path

    from . import viewer

    if robot_files is None:
        robot_files = sorted(Path(shipped_path("robots")).glob("*.yaml"))
    robots = []
    for f in robot_files:
        m = RobotModel.from_file(shipped_path(str(f)))  # noqa: F405
        robots.append(viewer.robot_entry(m.name, m.source, m.urdf, m.urdf_path, m.ee_frame,
                                         m.joint_names, m.locked_joints, m.locked_positions))
    written = viewer.write_view(run_dir, robots, out=out, robot=robot,
                                package_roots=[str(p) for p in package_roots()])  # noqa: F405
    return [path for path, _ in written]
