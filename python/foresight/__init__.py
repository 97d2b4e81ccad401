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
    cmd = stream.step(foresight.window(pos[t], vel[t], acc[t], pos[t + 1], vel[t + 1], acc[t + 1]))

``foresight.ros.rewrite_trajectory`` does the same for the points of a ROS JointTrajectory.
The numbers are those of the ``foresight feedforward`` command, bit for bit: both call the
same Rust code (the ``deploy`` crate).
"""

from . import ros
from ._native import Model, Stream, window

__all__ = ["Model", "Stream", "window", "ros"]
__version__ = "0.1.0"
