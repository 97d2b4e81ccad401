//! Seeded random models for deploy's integration tests, drawn with the fuzz harness's
//! generator (deploy has no random-number dependency).

#![allow(dead_code)]

use crate::fuzz::Rng;
use deploy::{Arch, ModelFile, Norm, Param, Params, RobotInfo};
use robot::JointLimit;

/// A model of `arch` over the joints `j0 … j{n-1}` with the given limits: weights uniform in
/// ±`weight` (LTI coefficients in ±0.3, so most filters are stable but not all), input and
/// output standardisation with random means and standard deviations in [0.05, 2).
pub fn model(arch: Arch, limits: &[JointLimit], weight: f32, rng: &mut Rng) -> ModelFile {
    let n = limits.len();
    let mut stats = |k: usize| -> (Vec<f64>, Vec<f64>) {
        (
            (0..k).map(|_| rng.range(-1.0, 1.0)).collect(),
            (0..k).map(|_| rng.range(0.05, 2.0)).collect(),
        )
    };
    let ((in_mean, in_std), (out_mean, out_std)) = (stats(6 * n), stats(2 * n));
    let list = arch
        .specs(n, 1)
        .into_iter()
        .map(|s| {
            let bound = if s.name.ends_with("_coeff") {
                0.3
            } else {
                weight
            };
            let count = s.shape.iter().product();
            Param {
                data: (0..count)
                    .map(|_| rng.range(-1.0, 1.0) as f32 * bound)
                    .collect(),
                name: s.name,
                shape: s.shape,
            }
        })
        .collect();
    let fin = (arch == Arch::FinDwh).then(|| Box::new(model(Arch::Fin, limits, weight, rng)));
    ModelFile {
        arch,
        robot: RobotInfo {
            name: "fuzz_arm".into(),
            limits: limits.to_vec(),
            goal_blend: Default::default(),
            payload_head: None,
        },
        joints: (0..n).map(|j| format!("j{j}")).collect(),
        dt: 0.05,
        lookahead: 1,
        norm: Norm {
            in_mean,
            in_std,
            out_mean,
            out_std,
        },
        params: Params { list },
        fin,
        fin_steps: 1,
        lead_s: 0.0,
        train: None,
    }
}

/// A joint limit with bounds [lower, upper] (rad), velocity limit (rad/s) and, optionally, an
/// acceleration limit (rad/s²).
pub fn limit(lower: f64, upper: f64, velocity: f64, acceleration: Option<f64>) -> JointLimit {
    JointLimit {
        lower,
        upper,
        velocity,
        effort: 50.0,
        acceleration,
    }
}
