"""Foresight: learned feed-forward commands for flexible-joint robot arms (Baxter, Sawyer).

Load a model trained by ``foresight train`` and turn a desired trajectory into commands::

    import numpy as np
    import foresight

    model = foresight.Model("fin_dwh.safetensors")
    # pos, vel, acc: (T, N) float64 arrays sampled every model.dt seconds (rad, rad/s, rad/s²),
    # columns in model.joints order.
    cmd_pos, cmd_vel, cmd_acc, report = model.feedforward(pos, vel, acc)

or stream one 20 Hz window at a time in a control loop::

    stream = model.stream()
    stream.reset()
    stream.set_end_for(vel)  # optional: where it ends (or set_end(T, decel_s)), for the goal blend
    # send the first desired point itself, then for t = 0 … T − 2:
    rows = np.minimum(np.arange(t, t + stream.points), len(pos) - 1)  # final point repeated
    cmd = stream.step(foresight.window(pos[rows], vel[rows], acc[rows]))
    # cmd: the command for t + 1, positions, velocities, accelerations (3N values)

``foresight.ros.rewrite_trajectory`` does the same for the points of a ROS JointTrajectory.
The numbers are those of the ``foresight feedforward`` command, bit for bit: both call the
same Rust code (the ``deploy`` crate); a stream's are feed-forward's without its smoothing
filter.
"""

from . import ros
from ._native import Model, Stream, window

__all__ = ["Model", "Stream", "window", "ros"]
__version__ = "0.1.0"
