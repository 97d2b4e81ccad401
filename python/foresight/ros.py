"""Learned commands for ROS trajectories, without a ROS install.

:func:`rewrite_trajectory` takes the points of a ``trajectory_msgs/JointTrajectory`` or of a
``control_msgs/FollowJointTrajectory`` goal -- the messages themselves, or plain dicts with the
same fields -- and returns points whose positions and velocities are the model's feed-forward
commands, with accelerations that match the velocity commands (:meth:`Model.feedforward`),
ready to send on to the arm's own trajectory controller.

Points are read by field name: ``positions`` (rad), ``velocities`` (rad/s, may be empty),
``accelerations`` (rad/s², may be empty) and ``time_from_start`` (a
``builtin_interfaces/Duration`` with ``sec``/``nanosec``, a ROS 1 duration with
``secs``/``nsecs``, an ``rclpy.duration.Duration`` with ``nanoseconds``, or seconds as a number).

The model needs samples every ``model.dt`` seconds. Points already on that grid (equal steps of
``dt`` within 1 µs, all three fields given) are used as they are. Other points are resampled
onto the grid ``t0, t0 + dt, ...`` by the interpolation ROS 2's joint_trajectory_controller uses:
quintic through positions, velocities and accelerations where all are given, cubic through
positions and velocities, linear through positions alone; past the last point the goal is held
at rest (so where the last time is not on the grid, the goal blend of feed-forward ends up to
one ``dt`` after it). The commands are then evaluated back at the caller's times: positions by
the cubic through the commanded positions and velocities, velocities and accelerations
linearly.

A model with a command tail (``model.goal_blend["tail_s"]``, Sawyer's: 0.5 s) returns
``round(tail_s / dt)`` points more than it is given: the goal held, one every ``dt`` after the
last point, with the commands that take the learned correction away while the arm rests there
(:meth:`Model.feedforward`). Joints the model does not know hold their last values there.

The cubic can overshoot a bound between two commands that sit near it, so the model joints'
positions, velocities and accelerations in the returned points are clamped into the model's joint limits last, by feed-forward's own
rule (:meth:`Model.clamp`), and the values that pass changed are counted in the report as
``final_clamped``, apart from feed-forward's own counts on the model grid (an acceleration
beyond its limit is counted in both). With ``raw=True`` nothing is clamped: a value outside
the limits is a ValueError (:meth:`Model.check_limits`, naming the point), as in
:meth:`Model.feedforward`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, Optional

import numpy as np

from ._native import Model

__all__ = ["rewrite_trajectory", "resample", "seconds"]

# Tolerance on a time step to count as the model's dt (s).
_GRID_TOLERANCE_S = 1e-6


def _field(point: Any, name: str) -> Any:
    if isinstance(point, Mapping):
        return point.get(name)
    return getattr(point, name, None)


def seconds(duration: Any) -> float:
    """A ``time_from_start`` in seconds: a number, a ``builtin_interfaces/Duration`` (``sec``,
    ``nanosec``), a ROS 1 duration (``secs``, ``nsecs``) or an ``rclpy.duration.Duration``
    (``nanoseconds``), each as an object or a dict."""
    if isinstance(duration, (int, float)) and not isinstance(duration, bool):
        return float(duration)
    for whole, frac in (("sec", "nanosec"), ("secs", "nsecs")):
        s = _field(duration, whole)
        if s is not None:
            return float(s) + float(_field(duration, frac) or 0) * 1e-9
    ns = _field(duration, "nanoseconds")
    if ns is not None:
        return float(ns) * 1e-9
    raise ValueError(f"time_from_start {duration!r} is not a duration")


def _duration(t: float) -> dict:
    whole = math.floor(t)
    nanosec = int(round((t - whole) * 1e9))
    if nanosec == 1_000_000_000:
        whole, nanosec = whole + 1, 0
    return {"sec": int(whole), "nanosec": nanosec}


def _hermite(h, s, p0, p1, v0, v1, a0=None, a1=None):
    """Value, first and second derivative at ``s`` in [0, 1] of the cubic (or, with
    accelerations, quintic) Hermite segment of length ``h`` seconds."""
    if a0 is None:
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
        e00, e10, e01, e11 = 12 * s - 6, 6 * s - 4, -12 * s + 6, 6 * s - 2
        p = h00 * p0 + h10 * h * v0 + h01 * p1 + h11 * h * v1
        v = (d00 * p0 + d10 * h * v0 + d01 * p1 + d11 * h * v1) / h
        a = (e00 * p0 + e10 * h * v0 + e01 * p1 + e11 * h * v1) / h**2
        return p, v, a
    # Quintic: coefficients of p(s) = sum c_k s^k matching p, h v, h² a at both ends.
    c0, c1, c2 = p0, h * v0, 0.5 * h**2 * a0
    d = p1 - (c0 + c1 + c2)
    dv = h * v1 - (c1 + 2 * c2)
    da = h**2 * a1 - 2 * c2
    c3 = 10 * d - 4 * dv + 0.5 * da
    c4 = -15 * d + 7 * dv - da
    c5 = 6 * d - 3 * dv + 0.5 * da
    p = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
    v = (c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))) / h
    a = (2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))) / h**2
    return p, v, a


def resample(
    times: np.ndarray,
    pos: np.ndarray,
    vel: Optional[np.ndarray],
    acc: Optional[np.ndarray],
    grid: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions (rad), velocities (rad/s) and accelerations (rad/s²) at the times ``grid`` of
    the spline through the points (``times`` strictly increasing, s; ``pos`` (K, N); ``vel``
    and ``acc`` (K, N) or None): quintic with accelerations, cubic with velocities, linear with
    positions alone. Times past the last point hold it at rest; times before the first are an
    error."""
    times = np.asarray(times, dtype=np.float64)
    grid = np.asarray(grid, dtype=np.float64)
    if grid.size and grid[0] < times[0] - _GRID_TOLERANCE_S:
        raise ValueError(f"time {grid[0]} s is before the first point ({times[0]} s)")
    k = np.clip(np.searchsorted(times, grid, side="right") - 1, 0, len(times) - 2)
    h = (times[k + 1] - times[k])[:, None]
    s = np.clip((grid - times[k])[:, None] / h, 0.0, 1.0)
    if vel is None:
        p = pos[k] + s * (pos[k + 1] - pos[k])
        v = (pos[k + 1] - pos[k]) / h
        a = np.zeros_like(p)
    elif acc is None:
        p, v, a = _hermite(h, s, pos[k], pos[k + 1], vel[k], vel[k + 1])
    else:
        p, v, a = _hermite(h, s, pos[k], pos[k + 1], vel[k], vel[k + 1], acc[k], acc[k + 1])
    after = grid > times[-1] + _GRID_TOLERANCE_S
    p[after], v[after], a[after] = pos[-1], 0.0, 0.0
    return p, v, a


def _matrix(points: Sequence[Any], name: str, m: int) -> Optional[np.ndarray]:
    rows = [_field(p, name) for p in points]
    if all(r is None or len(r) == 0 for r in rows):
        return None
    for i, r in enumerate(rows):
        if r is None or len(r) != m:
            got = 0 if r is None else len(r)
            raise ValueError(f"point {i}: {name} has {got} values for {m} joint names")
    a = np.asarray(rows, dtype=np.float64)
    if not np.isfinite(a).all():
        i = int(np.argwhere(~np.isfinite(a))[0][0])
        raise ValueError(f"point {i}: {name} holds a non-finite value")
    return a


def _clamp(model: Model, pos, vel, acc, cols, report: dict, raw: bool) -> None:
    """The last pass over the returned points (module docs): clamps the model joints' columns
    of ``pos``, ``vel``, ``acc`` in place into the joint limits and counts the values changed
    as ``report["final_clamped"]``; with ``raw``, refuses any value outside them instead."""
    model_cols = [np.ascontiguousarray(x[:, cols]) for x in (pos, vel, acc)]
    if raw:
        model.check_limits(*model_cols)
        report["final_clamped"] = 0
        return
    p, v, a, fixed = model.clamp(*model_cols)
    pos[:, cols], vel[:, cols], acc[:, cols] = p, v, a
    report["final_clamped"] = fixed["total"]


def _held(x: np.ndarray, extra: int) -> np.ndarray:
    """``x`` with its last row repeated ``extra`` more times."""
    return np.vstack([x, np.repeat(x[-1:], extra, axis=0)])


def rewrite_trajectory(
    model: Model,
    points: Sequence[Any],
    joint_names: Sequence[str],
    *,
    raw: bool = False,
    on_model_grid: bool = False,
) -> tuple[list[dict], dict]:
    """The learned commands for a ROS trajectory.

    ``points``: the trajectory's points (messages or dicts, module docs), in time order;
    ``joint_names``: the message's joint names, in the order of the points' values (any order,
    and joints the model does not know are passed through unchanged). ``raw`` as in
    :meth:`Model.feedforward`. With ``on_model_grid`` the result has one point every
    ``model.dt`` seconds instead of one per input point.

    Returns ``(points, report)``: dicts with ``positions`` (rad), ``velocities`` (rad/s),
    ``accelerations`` (rad/s², the command accelerations of :meth:`Model.feedforward`) in
    ``joint_names`` order and ``time_from_start`` as ``{"sec", "nanosec"}``; and the
    clamp report of :meth:`Model.feedforward` with ``resampled`` and ``final_clamped`` (module
    docs) added. Raises ValueError for a point list the model cannot take (fewer than two
    points, times not increasing, a model joint missing), and with ``raw`` for a value outside
    the joint limits.
    """
    names = list(joint_names)
    if len(points) < 2:
        raise ValueError(f"a trajectory of {len(points)} points; feed-forward needs at least 2")
    missing = [j for j in model.joints if j not in names]
    if missing:
        raise ValueError(f"the trajectory has no joint {missing[0]!r}; the model needs {model.joints}")
    m = len(names)
    times = np.array([seconds(_field(p, "time_from_start")) for p in points])
    if not np.all(np.diff(times) > 0):
        i = int(np.argmax(np.diff(times) <= 0)) + 1
        raise ValueError(f"point {i}: time_from_start {times[i]} s does not increase")
    pos = _matrix(points, "positions", m)
    if pos is None:
        raise ValueError("the points have no positions")
    vel, acc = _matrix(points, "velocities", m), _matrix(points, "accelerations", m)
    cols = [names.index(j) for j in model.joints]
    dt = model.dt
    steps = np.diff(times)
    on_grid = vel is not None and acc is not None and bool(np.all(np.abs(steps - dt) <= _GRID_TOLERANCE_S))
    if on_grid:
        grid = times
        gp, gv, ga = pos, vel, acc
    else:
        count = int(math.ceil((times[-1] - times[0]) / dt - 1e-9)) + 1
        grid = times[0] + dt * np.arange(count)
        gp, gv, ga = resample(times, pos, vel, acc, grid)
    cmd_pos, cmd_vel, cmd_acc, report = model.feedforward(
        np.ascontiguousarray(gp[:, cols]),
        np.ascontiguousarray(gv[:, cols]),
        np.ascontiguousarray(ga[:, cols]),
        raw=raw,
    )
    report["resampled"] = not on_grid
    tail = len(cmd_pos) - len(grid)
    if tail > 0:
        # The model's command tail: its commands go on past the end, at the goal held.
        extra = grid[-1] + dt * np.arange(1, tail + 1)
        grid, times = np.concatenate([grid, extra]), np.concatenate([times, extra])
        gp, gv, ga = (_held(x, tail) for x in (gp, gv, ga))
        pos, vel, acc = (None if x is None else _held(x, tail) for x in (pos, vel, acc))
    if on_model_grid or on_grid:
        out_t, out_p, out_v, out_a = grid, gp.copy(), gv.copy(), ga.copy()
        out_p[:, cols], out_v[:, cols], out_a[:, cols] = cmd_pos, cmd_vel, cmd_acc
    else:
        out_t = times
        out_p = pos.copy()
        out_v = np.zeros_like(pos) if vel is None else vel.copy()
        out_a = np.zeros_like(pos) if acc is None else acc.copy()
        p, _, _ = resample(grid, cmd_pos, cmd_vel, None, times)
        k = np.clip(np.searchsorted(grid, times, side="right") - 1, 0, len(grid) - 2)
        s = np.clip((times - grid[k]) / dt, 0.0, 1.0)[:, None]
        out_p[:, cols] = p
        out_v[:, cols], out_a[:, cols] = (x[k] + s * (x[k + 1] - x[k]) for x in (cmd_vel, cmd_acc))
    _clamp(model, out_p, out_v, out_a, cols, report, raw)
    result = [
        {
            "positions": out_p[i].tolist(),
            "velocities": out_v[i].tolist(),
            "accelerations": out_a[i].tolist(),
            "time_from_start": _duration(float(out_t[i])),
        }
        for i in range(len(out_t))
    ]
    return result, report
