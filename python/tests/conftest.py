"""Fixtures: the `foresight` command-line binary and a FIN-DWH model it trains in seconds.

The binary is `$FORESIGHT_BIN`, else `target/release/foresight` of this repository (built with
`cargo build --release -p foresight` when missing). The model is trained on two minutes of
simulated data (`foresight collect`, `foresight train --quick`), so the tests use a real model
file as the command writes it.
"""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]


def run(*args, check=True):
    """Runs a command; returns the completed process (stdout and stderr as text)."""
    p = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"{args} failed ({p.returncode}):\n{p.stdout}{p.stderr}")
    return p


@pytest.fixture(scope="session")
def cli() -> Path:
    path = Path(os.environ.get("FORESIGHT_BIN", REPO / "target" / "release" / "foresight"))
    if not path.exists():
        run("cargo", "build", "--release", "-p", "foresight", "--manifest-path", REPO / "Cargo.toml")
    assert path.exists(), f"no foresight binary at {path}"
    return path


@pytest.fixture(scope="session")
def models(cli, tmp_path_factory):
    """(FIN-DWH model, its FIN, the dataset), trained once per session."""
    d = tmp_path_factory.mktemp("models")
    data, model = d / "train.fsd", d / "fin_dwh.safetensors"
    run(cli, "collect", "--minutes", "2", "--seed", "3", "--out", data)
    run(cli, "train", "--model", "fin-dwh", "--data", data, "--quick", "--quiet", "--out", model)
    return model, d / "fin_dwh.fin.safetensors", data


@pytest.fixture(scope="session")
def model_path(models):
    return models[0]


@pytest.fixture(scope="session")
def sawyer_model_path(cli, tmp_path_factory):
    """A FIN-DWH model of the simulated Sawyer (one minute of data), whose goal blend has
    Sawyer's command tail of 0.5 s."""
    d = tmp_path_factory.mktemp("sawyer")
    data, model = d / "train.fsd", d / "fin_dwh.safetensors"
    run(cli, "collect", "--profile", "sawyer", "--minutes", "1", "--seed", "3", "--out", data)
    run(cli, "train", "--model", "fin-dwh", "--data", data, "--quick", "--quiet", "--out", model)
    return model


def desired(t_len=80, dt=0.05, amp=0.3):
    """A smooth motion of Baxter's left arm around a reachable pose (rad, rad/s, rad/s²)."""
    q0 = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])
    t = np.arange(t_len)[:, None] * dt
    w = np.linspace(1.0, 2.2, 7)[None, :]
    phase = np.arange(7)[None, :] * 0.4
    pos = q0 + amp * np.sin(w * t + phase)
    vel = amp * w * np.cos(w * t + phase)
    acc = -amp * w**2 * np.sin(w * t + phase)
    return pos, vel, acc


def write_csv(path, joints, pos, vel, acc, t0=0.0, dt=0.05):
    """The trajectory CSV format of `foresight feedforward` (repr: exact round trip)."""
    header = ["t"] + [f"{j}_{k}" for k in ("pos", "vel", "acc") for j in joints]
    lines = [",".join(header)]
    for i in range(len(pos)):
        row = [t0 + i * dt, *pos[i], *vel[i], *acc[i]]
        lines.append(",".join(repr(float(v)) for v in row))
    Path(path).write_text("\n".join(lines) + "\n")


def read_csv(path, n):
    """(times, pos, vel, acc) from a trajectory CSV of n joints."""
    rows = np.array(
        [[float(v) for v in line.split(",")] for line in Path(path).read_text().splitlines()[1:] if line]
    )
    return rows[:, 0], rows[:, 1 : 1 + n], rows[:, 1 + n : 1 + 2 * n], rows[:, 1 + 2 * n :]
