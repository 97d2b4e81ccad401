"""foresight.ros: ROS trajectory points in, learned commands out (no ROS install needed)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

import foresight
from foresight import ros
from conftest import desired


def points_of(pos, vel, acc, times, form="dict"):
    out = []
    for i, t in enumerate(times):
        if form == "dict":
            sec = int(np.floor(t))
            stamp = {"sec": sec, "nanosec": int(round((t - sec) * 1e9))}
            out.append({"positions": list(pos[i]), "velocities": list(vel[i]), "accelerations": list(acc[i]), "time_from_start": stamp})
        else:
            out.append(
                SimpleNamespace(
                    positions=list(pos[i]),
                    velocities=[] if vel is None else list(vel[i]),
                    accelerations=[] if acc is None else list(acc[i]),
                    time_from_start=float(t),
                )
            )
    return out


def test_points_on_the_models_grid_give_feedforward_exactly(model_path):
    m = foresight.Model(model_path)
    pos, vel, acc = desired()
    times = np.arange(80) * m.dt
    pts, report = ros.rewrite_trajectory(m, points_of(pos, vel, acc, times), m.joints)
    cp, cv, ca, want = m.feedforward(pos, vel, acc)
    assert report["resampled"] is False and report["total"] == want["total"]
    assert np.array_equal([p["positions"] for p in pts], cp)
    assert np.array_equal([p["velocities"] for p in pts], cv)
    assert np.array_equal([p["accelerations"] for p in pts], ca)
    assert [ros.seconds(p["time_from_start"]) for p in pts] == pytest.approx(times, abs=1e-9)


def test_a_command_tail_adds_points_at_the_goal_past_the_end(sawyer_model_path):
    m = foresight.Model(sawyer_model_path)
    h = round(m.goal_blend["tail_s"] / m.dt)
    assert h == 10 and m.stream().tail == h
    pos, vel, acc = desired()
    cp, cv, ca, _ = m.feedforward(pos, vel, acc)
    assert cp.shape == (80 + h, 7)
    times = np.arange(80) * m.dt
    for grid in (times, times * 0.9):
        pts, _ = ros.rewrite_trajectory(m, points_of(pos, vel, acc, grid), m.joints)
        assert len(pts) == 80 + h
        # The caller's times, then the model's grid on past the last of them.
        got_t = np.array([ros.seconds(p["time_from_start"]) for p in pts])
        assert got_t[:80] == pytest.approx(grid, abs=1e-9)
        assert 0 < got_t[80] - grid[-1] <= 2 * m.dt
        assert np.diff(got_t[80:]) == pytest.approx(m.dt, abs=1e-9)
        # The last point is the goal.
        assert pts[-1]["positions"] == pytest.approx(pos[-1], abs=1e-9)
    pts, _ = ros.rewrite_trajectory(m, points_of(pos, vel, acc, times), m.joints)
    assert np.array_equal([p["positions"] for p in pts], cp)


def test_joints_are_matched_by_name_and_others_pass_through(model_path):
    m = foresight.Model(model_path)
    pos, vel, acc = desired()
    times = np.arange(80) * m.dt
    base, _ = ros.rewrite_trajectory(m, points_of(pos, vel, acc, times), m.joints)
    order = [3, 0, 6, 1, 5, 2, 4]
    names = [m.joints[k] for k in order] + ["head_pan"]
    extra = lambda x: np.hstack([x[:, order], np.full((80, 1), 0.25)])  # noqa: E731
    pts, _ = ros.rewrite_trajectory(m, points_of(extra(pos), extra(vel), extra(acc), times), names)
    got = np.array([p["positions"] for p in pts])
    assert np.array_equal(got[:, :7], np.array([p["positions"] for p in base])[:, order])
    assert np.all(got[:, 7] == 0.25)


def test_other_times_are_resampled_there_and_back(model_path):
    m = foresight.Model(model_path)
    fine_t = np.arange(80) * m.dt
    pos, vel, acc = desired()
    # A MoveIt-like plan: every 0.13 s, positions and velocities only, objects, float times.
    times = np.arange(0.0, fine_t[-1], 0.13)
    k = [int(round(t / m.dt)) for t in times]
    exact = lambda x: np.array([np.interp(times, fine_t, x[:, j]) for j in range(7)]).T  # noqa: E731
    pts, report = ros.rewrite_trajectory(m, points_of(exact(pos), exact(vel), None, times, form="obj"), m.joints)
    assert report["resampled"] is True and len(pts) == len(times)
    assert [ros.seconds(p["time_from_start"]) for p in pts] == pytest.approx(times, abs=1e-9)
    got = np.array([p["positions"] for p in pts])
    # The learned correction is small next to the motion; it is not zero.
    assert 1e-5 < np.abs(got - exact(pos)).max() < 0.1, k
    dense, _ = ros.rewrite_trajectory(m, points_of(exact(pos), exact(vel), None, times, form="obj"), m.joints, on_model_grid=True)
    assert len(dense) == int(np.ceil(times[-1] / m.dt - 1e-9)) + 1


def test_off_grid_points_get_the_command_accelerations_of_the_model_grid(model_path):
    """Points every 2 dt (not the model's grid, so resampled): each one falls on a grid sample,
    where the returned acceleration is feed-forward's matching acceleration of the resampled
    desired trajectory, not the desired acceleration passed through."""
    m = foresight.Model(model_path)
    pos, vel, acc = desired()
    fine_t = np.arange(80) * m.dt
    times, k = fine_t[::2], np.arange(0, 80, 2)
    pts, report = ros.rewrite_trajectory(m, points_of(pos[k], vel[k], acc[k], times), m.joints)
    assert report["resampled"] is True
    gp, gv, ga = ros.resample(times, pos[k], vel[k], acc[k], fine_t[: k[-1] + 1])
    _, _, ca, _ = m.feedforward(gp, gv, ga)
    got = np.array([p["accelerations"] for p in pts])
    assert np.allclose(got, ca[k], rtol=0, atol=1e-9)
    assert np.abs(got - acc[k]).max() > 1e-3


def test_resampled_commands_never_leave_the_joint_limits(model_path):
    """Moves that end near, on or past a joint's upper bound, at irregular times: the cubic back
    onto those times overshoots the bound between commands, so the final clamp must catch it.
    The joints come in another order with a joint the model does not know, which passes
    through unchanged."""
    m = foresight.Model(model_path)
    rng = np.random.default_rng(0)
    q0 = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])
    order = [3, 0, 6, 1, 5, 2, 4]
    names = [m.joints[k] for k in order] + ["head_pan"]
    caught = 0
    for _ in range(40):
        times = np.unique(np.round(np.concatenate([[0.0, 4.0], rng.uniform(0.0, 4.0, 25)]), 4))
        j = rng.integers(0, 7)
        goal = q0.copy()
        goal[j] = m.limits[j]["upper"] + rng.uniform(-0.05, 0.1)
        s = np.clip(times / 2.0, 0.0, 1.0)[:, None]
        pos = q0 + (goal - q0) * s**3 * (10 - 15 * s + 6 * s**2)
        msg = np.hstack([pos[:, order], np.full((len(times), 1), 0.25)])
        pts = [{"positions": list(p), "time_from_start": float(t)} for p, t in zip(msg, times)]
        out, report = ros.rewrite_trajectory(m, pts, names)
        got = {k: np.array([p[k] for p in out]) for k in ("positions", "velocities", "accelerations")}
        assert np.all(got["positions"][:, 7] == 0.25)
        for c, k in enumerate(order):
            lim = m.limits[k]
            assert lim["lower"] <= got["positions"][:, c].min() and got["positions"][:, c].max() <= lim["upper"]
            assert np.abs(got["velocities"][:, c]).max() <= lim["velocity"]
            if lim.get("acceleration") is not None:
                assert np.abs(got["accelerations"][:, c]).max() <= lim["acceleration"]
        caught += report["final_clamped"] > 0
        if report["final_clamped"] or report["total"]:
            with pytest.raises(ValueError, match="outside its limits"):
                ros.rewrite_trajectory(m, pts, names, raw=True)
    # The overshoot happens: some moves needed the final clamp.
    assert caught > 0


@pytest.mark.parametrize("with_acc", [False, True])
def test_resample_reproduces_polynomials(with_acc):
    """Cubic Hermite interpolation is exact for cubics, quintic for quintics (given exact
    derivatives at the knots); linear for straight lines."""
    rng = np.random.default_rng(4)
    c = rng.normal(size=(6, 2))
    deg = 5 if with_acc else 3
    def f(t, d=0):
        """The polynomial sum_k c_k t^k (2 channels) or its d-th derivative."""
        t = np.asarray(t, dtype=float)
        out = np.zeros((t.size, 2))
        for k in range(d, deg + 1):
            out += np.outer(math.factorial(k) / math.factorial(k - d) * t ** (k - d), c[k])
        return out

    knots = np.array([0.0, 0.3, 0.35, 0.9, 1.4])
    grid = np.linspace(0.0, 1.4, 29)
    p, v, a = ros.resample(knots, f(knots), f(knots, 1), f(knots, 2) if with_acc else None, grid)
    assert np.allclose(p, f(grid), atol=1e-12)
    assert np.allclose(v, f(grid, 1), atol=1e-10)
    if with_acc:
        assert np.allclose(a, f(grid, 2), atol=1e-8)
    line = np.outer(knots, [1.0, -2.0])
    p, v, a = ros.resample(knots, line, None, None, grid)
    assert np.allclose(p, np.outer(grid, [1.0, -2.0])) and np.allclose(v, [1.0, -2.0]) and np.all(a == 0)
    p, v, _ = ros.resample(knots, line, None, None, np.array([2.0]))
    assert np.allclose(p, line[-1]) and np.all(v == 0)  # past the end: the goal, at rest


def test_durations_in_every_ros_form():
    assert ros.seconds(1.5) == 1.5
    assert ros.seconds({"sec": 2, "nanosec": 500_000_000}) == 2.5
    assert ros.seconds(SimpleNamespace(secs=1, nsecs=250_000_000)) == 1.25
    assert ros.seconds(SimpleNamespace(nanoseconds=3_000_000_000)) == 3.0
    with pytest.raises(ValueError, match="not a duration"):
        ros.seconds("soon")


def test_unusable_points_are_value_errors(model_path):
    m = foresight.Model(model_path)
    pos, vel, acc = desired(t_len=5)
    times = np.arange(5) * m.dt
    pts = points_of(pos, vel, acc, times)
    with pytest.raises(ValueError, match="has no joint 'left_s0'"):
        ros.rewrite_trajectory(m, pts, ["a", "b", "c", "d", "e", "f", "g"])
    with pytest.raises(ValueError, match="at least 2"):
        ros.rewrite_trajectory(m, pts[:1], m.joints)
    with pytest.raises(ValueError, match="point 3: time_from_start"):
        ros.rewrite_trajectory(m, points_of(pos, vel, acc, [0, 0.1, 0.2, 0.2, 0.3]), m.joints)
    short = [dict(p, positions=p["positions"][:6]) for p in pts]
    with pytest.raises(ValueError, match="point 0: positions has 6 values for 7 joint names"):
        ros.rewrite_trajectory(m, short, m.joints)
