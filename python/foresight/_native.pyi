"""Type stubs of the native module (Rust, pyo3); see the docstrings in ``python/src/lib.rs``."""

import os
from typing import Optional, TypedDict, Union

import numpy as np
import numpy.typing as npt

class Limit(TypedDict):
    """One joint's limits, as the model file records them."""

    joint: str
    lower: float  # rad; -inf when unbounded
    upper: float  # rad; +inf when unbounded
    velocity: float  # rad/s
    effort: float  # N m
    acceleration: Optional[float]  # rad/s², None when unknown

class GoalBlend(TypedDict):
    """How feed-forward blends its commands onto the goal: over the last
    ``decel_share`` × (final deceleration − ``decel_offset_s``) seconds, within [``min_s``, ``max_s``],
    ending ``tail_s`` after the desired end (the command tail)."""

    decel_share: float
    decel_offset_s: float  # s
    min_s: float  # s
    max_s: float  # s
    tail_s: float  # s; feed-forward returns round(tail_s / dt) more commands than desired points

class ClampReport(TypedDict):
    """What post-processing did to the commands."""

    joints: list[str]
    pos_clamped: list[int]  # per joint: samples whose position was clamped into [lower, upper]
    vel_clamped: list[int]  # per joint: velocities clamped into ±velocity (or zeroed at a bound)
    acc_clamped: list[int]  # per joint: accelerations clamped into ±acceleration
    filter_window: int  # Savitzky–Golay window used (samples); 0 when not filtered
    checked: bool  # whether the commands were clamped (False for raw=True: not clamped, refused outside the limits)
    total: int  # all clamped values

class Model:
    """A trained Foresight model (a ``.safetensors`` model file).

    Raises FileNotFoundError (missing file), PermissionError / OSError (unreadable) or
    ValueError (not a valid model file), with the message ``foresight`` prints.
    """

    def __init__(self, path: Union[str, os.PathLike[str]]) -> None: ...
    @property
    def joints(self) -> list[str]:
        """Joint names, in column order."""
    @property
    def dt(self) -> float:
        """Sample period the model was trained at (s)."""
    @property
    def limits(self) -> list[Limit]:
        """Per joint: position bounds (rad), velocity (rad/s), effort (N m), acceleration."""
    @property
    def architecture(self) -> str:
        """``fc``, ``rnn``, ``dwh``, ``fin`` or ``fin_dwh``."""
    @property
    def robot(self) -> str:
        """The robot the model was trained for, e.g. ``baxter_left``."""
    @property
    def kind(self) -> str:
        """``inverse`` (outputs are commands) or ``forward`` (FIN: predicted states)."""
    @property
    def lead_s(self) -> float:
        """How far feed-forward advances the learned correction (s; ``foresight tune``)."""
    @property
    def goal_blend(self) -> GoalBlend:
        """The model file's goal blend rule (``foresight tune`` may set it)."""
    def feedforward(
        self,
        pos: npt.NDArray[np.float64],
        vel: npt.NDArray[np.float64],
        acc: npt.NDArray[np.float64],
        raw: bool = False,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64], ClampReport]:
        """Commands for a desired trajectory: ``pos`` (rad), ``vel`` (rad/s), ``acc`` (rad/s²),
        each of shape (T, N), sampled every ``dt`` seconds, columns in ``joints`` order.

        Returns the command positions (rad), velocities (rad/s) and accelerations (rad/s²),
        each (T + H, N) for a command tail of H = round(``goal_blend["tail_s"]`` / ``dt``)
        samples (0 unless the model has one; none with ``raw=True``), and the clamp report. As ``foresight feedforward``: the first command is
        the start point, the learned correction is advanced by ``lead_s``, the commands are
        smoothed (Savitzky–Golay, window 21, order 3: the
        paper's order-2 smoothing inside, cubic fits at the ends), blended onto the goal over
        the model's goal blend (Baxter: 0.6 × (final deceleration − 0.3 s), 0.1 to 1.5 s;
        Sawyer: 0.25 s), given the acceleration that matches the velocity command
        (``acc + d/dt(cmd_vel − vel)``, for the controller's inverse dynamics) and clamped into
        the model's joint limits; ``raw=True`` gives the network's output alone, not clamped,
        with ``acc`` as the accelerations (as ``--raw``). Raises ValueError for a forward
        model, wrong shapes, a non-finite value, or (``raw=True``) a command outside the joint
        limits.
        """
    def clamp(
        self,
        pos: npt.NDArray[np.float64],
        vel: npt.NDArray[np.float64],
        acc: npt.NDArray[np.float64],
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64], ClampReport]:
        """Commands ``pos`` (rad), ``vel`` (rad/s), ``acc`` (rad/s²), each (T, N) in ``joints``
        order, clamped into the model's joint limits by :meth:`feedforward`'s own rule (a
        position on a bound keeps no velocity pointing further out); for commands reshaped
        after feed-forward, such as ones resampled onto other times. Returns the clamped copies
        and the clamp report. Raises ValueError for wrong shapes or a non-finite value.
        """
    def check_limits(
        self,
        pos: npt.NDArray[np.float64],
        vel: npt.NDArray[np.float64],
        acc: npt.NDArray[np.float64],
    ) -> None:
        """Raises ValueError (naming the joint, the sample, the quantity, the value and the
        bounds) if a command lies outside the model's joint limits by :meth:`clamp`'s rule, or
        is not finite; for commands sent unclamped.
        """
    def stream(self) -> Stream:
        """A stepper at rest streaming this model's commands (ValueError for a forward model)."""

class Stream:
    """Streams commands one window per tick: the commands of :meth:`Model.feedforward` without
    its Savitzky–Golay filter (which would need samples after t): the correction advanced by
    the model's ``lead_s``, the acceleration matching the velocity command, the goal blend once
    :meth:`set_end` is told where the trajectory ends, the joint limits applied to every
    command. The stream runs ``delay`` samples behind the newest point it is given.

    At a trajectory's start: :meth:`reset`, :meth:`set_end` when the end is known, send the
    desired first point itself; then for t = 0, 1, …, pass the desired points t … t + ``points``
    − 1 (the final point repeated past the end) and send the command for t + 1."""

    def step(self, window: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The window at t (``window_len`` values: the desired points t … t + k + D, each
        θ ×N (rad), θ̇ ×N (rad/s), θ̈ ×N (rad/s²); :func:`window` builds it) → the command for
        t + 1 (3N values: positions (rad), velocities (rad/s), accelerations (rad/s²)), clamped
        into the model's joint limits. After the end set by :meth:`set_end` (t + 1 ≥ ``t_len``)
        it is the desired point t + 1 itself, clamped. Raises ValueError for a wrong length or a
        non-finite value (the state is unchanged)."""
    def set_end(self, t_len: int, decel_s: float) -> None:
        """Tells the stream where its trajectory ends: ``t_len`` points, whose final
        deceleration lasts ``decel_s`` seconds (from the last peak of the joint speed ‖θ̇‖, the
        norm over the joints, to the final point). The commands are then blended onto the
        goal by the model's ``goal_blend`` and the lead stops at the final point, exactly as
        :meth:`Model.feedforward` without its filter. Call it before the blend would start,
        usually right after :meth:`reset`. Raises ValueError for ``t_len`` < 2, a ``decel_s``
        that is not finite and ≥ 0, or a call too late (a command the end changes was already
        computed); the stream is unchanged then."""
    def set_end_for(self, vel: npt.NDArray[np.float64]) -> None:
        """:meth:`set_end` for the trajectory whose desired velocities (rad/s) are ``vel``, a
        (T, N) array at the model's dt: T points, the final deceleration measured from them by
        the rule :meth:`Model.feedforward` applies. Raises ValueError for another shape, or
        as :meth:`set_end`."""
    def reset(self) -> None:
        """Back to rest for a new trajectory (zero hidden state, no end, zero clamp counts)."""
    def report(self) -> ClampReport:
        """The clamps since the last reset (``filter_window`` 0)."""
    @property
    def window_len(self) -> int:
        """Values in one window: 3N · ``points``."""
    @property
    def points(self) -> int:
        """Desired points in one window: t … t + k + D, k + D + 1 of them (k = ``lookahead``,
        D = ``delay``; 3 or 4 for the paper's models)."""
    @property
    def lookahead(self) -> int:
        """The model's lookahead k: future points each of its own windows holds after t."""
    @property
    def delay(self) -> int:
        """Samples D the stream runs behind the newest point it is given: ⌈lead_s / dt⌉ + 1
        (for the lead and the matching acceleration)."""
    @property
    def command_len(self) -> int:
        """Values in one command (3N)."""
    @property
    def tail(self) -> int:
        """Samples H of the model's command tail: with the end set for T points, step until
        T + H − 1 commands have followed the first (past the end, repeat the final point)."""

def window(
    pos: npt.NDArray[np.float64],
    vel: npt.NDArray[np.float64],
    acc: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """The window of P desired points t … t + P − 1 from ``pos`` (rad), ``vel`` (rad/s) and
    ``acc`` (rad/s²), each of shape (P, N): 3N · P values, point-major (for each point θ ×N,
    θ̇ ×N, θ̈ ×N). Raises ValueError, naming the argument and the shapes, when the shapes differ
    or are not 2-D."""
