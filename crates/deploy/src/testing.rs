//! Deterministic synthetic models (seeded weights, not trained) for tests and benchmarks, here
//! and in the C and Python clients' tests (no random-number crate needed).

use crate::arch::Arch;
use crate::model_file::{ModelFile, RobotInfo};
use crate::norm::Norm;
use crate::params::{Param, Params};
use robot::JointLimit;

/// SplitMix64 values mapped into (−bound, bound).
fn values(seed: u64, count: usize, bound: f32) -> Vec<f32> {
    let mut z = seed;
    (0..count)
        .map(|_| {
            z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            x ^= x >> 31;
            ((x >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0) * bound
        })
        .collect()
}

/// A joint limit no test command reaches: ±10 rad, 100 rad/s, 100 N m, no acceleration limit.
pub fn wide_limit() -> JointLimit {
    JointLimit {
        lower: -10.0,
        upper: 10.0,
        velocity: 100.0,
        effort: 100.0,
        acceleration: None,
    }
}

/// A model of `arch` over `n` joints with the paper's window (lookahead 1), unit
/// standardisation and seeded weights.
pub fn model(arch: Arch, n: usize, seed: u64) -> ModelFile {
    model_looking_ahead(arch, n, 1, seed)
}

/// [`model`] with `lookahead` future points in its window; a FIN-DWH's FIN keeps the paper's
/// window (it reads the first 6N values).
pub fn model_looking_ahead(arch: Arch, n: usize, lookahead: usize, seed: u64) -> ModelFile {
    model_with_fin_steps(arch, n, lookahead, 1, seed)
}

/// [`model_looking_ahead`] whose FIN-DWH reads `fin_steps` FIN predictions
/// ([`ModelFile::fin_steps`]; at most `lookahead`, the FIN keeping the paper's window).
pub fn model_with_fin_steps(
    arch: Arch,
    n: usize,
    lookahead: usize,
    fin_steps: usize,
    seed: u64,
) -> ModelFile {
    let unit = |k: usize| (vec![0.0; k], vec![1.0; k]);
    let w = crate::window::width(n, lookahead);
    let ((in_mean, in_std), (out_mean, out_std)) = (unit(w), unit(2 * n));
    let list = arch
        .specs_steps(n, lookahead, fin_steps)
        .into_iter()
        .enumerate()
        .map(|(k, s)| {
            let count = s.shape.iter().product();
            let bound = if s.name.ends_with("_coeff") {
                0.01
            } else {
                0.3
            };
            Param {
                data: values(seed * 1000 + k as u64, count, bound),
                name: s.name,
                shape: s.shape,
            }
        })
        .collect();
    let joints: Vec<String> = (0..n).map(|j| format!("j{j}")).collect();
    let limit = JointLimit {
        lower: -2.0,
        upper: 2.0,
        velocity: 1.5,
        effort: 10.0,
        acceleration: None,
    };
    ModelFile {
        arch,
        robot: RobotInfo {
            name: "test_arm".into(),
            limits: vec![limit; n],
            goal_blend: Default::default(),
            payload_head: None,
        },
        joints,
        dt: 0.05,
        lookahead,
        norm: Norm {
            in_mean,
            in_std,
            out_mean,
            out_std,
        },
        params: Params { list },
        fin: (arch == Arch::FinDwh).then(|| Box::new(model(Arch::Fin, n, seed + 1))),
        fin_steps,
        lead_s: 0.0,
        train: None,
    }
}
