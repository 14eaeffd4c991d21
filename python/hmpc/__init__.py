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
    print(run.summary["position_error_m"]["norm"]["median"])

Errors: bad input raises hmpc.InputError (a ValueError with file, field,
line and message); settings out of range raise ValueError naming the field.
"""

from ._hmpc import *  # noqa: F401,F403
from . import _hmpc

__all__ = [name for name in dir(_hmpc) if not name.startswith("_")]
__version__ = "0.1.0"
