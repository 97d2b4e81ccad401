"""foresight.Model and foresight.Stream against the `foresight` command on the same files."""

import re

import numpy as np
import pytest

import foresight
from conftest import desired, read_csv, run, write_csv


def cli_feedforward(cli, model_path, tmp_path, pos, vel, acc, *flags):
    m = foresight.Model(model_path)
    src, out = tmp_path / "desired.csv", tmp_path / "commands.csv"
    write_csv(src, m.joints, pos, vel, acc)
    p = run(cli, "feedforward", "--model", model_path, "--in", src, "--out", out, "--allow-clamp", *flags)
    _, cp, cv, ca = read_csv(out, len(m.joints))
    return cp, cv, ca, p.stderr


def test_metadata_is_the_model_files(model_path):
    m = foresight.Model(model_path)
    assert m.joints == [f"left_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")]
    assert (m.dt, m.architecture, m.kind, m.robot) == (0.05, "fin_dwh", "inverse", "baxter_left")
    assert [lim["joint"] for lim in m.limits] == m.joints
    s1 = m.limits[1]
    assert s1["lower"] < -2.0 < 1.0 < s1["upper"] and s1["velocity"] > 0
    assert "fin_dwh" in repr(m)


@pytest.mark.parametrize("raw", [False, True])
def test_feedforward_gives_the_commands_numbers_bit_for_bit(cli, model_path, tmp_path, raw):
    pos, vel, acc = desired()
    m = foresight.Model(model_path)
    cp, cv, ca, report = m.feedforward(pos, vel, acc, raw=raw)
    want_p, want_v, want_a, stderr = cli_feedforward(cli, model_path, tmp_path, pos, vel, acc, *(["--raw"] if raw else []))
    assert cp.shape == pos.shape and cv.shape == vel.shape and ca.shape == acc.shape
    assert np.array_equal(cp, want_p) and np.array_equal(cv, want_v) and np.array_equal(ca, want_a)
    # A real correction, not the desired trajectory passed through.
    assert 1e-4 < np.abs(cp - pos).max() < 0.5
    if raw:
        assert report["checked"] is False and report["total"] == 0
        assert np.array_equal(ca, acc)
    else:
        # The acceleration matches the velocity command: the desired one plus numpy's
        # differences of the velocity correction (central inside, one-sided at the ends; no
        # limit clamps an acceleration: Baxter's model file knows no acceleration limit).
        assert all(lim.get("acceleration") is None for lim in m.limits)
        assert np.allclose(ca, acc + np.gradient(cv - vel, m.dt, axis=0), rtol=0, atol=1e-9)
        assert not np.allclose(ca, acc)
        said = re.search(r"Savitzky-Golay window (\d+), order 3; (\d+) values clamped", stderr)
        assert said, stderr
        assert (report["filter_window"], report["total"]) == (int(said[1]), int(said[2]))
        assert report["checked"] is True and report["joints"] == m.joints


def test_a_models_lead_moves_its_correction_as_the_command_does(cli, model_path, tmp_path):
    led = tmp_path / "led.safetensors"
    run(cli, "tune", "--model", model_path, "--set", "0.05", "--out", led)
    pos, vel, acc = desired()
    m0, m1 = foresight.Model(model_path), foresight.Model(led)
    assert (m0.lead_s, m1.lead_s) == (0.0, 0.05)
    cp, cv, ca, _ = m1.feedforward(pos, vel, acc)
    want_p, want_v, want_a, _ = cli_feedforward(cli, led, tmp_path, pos, vel, acc)
    assert np.array_equal(cp, want_p) and np.array_equal(cv, want_v) and np.array_equal(ca, want_a)
    # One sample (0.05 s) earlier: inside the trajectory, away from the filter's ends and the
    # goal blend, the correction is the lead-free one a row later (the filter is a convolution).
    p0 = m0.feedforward(pos, vel, acc)[0]
    assert np.allclose((cp - pos)[12:20], (p0 - pos)[13:21], rtol=0, atol=1e-12)
    assert not np.allclose(cp, p0)


def test_raw_commands_outside_the_joint_limits_are_refused_as_by_the_command(cli, model_path, tmp_path):
    pos, vel, acc = desired()
    m = foresight.Model(model_path)
    s0 = m.limits[0]
    # Past s0's upper bound from the middle of the motion on: the model keeps tracking it.
    pos[40:, 0] = s0["upper"] + 0.2
    vel[40:, 0] = acc[40:, 0] = 0.0
    with pytest.raises(ValueError, match=r"position of joint `left_s0` at sample \d+ is .* outside its limits"):
        m.feedforward(pos, vel, acc, raw=True)
    src, out = tmp_path / "desired.csv", tmp_path / "commands.csv"
    write_csv(src, m.joints, pos, vel, acc)
    p = run(cli, "feedforward", "--raw", "--model", model_path, "--in", src, "--out", out, check=False)
    assert p.returncode != 0 and "outside its limits" in p.stderr and not out.exists()
    # Clamped (not raw), the same input gives commands inside the limits.
    cp, _, _, report = m.feedforward(pos, vel, acc)
    assert report["total"] > 0 and cp[:, 0].max() <= s0["upper"]


def test_check_limits_refuses_exactly_what_clamp_changes(model_path):
    """Random commands around the joint limits (some exactly on a bound, with velocities
    pointing in or out): Model.check_limits raises exactly when Model.clamp changes a value,
    and what clamp returns lies within the limits by the rule written out here."""
    m = foresight.Model(model_path)
    lo = np.array([lim["lower"] for lim in m.limits])
    hi = np.array([lim["upper"] for lim in m.limits])
    vmax = np.array([lim["velocity"] for lim in m.limits])
    rng = np.random.default_rng(7)
    refused = 0
    for _ in range(200):
        t = int(rng.integers(1, 6))
        pos = rng.uniform(lo - 0.01, hi + 0.01, size=(t, 7))
        on = rng.random((t, 7)) < 0.2
        pos[on] = np.where(rng.random(on.sum()) < 0.5, lo[on.nonzero()[1]], hi[on.nonzero()[1]])
        if rng.random() < 0.5:
            pos = np.clip(pos, lo, hi)
        vel = rng.uniform(-1.05, 1.05, size=(t, 7)) * vmax
        acc = np.zeros((t, 7))
        p, v, a, report = m.clamp(pos, vel, acc)
        outward = ((p >= hi) & (v > 0)) | ((p <= lo) & (v < 0))
        assert np.all((lo <= p) & (p <= hi) & (np.abs(v) <= vmax) & ~outward)
        changed = not (np.array_equal(p, pos) and np.array_equal(v, vel))
        assert changed == (report["total"] > 0)
        try:
            m.check_limits(pos, vel, acc)
            assert not changed
        except ValueError as e:
            assert changed and "outside its limits" in str(e), e
            refused += 1
        m.check_limits(p, v, a)
    assert 0 < refused < 200


def test_non_contiguous_and_float_views_give_the_same_numbers(model_path):
    pos, vel, acc = desired()
    m = foresight.Model(model_path)
    a = m.feedforward(pos, vel, acc)
    wide = [np.repeat(x, 2, axis=1)[:, ::2] for x in (pos, vel, acc)]
    b = m.feedforward(*wide)
    assert all(np.array_equal(x, y) for x, y in zip(a[:3], b[:3]))


def cli_error(cli, *args):
    p = run(cli, *args, check=False)
    assert p.returncode != 0
    first = p.stderr.splitlines()[0]
    assert first.startswith("error: ")
    return first[len("error: ") :]


def test_errors_are_exceptions_with_the_commands_messages(cli, models, tmp_path):
    model, fin, data = models
    pos, vel, acc = desired()
    src = tmp_path / "d.csv"
    write_csv(src, foresight.Model(model).joints, pos, vel, acc)
    ff = lambda m: ("feedforward", "--model", m, "--in", src, "--out", tmp_path / "o.csv")  # noqa: E731
    missing = tmp_path / "missing.safetensors"
    with pytest.raises(FileNotFoundError) as e:
        foresight.Model(missing)
    assert str(e.value) == cli_error(cli, *ff(missing))
    with pytest.raises(ValueError) as e:
        foresight.Model(data)
    assert str(e.value) == cli_error(cli, *ff(data))
    forward = foresight.Model(fin)
    assert forward.kind == "forward"
    with pytest.raises(ValueError) as e:
        forward.feedforward(pos, vel, acc)
    assert str(e.value) == cli_error(cli, *ff(fin))
    with pytest.raises(ValueError, match="forward model"):
        forward.stream()


def test_bad_arrays_are_value_errors(model_path):
    m = foresight.Model(model_path)
    pos, vel, acc = desired()
    with pytest.raises(ValueError, match=r"pos has shape \(80, 6\); the model has 7 joints"):
        m.feedforward(pos[:, :6], vel[:, :6], acc[:, :6])
    with pytest.raises(ValueError, match="must be equal"):
        m.feedforward(pos, vel[:-1], acc)
    bad = pos.copy()
    bad[10, 2] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        m.feedforward(bad, vel, acc)


# The stream: Model.stream against a numpy reference written out from the documented rules.

LEAD_S = 0.0625  # 1.25 samples at 0.05 s: the lead interpolates between two corrections


@pytest.fixture(scope="module")
def led_model(cli, model_path, tmp_path_factory):
    """The session's model with a fractional lead set (`foresight tune --set`)."""
    path = tmp_path_factory.mktemp("led") / "led.safetensors"
    run(cli, "tune", "--model", model_path, "--set", LEAD_S, "--out", path)
    return path


def stopping(t_len=81, dt=0.05):
    """A point-to-point motion (minimum jerk) of Baxter's left arm ending at rest, whose joint
    speed peaks once, in the middle (sample 40), so its final deceleration lasts 2 s."""
    q0 = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])
    dq = np.array([0.4, 0.3, -0.4, 0.5, 0.4, -0.4, 0.5])
    duration = (t_len - 1) * dt
    tau = (np.arange(t_len) * dt / duration)[:, None]
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / duration
    dds = (60 * tau - 180 * tau**2 + 120 * tau**3) / duration**2
    return q0 + dq * s, dq * ds, dq * dds


def decel_s(vel, dt):
    """The final deceleration (s): walking back from the last sample while the joint speed
    (norm of θ̇ over the joints) does not decrease backwards."""
    speed = np.linalg.norm(vel, axis=1)
    peak = len(vel) - 1
    while peak > 0 and speed[peak - 1] >= speed[peak]:
        peak -= 1
    return (len(vel) - 1 - peak) * dt


def stream_reference(m, pos, vel, acc, decel=None):
    """The commands a stream should send for rows 0 … T − 1, from the model's raw commands
    (`feedforward(raw=True)`), in numpy: (a) the correction advanced by lead_s, (b) the goal
    blend (skipped for decel=None), (c) the matching acceleration, (d) the limit clamp.
    Returns (pos, vel, acc) and the clamp counts per joint of rows 1 … T − 1."""
    t_len, dt = len(pos), m.dt
    raw_p, raw_v, _, _ = m.feedforward(pos, vel, acc, raw=True)
    lead = m.lead_s / dt
    cmd = []
    for raw, d in ((raw_p, pos), (raw_v, vel)):
        c = raw - d
        out = raw.copy()
        for t in range(1, t_len):
            x = min(t + lead, t_len - 1)
            i0 = int(np.floor(x))
            f = x - i0
            i1 = min(i0 + 1, t_len - 1)
            out[t] = d[t] + (1 - f) * c[i0] + f * c[i1]
        cmd.append(out)
    if decel is not None:
        gb = m.goal_blend
        blend_s = np.clip(gb["decel_share"] * max(decel - gb["decel_offset_s"], 0.0), gb["min_s"], gb["max_s"])
        k = int(np.clip(np.floor(blend_s / dt + 0.5), 1, t_len))  # rounded half away from 0
        for t in range(t_len - k, t_len):
            x = (t - (t_len - k) + 1) / k
            kept = 1 - x * x * (3 - 2 * x)
            for out, d in zip(cmd, (pos, vel)):
                out[t] = d[t] + kept * (out[t] - d[t])
    cp, cv = cmd
    c = cv - vel
    rate = np.empty_like(c)
    rate[1:-1] = (c[2:] - c[:-2]) / (2 * dt)
    rate[0] = (c[1] - c[0]) / dt
    rate[-1] = (c[-1] - c[-2]) / dt
    ca = acc + rate
    lo, hi, vmax = (np.array([lim[k] for lim in m.limits]) for k in ("lower", "upper", "velocity"))
    amax = np.array([np.inf if lim["acceleration"] is None else lim["acceleration"] for lim in m.limits])
    p = np.clip(cp, lo, hi)
    v = np.clip(cv, np.where(cp <= lo, 0.0, -vmax), np.where(cp >= hi, 0.0, vmax))
    a = np.clip(ca, -amax, amax)
    counts = {
        f"{k}_clamped": list((x[1:] != y[1:]).sum(axis=0)) for k, x, y in (("pos", p, cp), ("vel", v, cv), ("acc", a, ca))
    }
    return p, v, a, counts


def run_stream(s, pos, vel, acc, ticks):
    """The commands for t + 1 of the ticks t (a range, continuing the stream's count): each
    window the desired points t … t + points − 1, the final point repeated past the end; rows
    of 3N values."""
    rows = [np.minimum(np.arange(t, t + s.points), len(pos) - 1) for t in ticks]
    return np.array([s.step(foresight.window(pos[r], vel[r], acc[r])) for r in rows])


def test_a_streams_sizes_follow_the_lead(model_path, led_model):
    m0, m1 = foresight.Model(model_path), foresight.Model(led_model)
    assert (m0.lead_s, m1.lead_s) == (0.0, LEAD_S)
    # tune --set leaves the blend: the arm's rule (Baxter's, unless the default changes).
    gb = m1.goal_blend
    keys = {"decel_share", "decel_offset_s", "min_s", "max_s", "tail_s"}
    assert gb == m0.goal_blend and set(gb) == keys and gb["tail_s"] == 0.0
    assert 0 <= gb["min_s"] <= gb["max_s"] and gb["decel_share"] >= 0 and gb["decel_offset_s"] >= 0
    s0, s1 = m0.stream(), m1.stream()
    # k = 1; D = ceil(lead / dt) + 1: 1 without a lead, 3 with 1.25 samples.
    assert (s0.lookahead, s0.delay, s0.points, s0.window_len, s0.command_len) == (1, 1, 3, 63, 21)
    assert (s1.lookahead, s1.delay, s1.points, s1.window_len, s1.command_len) == (1, 3, 5, 105, 21)
    assert (s0.tail, s1.tail) == (0, 0)


@pytest.mark.parametrize("led", [True, False], ids=["lead 1.25 samples", "no lead"])
def test_a_stream_sends_the_reference_commands_and_holds_the_goal(model_path, led_model, led):
    """With set_end, the stream's commands for t + 1 = 1 … T − 1 are the numpy reference's
    (the model's raw commands led, blended onto the goal, given the matching acceleration and
    clamped), to 1e-12: bit equality is not expected, numpy may order the arithmetic differently.
    After the end, it sends the final desired point itself."""
    m = foresight.Model(led_model if led else model_path)
    pos, vel, acc = stopping()
    t_len, n = pos.shape
    decel = decel_s(vel, m.dt)
    assert decel == pytest.approx(2.0)
    ref_p, ref_v, ref_a, counts = stream_reference(m, pos, vel, acc, decel)
    s = m.stream()
    s.reset()
    s.set_end(t_len, decel)
    got = run_stream(s, pos, vel, acc, range(t_len - 1))
    assert got.shape == (t_len - 1, 3 * n)
    for part, ref in zip((got[:, :n], got[:, n : 2 * n], got[:, 2 * n :]), (ref_p, ref_v, ref_a)):
        assert np.allclose(part, ref[1:], rtol=0, atol=1e-12)
    r = s.report()
    assert {k: r[k] for k in counts} == counts and r["filter_window"] == 0 and r["joints"] == m.joints
    # A real correction, led when the model has a lead, and blended away at the goal.
    raw_p = m.feedforward(pos, vel, acc, raw=True)[0]
    assert 1e-4 < np.abs(got[:, :n] - pos[1:]).max() < 0.5
    assert (np.abs(ref_p[1:40] - raw_p[1:40]).max() > 1e-5) == led
    assert np.array_equal(got[-1, : 2 * n], np.concatenate([pos[-1], vel[-1]]))  # kept 0 at T − 1
    # After the end (t + 1 ≥ T): the desired final point, held.
    held = run_stream(s, pos, vel, acc, range(t_len - 1, t_len + 3))
    assert np.array_equal(held, np.tile(np.concatenate([pos[-1], vel[-1], acc[-1]]), (4, 1)))


def test_a_stream_restarts_after_reset(led_model):
    """A second pass after reset (and set_end again) sends the same commands; a pass after
    reset without set_end has no end: the lead-only reference (no goal blend) wherever the
    lead and the acceleration stay inside the trajectory, and no blend onto the goal."""
    m = foresight.Model(led_model)
    pos, vel, acc = stopping()
    t_len, n = pos.shape
    decel = decel_s(vel, m.dt)
    s = m.stream()
    passes = []
    for k in range(2):
        s.reset()
        # The second pass lets the stream measure the deceleration from the velocities.
        s.set_end(t_len, decel) if k == 0 else s.set_end_for(vel)
        passes.append(run_stream(s, pos, vel, acc, range(t_len - 1)))
    assert np.array_equal(passes[0], passes[1])
    s.reset()
    free = run_stream(s, pos, vel, acc, range(t_len - 1))
    assert s.report()["total"] == 0
    ref_p, ref_v, ref_a, _ = stream_reference(m, pos, vel, acc)
    # Rows up to T − 2 − ceil(lead): their lead and next velocity need only points ≤ T − 1.
    last = t_len - 2 - int(np.ceil(m.lead_s / m.dt))
    for part, ref in zip((free[:, :n], free[:, n : 2 * n], free[:, 2 * n :]), (ref_p, ref_v, ref_a)):
        assert np.allclose(part[:last], ref[1 : last + 1], rtol=0, atol=1e-12)
    assert not np.allclose(free[-1, :n], pos[-1], rtol=0, atol=1e-6)


def test_a_stream_clamps_into_the_limits(led_model):
    m = foresight.Model(led_model)
    lo = np.array([lim["lower"] for lim in m.limits])
    pos, vel, acc = desired(amp=0.0)
    pos[:] = lo - 0.2  # below every lower bound, moving further down
    vel[:] = -0.5
    s = m.stream()
    rows = np.arange(s.points)
    cmd = s.step(foresight.window(pos[rows], vel[rows], acc[rows]))
    assert cmd.shape == (21,)
    assert np.array_equal(cmd[:7], lo) and np.all(cmd[7:14] == 0.0)
    r = s.report()
    assert r["pos_clamped"] == [1] * 7 and r["vel_clamped"] == [1] * 7 and r["acc_clamped"] == [0] * 7
    assert r["filter_window"] == 0 and r["total"] == 14


def test_stream_faults_are_value_errors_and_leave_the_state(led_model):
    m = foresight.Model(led_model)
    pos, vel, acc = desired()
    a, b = m.stream(), m.stream()
    w = [foresight.window(pos[t : t + a.points], vel[t : t + a.points], acc[t : t + a.points]) for t in range(3)]
    bad = w[1].copy()
    bad[4] = np.inf
    a.step(w[0]), b.step(w[0])
    with pytest.raises(ValueError, match=r"non-finite value in input window at row 0, column 4"):
        a.step(bad)
    with pytest.raises(ValueError, match=r"window of 41 and output of 21 values; the model needs 105 and 21"):
        a.step(w[1][:41])
    assert np.array_equal(a.step(w[1]), b.step(w[1]))
    assert np.array_equal(a.step(w[2]), b.step(w[2]))


def test_set_end_refusals_are_value_errors_and_leave_the_state(led_model):
    m = foresight.Model(led_model)
    pos, vel, acc = stopping()
    t_len = len(pos)
    a, b = m.stream(), m.stream()
    with pytest.raises(ValueError, match="stream end refused: a trajectory of fewer than 2 points"):
        a.set_end(1, 1.0)
    for bad in (np.nan, np.inf, -0.1):
        with pytest.raises(ValueError, match="stream end refused: the final deceleration must last a finite"):
            a.set_end(t_len, bad)
    with pytest.raises(ValueError, match=r"^vel has shape \(81, 6\); the model has 7 joints$"):
        a.set_end_for(vel[:, :6])
    with pytest.raises(ValueError, match=r"^vel has shape \(81,\); it must be 2-D"):
        a.set_end_for(vel[:, 0])
    # T − 2 ticks in, the command for the final point is computed: too late for any blend.
    run_stream(a, pos, vel, acc, range(t_len - 2)), run_stream(b, pos, vel, acc, range(t_len - 2))
    with pytest.raises(ValueError, match="stream end refused: too late"):
        a.set_end(t_len, 2.0)
    more = range(t_len - 2, t_len + 2)
    assert np.array_equal(run_stream(a, pos, vel, acc, more), run_stream(b, pos, vel, acc, more))


def test_window_lays_out_points_and_refuses_bad_shapes():
    pos, vel, acc = desired()
    w = foresight.window(pos[:3], vel[:3], acc[:3])
    assert np.array_equal(w, np.concatenate([np.concatenate([pos[t], vel[t], acc[t]]) for t in range(3)]))
    # Views (strided, Fortran order) give the same window.
    f = [np.asfortranarray(x[:6:2]) for x in (pos, vel, acc)]
    assert np.array_equal(foresight.window(*f), foresight.window(pos[[0, 2, 4]], vel[[0, 2, 4]], acc[[0, 2, 4]]))
    with pytest.raises(ValueError, match=r"^vel has shape \(3, 7\), pos has \(3, 6\); they must be equal$"):
        foresight.window(pos[:3, :6], vel[:3], acc[:3, :6])
    with pytest.raises(ValueError, match=r"^acc has shape \(2, 7\), pos has \(3, 7\); they must be equal$"):
        foresight.window(pos[:3], vel[:3], acc[:2])
    with pytest.raises(ValueError, match=r"^pos has shape \(7,\); it must be 2-D \(P points, N joints\)$"):
        foresight.window(pos[0], vel[0], acc[0])
    with pytest.raises(ValueError, match=r"^vel has shape \(1, 3, 7\); it must be 2-D"):
        foresight.window(pos[:3], vel[None, :3], acc[:3])


# A payload head (`foresight train --init --payload-head`): batch feed-forward applies it as the
# command does; the stream refuses it.


def test_a_payload_head_shifts_the_commands_as_the_command_does_and_the_stream_refuses_it(cli, model_path, tmp_path):
    logs, head = tmp_path / "payload.fsd", tmp_path / "head.safetensors"
    run(cli, "collect", "--minutes", "1", "--seed", "4", "--payload", "1.1", "--out", logs)
    p = run(cli, "train", "--model", "fin-dwh", "--data", logs, "--init", model_path, "--payload-head", "--out", head)
    rms = re.search(r"RMS (\d+\.\d+) → (\d+\.\d+) rad", p.stdout)
    assert rms and float(rms[2]) < float(rms[1]), p.stdout
    pos, vel, acc = desired()
    plain, headed = foresight.Model(model_path), foresight.Model(head)
    bp, _, _, _ = plain.feedforward(pos, vel, acc)
    hp, hv, ha, _ = headed.feedforward(pos, vel, acc)
    want_p, want_v, want_a, _ = cli_feedforward(cli, head, tmp_path, pos, vel, acc)
    assert np.array_equal(hp, want_p) and np.array_equal(hv, want_v) and np.array_equal(ha, want_a)
    # The payload sags the arm: the head moves the commands by more than a milliradian.
    assert np.abs(hp - bp).max() > 1e-3
    for j, lim in enumerate(headed.limits):
        assert np.all((lim["lower"] <= hp[:, j]) & (hp[:, j] <= lim["upper"]))
    with pytest.raises(ValueError, match="payload head"):
        headed.stream()
