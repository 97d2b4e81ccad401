//! A synthetic dataset: smooth desired motions of 7 joints executed by a known, coupled,
//! lagging linear plant, so training can be checked without the simulator.

#![allow(dead_code)]

use deploy::Arch;
use learn::{RunOptions, TrainConfig};
use nalgebra::DMatrix;
use record::{Dataset, DatasetMeta, Recording, DATASET_VERSION};
use traj::Trajectory;

pub const N: usize = 7;
pub const DT: f64 = 0.05;

pub fn joints() -> Vec<String> {
    (0..N).map(|j| format!("j{j}")).collect()
}

/// A sum-of-sines desired trajectory of `len` samples (rad, rad/s, rad/s²).
pub fn desired(len: usize, seed: u64) -> Trajectory {
    let mut tr = Trajectory::zeros(DT, joints(), len);
    for j in 0..N {
        let k = (seed * 7 + j as u64) as f64;
        let (a1, w1, p1) = (0.4 + 0.1 * (k * 1.3).sin(), 1.0 + 0.5 * (k * 0.7).cos(), k);
        let (a2, w2, p2) = (0.2, 2.3 + 0.3 * (k * 0.3).sin(), 2.0 * k);
        for t in 0..len {
            let s = t as f64 * DT;
            tr.pos[(t, j)] = a1 * (w1 * s + p1).sin() + a2 * (w2 * s + p2).sin();
            tr.vel[(t, j)] = a1 * w1 * (w1 * s + p1).cos() + a2 * w2 * (w2 * s + p2).cos();
            tr.acc[(t, j)] =
                -a1 * w1 * w1 * (w1 * s + p1).sin() - a2 * w2 * w2 * (w2 * s + p2).sin();
        }
    }
    tr
}

/// The plant: per joint a second-order lag of the commanded position, plus a small coupling
/// to the neighbouring joint; velocity and acceleration by finite differences.
pub fn execute(cmd: &Trajectory, extra: usize) -> Trajectory {
    let len = cmd.len() + extra;
    let mut p = DMatrix::zeros(len, N);
    for j in 0..N {
        p[(0, j)] = cmd.pos[(0, j)];
        p[(1, j)] = cmd.pos[(0, j)];
    }
    for t in 2..len {
        for j in 0..N {
            let c = cmd.pos[((t - 1).min(cmd.len() - 1), j)];
            let nb = cmd.vel[((t - 1).min(cmd.len() - 1), (j + 1) % N)];
            p[(t, j)] = 1.2 * p[(t - 1, j)] - 0.45 * p[(t - 2, j)] + 0.25 * c + 0.01 * nb;
        }
    }
    let mut v = DMatrix::zeros(len, N);
    let mut a = DMatrix::zeros(len, N);
    for t in 1..len {
        for j in 0..N {
            v[(t, j)] = (p[(t, j)] - p[(t - 1, j)]) / DT;
        }
    }
    for t in 1..len {
        for j in 0..N {
            a[(t, j)] = (v[(t, j)] - v[(t - 1, j)]) / DT;
        }
    }
    Trajectory {
        dt: DT,
        joints: joints(),
        pos: p,
        vel: v,
        acc: a,
    }
}

/// `records` recordings of 40–59 samples each.
pub fn dataset(records: usize) -> Dataset {
    dataset_with(records, |r| 40 + (r * 7) % 20)
}

/// `records` recordings of `len` samples each.
pub fn dataset_len(records: usize, len: usize) -> Dataset {
    dataset_with(records, |_| len)
}

fn dataset_with(records: usize, len: impl Fn(usize) -> usize) -> Dataset {
    let recs = (0..records)
        .map(|r| {
            let d = desired(len(r), r as u64);
            let achieved = execute(&d, 5);
            Recording {
                command: d.clone(),
                desired: d,
                achieved,
                payload_kg: 0.0,
                speed: 1.0,
                extra_s: 0.25,
            }
        })
        .collect();
    Dataset {
        meta: DatasetMeta {
            version: DATASET_VERSION,
            robot: "synthetic".into(),
            dt: DT,
            joints: joints(),
            limits: vec![limit(); joints().len()],
            profile: "linear-lag".into(),
            seed: 0,
            mode: "position".into(),
            goal_blend: Default::default(),
        },
        records: recs,
    }
}

/// Wide limits for the synthetic arm (±3 rad, 5 rad/s).
pub fn limit() -> robot::JointLimit {
    robot::JointLimit {
        lower: -3.0,
        upper: 3.0,
        velocity: 5.0,
        effort: 50.0,
        acceleration: None,
    }
}

/// The synthetic arm as a model file names it.
pub fn robot() -> deploy::RobotInfo {
    deploy::RobotInfo {
        name: "synthetic".into(),
        limits: vec![limit(); joints().len()],
        goal_blend: Default::default(),
        payload_head: None,
    }
}

/// Small, fast training options for `arch` (seed 7, no early stop within `epochs`).
pub fn cfg(arch: Arch, epochs: usize) -> TrainConfig {
    TrainConfig {
        epochs,
        lr: 3e-3,
        batch: if arch.is_sequence() { 4 } else { 32 },
        patience: 100,
        seed: 7,
        ..TrainConfig::paper(arch)
    }
}

/// No progress reports, no resume.
pub const QUIET: RunOptions = RunOptions {
    progress: None,
    resume: false,
};

/// Each epoch's (training, validation) MSE from a run's loss curve.
pub fn history(out: &std::path::Path) -> Vec<(f64, f64)> {
    let csv = std::fs::read_to_string(out.with_extension("loss.csv")).unwrap();
    csv.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            (f[1], f[2])
        })
        .collect()
}
