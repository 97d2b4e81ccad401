//! At rest the simulated arms hold still: after a short move into poses across the workspace,
//! the elbow folded included, the baseline holding the pose leaves every joint inside the
//! arrival band seconds later.
//!
//! With Baxter's spring damping on its shoulder j1, the Sawyer profile's j1 loop had a limit
//! cycle with the elbow folded: started at rest it stayed still, but after a move it rang up
//! to about 0.1 rad for good (the first pose here, 0.11 rad), and 17 of 210 baseline runs of
//! the motion-kind suite were still oscillating 3–4 s after the end.

use sim::{execute, Mode, Profile};
use traj::Trajectory;

/// Seconds of the move into the pose.
const MOVE_S: f64 = 1.0;

/// A trajectory that moves every joint by 0.6 rad into `q` in [`MOVE_S`] (a cosine ramp, rest
/// to rest), then rests there: `seconds` in all at 20 Hz. The move gives the arm the kick
/// that a motion's end gives it.
fn rest(profile: &Profile, q: &[f64], seconds: f64) -> Trajectory {
    let model = profile.model().unwrap();
    let dt = 1.0 / profile.rates.record_hz as f64;
    let len = (seconds / dt).round() as usize;
    let mut tr = Trajectory::zeros(dt, model.joint_names().to_vec(), len);
    let w = std::f64::consts::PI / MOVE_S;
    for t in 0..len {
        let s = (t as f64 * dt).min(MOVE_S);
        for (j, &v) in q.iter().enumerate() {
            tr.pos[(t, j)] = v - 0.3 * (1.0 + (w * s).cos());
            tr.vel[(t, j)] = 0.3 * w * (w * s).sin();
            tr.acc[(t, j)] = if s < MOVE_S {
                0.3 * w * w * (w * s).cos()
            } else {
                0.0
            };
        }
    }
    tr
}

/// The largest |achieved − q| of each joint over the last second of 6 s (rad).
fn last_second_error(profile: &Profile, q: &[f64], seed: u64) -> Vec<f64> {
    let tr = rest(profile, q, 6.0);
    let rec = execute(profile, Mode::PositionWId, 0.0, &tr, &tr, 0.0, seed).unwrap();
    let from = tr.len() - profile.rates.record_hz as usize;
    (0..q.len())
        .map(|j| {
            (from..tr.len())
                .map(|t| (rec.achieved.pos[(t, j)] - q[j]).abs())
                .fold(0.0, f64::max)
        })
        .collect()
}

fn assert_still(profile: &Profile, poses: &[[f64; 7]]) {
    for (i, q) in poses.iter().enumerate() {
        for seed in [1, 2] {
            let err = last_second_error(profile, q, seed);
            let worst = err.iter().cloned().fold(0.0, f64::max);
            assert!(
                worst < profile.settle.pos_tol,
                "{} pose {i} {q:?}, seed {seed}: |error| per joint {err:?} rad over the last \
                 second at rest (band {} rad)",
                profile.name,
                profile.settle.pos_tol
            );
        }
    }
}

#[test]
fn sawyer_holds_still_with_the_elbow_folded() {
    // Goals of the kinds suite where the old profile rang (fast motions 9, 16, 18 and
    // sines 11, evaluation seed 1), and one ordinary pose.
    assert_still(
        &Profile::sawyer(),
        &[
            [-1.74, -0.26, -0.01, 2.20, -0.61, -0.63, 0.74],
            [-1.75, -1.11, 1.92, 2.33, -1.88, -0.22, 2.54],
            [-0.69, 0.07, 2.03, 2.36, -0.81, 0.87, 2.31],
            [-0.50, -1.87, -0.23, 1.97, -0.87, -1.39, 3.36],
            [-0.35, -0.50, 0.47, -1.34, 1.78, -0.76, -0.26],
        ],
    );
}

#[test]
fn baxter_holds_still_with_the_elbow_folded() {
    assert_still(
        &Profile::baxter(),
        &[
            [0.3, -0.5, 0.4, 1.0, -0.3, 0.8, 0.2],
            [0.0, -0.5, 0.0, 2.4, 0.0, 0.5, 0.0],
            [-0.6, 0.3, -1.5, 2.3, 1.2, 1.0, -1.0],
        ],
    );
}
