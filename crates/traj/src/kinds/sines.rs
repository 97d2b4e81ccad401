//! Sums of sines under a smooth envelope: joint j follows
//! `c_j + α_j E(τ) Σ_k a_jk sin(2π f_jk t + φ_jk)`, τ = t / T, with the envelope
//! `E(τ) = 64 τ³ (1 − τ)³` (1 at mid-motion; value, first and second derivative zero at both
//! ends, so the motion is rest to rest). Three components per joint, f ∈ [0.1, 0.35) Hz,
//! a ∈ [0.3, 1), φ uniform; T uniform in [min_duration, 2 max_duration] s on whole steps. One
//! scale α for all joints brings the fastest sampled joint speed to its cap (or the largest
//! sampled acceleration to `acc_max`); a joint whose swing would leave its shrunk limits around
//! its centre c_j (uniform in them) is scaled down further. Velocities and accelerations are the
//! analytic derivatives.

use rand::Rng;
use std::f64::consts::TAU;

use super::check::caps;
use crate::error::TrajError;
use crate::generator::{Generator, Sample};
use crate::Trajectory;

/// Sine components per joint.
const COMPONENTS: usize = 3;
/// Frequencies (Hz) and amplitudes (before scaling) of the components.
const FREQ_HZ: std::ops::Range<f64> = 0.1..0.35;
const AMPLITUDE: std::ops::Range<f64> = 0.3..1.0;

/// E, dE/dτ and d²E/dτ² of the envelope 64 τ³ (1 − τ)³.
fn envelope(tau: f64) -> [f64; 3] {
    let (u, w) = (tau, 1.0 - tau);
    [
        64.0 * u.powi(3) * w.powi(3),
        192.0 * u * u * w * w * (w - u),
        384.0 * u * w * ((w - u).powi(2) - u * w),
    ]
}

/// One draw at maximum joint speed `speed` (rad/s).
pub(super) fn draw<R: Rng>(
    gen: &mut Generator<'_>,
    rng: &mut R,
    speed: f64,
) -> Result<Option<Sample>, TrajError> {
    let cfg = gen.config().clone();
    let dt = cfg.timing.dt;
    let steps = (rng.random_range(cfg.min_duration..=2.0 * cfg.max_duration) / dt)
        .ceil()
        .max(2.0) as usize;
    let duration = steps as f64 * dt;
    let (lower, upper) = gen.shrunk_limits();
    let (lower, upper) = (lower.to_vec(), upper.to_vec());
    let dof = lower.len();
    let centre: Vec<f64> = (0..dof)
        .map(|j| rng.random_range(lower[j]..upper[j]))
        .collect();
    // Unscaled excursion x = E S and its time derivatives.
    let joints = gen.model().joint_names().to_vec();
    let mut x = Trajectory::zeros(dt, joints, steps + 1);
    for j in 0..dof {
        let comps: Vec<[f64; 3]> = (0..COMPONENTS)
            .map(|_| {
                [
                    rng.random_range(AMPLITUDE),
                    TAU * rng.random_range(FREQ_HZ),
                    rng.random_range(0.0..TAU),
                ]
            })
            .collect();
        for i in 0..=steps {
            let t = i as f64 * dt;
            let [e, de, dde] = envelope(i as f64 / steps as f64);
            let (de, dde) = (de / duration, dde / (duration * duration));
            let (mut s, mut ds, mut dds) = (0.0, 0.0, 0.0);
            for &[a, w, phi] in &comps {
                let (sin, cos) = (w * t + phi).sin_cos();
                s += a * sin;
                ds += a * w * cos;
                dds -= a * w * w * sin;
            }
            x.pos[(i, j)] = e * s;
            x.vel[(i, j)] = de * s + e * ds;
            x.acc[(i, j)] = dde * s + 2.0 * de * ds + e * dds;
        }
    }
    let caps = caps(gen, speed);
    let col_max = |m: &nalgebra::DMatrix<f64>, j: usize| m.column(j).amax();
    let alpha = (0..dof)
        .map(|j| (caps[j] / col_max(&x.vel, j)).min(cfg.timing.acc_max / col_max(&x.acc, j)))
        .fold(f64::INFINITY, f64::min)
        * (1.0 - 1e-9);
    let mut traj = x;
    for j in 0..dof {
        let (hi, lo) = (traj.pos.column(j).max(), traj.pos.column(j).min());
        let mut a = alpha;
        if hi > 0.0 {
            a = a.min((upper[j] - centre[j]) / hi * (1.0 - 1e-9));
        }
        if lo < 0.0 {
            a = a.min((centre[j] - lower[j]) / -lo * (1.0 - 1e-9));
        }
        for i in 0..=steps {
            traj.pos[(i, j)] = centre[j] + a * traj.pos[(i, j)];
            traj.vel[(i, j)] *= a;
            traj.acc[(i, j)] *= a;
        }
    }
    if !traj.pos.iter().all(|v| v.is_finite()) || !alpha.is_finite() {
        return Ok(None);
    }
    Ok(Some(Sample {
        traj,
        speed,
        via: 0,
    }))
}
