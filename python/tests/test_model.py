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


def test_a_stream_gives_the_raw_commands_clamped_and_restarts(model_path):
    m = foresight.Model(model_path)
    pos, vel, acc = desired()
    raw_p, raw_v, _, _ = m.feedforward(pos, vel, acc, raw=True)
    s = m.stream()
    assert (s.window_len, s.command_len, s.lookahead) == (42, 14, 1)
    for _ in range(2):
        s.reset()
        got = np.array(
            [s.step(foresight.window(pos[t], vel[t], acc[t], pos[t + 1], vel[t + 1], acc[t + 1])) for t in range(79)]
        )
        assert s.report()["total"] == 0  # the motion stays inside Baxter's limits
        assert np.array_equal(got[:, :7], raw_p[1:]) and np.array_equal(got[:, 7:], raw_v[1:])


def test_a_stream_clamps_into_the_limits(model_path):
    m = foresight.Model(model_path)
    lo = np.array([lim["lower"] for lim in m.limits])
    pos, vel, acc = desired(amp=0.0)
    pos[:] = lo - 0.2  # below every lower bound, moving further down
    vel[:] = -0.5
    s = m.stream()
    cmd = s.step(foresight.window(pos[0], vel[0], acc[0], pos[1], vel[1], acc[1]))
    assert np.array_equal(cmd[:7], lo) and np.all(cmd[7:] == 0.0)
    r = s.report()
    assert r["pos_clamped"] == [1] * 7 and r["vel_clamped"] == [1] * 7 and r["filter_window"] == 0


def test_stream_faults_are_value_errors_and_leave_the_state(model_path):
    m = foresight.Model(model_path)
    pos, vel, acc = desired()
    w = [foresight.window(pos[t], vel[t], acc[t], pos[t + 1], vel[t + 1], acc[t + 1]) for t in range(3)]
    a, b = m.stream(), m.stream()
    bad = w[1].copy()
    bad[4] = np.inf
    a.step(w[0]), b.step(w[0])
    with pytest.raises(ValueError, match=r"non-finite value in input window at row 0, column 4"):
        a.step(bad)
    with pytest.raises(ValueError, match="window of 41 and output of 14 values"):
        a.step(w[1][:41])
    assert np.array_equal(a.step(w[1]), b.step(w[1]))
    with pytest.raises(ValueError, match="vel has 7 values, pos has 6"):
        foresight.window(pos[0][:6], vel[0], acc[0], pos[1], vel[1], acc[1])
