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
        """How far feed-forward advances the learned correction (s; ``foresight lead``)."""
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
        each (T, N), and the clamp report. As ``foresight feedforward``: the first command is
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
    """Streams commands one window per tick: no filter (it would need future samples), no
    goal blend, the joint limits applied to every command. After a trajectory's last point,
    hold the desired goal."""

    def step(self, window: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The window at t (6N values: θ(t), θ̇(t), θ̈(t), θ(t+1), θ̇(t+1), θ̈(t+1); rad, rad/s,
        rad/s²) → the command for t + 1 (2N values: positions (rad), then velocities (rad/s)).
        Raises ValueError for a wrong length or a non-finite value (the state is unchanged)."""
    def reset(self) -> None:
        """Back to rest for a new trajectory (zero filter and hidden state, zero clamp counts)."""
    def report(self) -> ClampReport:
        """The clamps since the last reset (``filter_window`` 0)."""
    @property
    def window_len(self) -> int:
        """Values in one window: 3N(k + 1) for a model looking k points ahead (6N for k = 1)."""
    @property
    def lookahead(self) -> int:
        """Future desired points k in the window: the command for t + 1 needs the point t + k."""
    @property
    def command_len(self) -> int:
        """Values in one command (2N)."""

def window(
    pos: npt.NDArray[np.float64],
    vel: npt.NDArray[np.float64],
    acc: npt.NDArray[np.float64],
    pos_next: npt.NDArray[np.float64],
    vel_next: npt.NDArray[np.float64],
    acc_next: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """The 6N-element window from the desired samples at t and t + 1 (N values each)."""
