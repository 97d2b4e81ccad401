//! Training pairs from recordings: the window, hindsight relabelling, the split by trajectory,
//! and the dataset's fingerprint.
//!
//! The window at step t of a trajectory with lookahead k is `[x(t), x(t+1), …, x(t+k)]`,
//! x = `[θ, θ̇, θ̈]` (rad, rad/s, rad/s²; N joints each; `deploy::window`): the paper's
//! `[θ(t), θ̇(t), θ̈(t), θ(t+1), θ̇(t+1), θ̈(t+1)]` for k = 1. A future point past the last of
//! the T desired points repeats the window source's point T − 1 (the arm holds there, as in
//! inference; an achieved trajectory's settle tail is not looked into). A recording of T
//! desired points yields T − 1 pairs, t = 0 … T − 2, each predicting step t + 1:
//! - **forward** (FIN): the window of what was sent (the `command`; equal to `desired` in data
//!   collected with the plain controller) → achieved `[θa(t+1), θ̇a(t+1)]`;
//! - **inverse** (FC, RNN, DWH, FIN-DWH), hindsight relabelling: the window of the *achieved*
//!   trajectory, treated as if it had been desired → the command that produced it,
//!   `[θc(t+1), θ̇c(t+1)]`.
//!
//! **The settle tail.** After the desired end the inner controller holds the last command
//! while the arm settles; the recording goes on until it has. With `tail` > 0 the first `tail`
//! of those rows (as many as were recorded) join the trajectory, with the command as it was
//! sent there (a command tail, `record::GoalBlend::tail_s`) and, past its last point, held
//! there with zero velocity and acceleration, so the models also learn the terminal approach:
//! what the arm does, and what must be sent, once the motion has ended. With `tail` = 0 (the
//! paper) only the first T achieved rows are used.
//!
//! **Residual targets.** Every model predicts its target *relative to the window's own next
//! point*: the stored target is `[θ, θ̇](t+1)` of the destination minus `[θ, θ̇](t+1)` of the
//! window (`deploy::window::NEXT`), and inference adds that point back (`deploy::Net::step`). This
//! skip connection has no parameters, so the architectures and parameter counts stay the
//! paper's; it goes beyond the paper because an inverse model's correction (mrad) is tiny next
//! to the absolute positions (rad): learned absolutely, a standardised error of 1e-2 is still
//! ~0.1 rad, larger than the tracking error being corrected, while a residual model that has
//! learned nothing commands the desired trajectory unchanged. Inside FIN-DWH the FIN's
//! prediction therefore reaches the DWH as a deviation from the desired next state, which the
//! linear G1 block can recombine with the desired state it also sees.

use crate::error::LearnError;
use deploy::window::{width, window};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use record::{Dataset, Recording};
use sha2::{Digest, Sha256};

/// Which mapping a model learns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// Command window → achieved next state (FIN).
    Forward,
    /// Achieved window → command at the next step (hindsight relabelling).
    Inverse,
}

/// The training pairs of one trajectory, physical units, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Pairs {
    /// Inputs, `len` rows of the window width 3N(k + 1).
    pub x: Vec<f64>,
    /// Residual targets, `len` rows of 2N: destination `[θ, θ̇](t+1)` minus the window's.
    pub y: Vec<f64>,
    /// Number of pairs (T − 1).
    pub len: usize,
}

/// The training pairs of one recording with windows of `lookahead` future points (`index`
/// names it in errors), with up to `tail` rows of its settle tail (see the module docs).
pub fn pairs(
    rec: &Recording,
    dir: Direction,
    lookahead: usize,
    index: usize,
    tail: usize,
) -> Result<Pairs, LearnError> {
    let n = rec.desired.dof();
    let t_len = rec.desired.len();
    if t_len < 2 {
        return Err(LearnError::Data(format!(
            "record {index}: {t_len} samples, need 2"
        )));
    }
    for (what, tr) in [("command", &rec.command), ("achieved", &rec.achieved)] {
        tr.validate()
            .map_err(|e| LearnError::Data(format!("record {index} {what}: {e}")))?;
        if tr.dof() != n || tr.len() < t_len {
            return Err(LearnError::Data(format!(
                "record {index} {what}: {} samples of {} joints, need {t_len} of {n}",
                tr.len(),
                tr.dof()
            )));
        }
    }
    let rows = t_len + tail.min(rec.achieved.len() - t_len);
    let command = held(&rec.command, rows);
    let (src, dst) = match dir {
        Direction::Forward => (&command, &rec.achieved),
        Direction::Inverse => (&rec.achieved, &command),
    };
    let (len, w) = (rows - 1, width(n, lookahead));
    let mut x = vec![0.0; len * w];
    let mut y = vec![0.0; len * 2 * n];
    for t in 0..len {
        let row = &mut x[t * w..(t + 1) * w];
        window(&src.pos, &src.vel, &src.acc, rows, t, lookahead, row);
        for j in 0..n {
            y[t * 2 * n + j] = dst.pos[(t + 1, j)] - src.pos[(t + 1, j)];
            y[t * 2 * n + n + j] = dst.vel[(t + 1, j)] - src.vel[(t + 1, j)];
        }
    }
    Ok(Pairs { x, y, len })
}

/// The first `rows` rows of `command` (the desired points, and a command tail's where it has
/// one), its last point held past its end (zero velocity and acceleration), as the trajectory
/// server holds it.
fn held(command: &traj::Trajectory, rows: usize) -> traj::Trajectory {
    let c_len = command.len();
    let mut out = traj::Trajectory::zeros(command.dt, command.joints.clone(), rows);
    for r in 0..rows {
        let s = r.min(c_len - 1);
        for j in 0..command.dof() {
            out.pos[(r, j)] = command.pos[(s, j)];
            if r < c_len {
                out.vel[(r, j)] = command.vel[(r, j)];
                out.acc[(r, j)] = command.acc[(r, j)];
            }
        }
    }
    out
}

/// Record indices split by trajectory into (train, validation): `round(records · val_frac)`
/// held out, but at least one of each when there are two or more records (early stopping
/// needs a validation trajectory). Deterministic for a seed.
pub fn split(records: usize, val_frac: f64, seed: u64) -> (Vec<usize>, Vec<usize>) {
    let mut idx: Vec<usize> = (0..records).collect();
    idx.shuffle(&mut ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_5911_7000));
    let mut n_val = (records as f64 * val_frac).round() as usize;
    if records >= 2 {
        n_val = n_val.clamp(1, records - 1);
    } else {
        n_val = 0;
    }
    let val = idx.split_off(records - n_val);
    (idx, val)
}

/// SHA-256 (hex) of the dataset's metadata and every recorded number, in order.
pub fn dataset_sha256(ds: &Dataset) -> String {
    let mut h = Sha256::new();
    h.update(serde_json::to_vec(&ds.meta).expect("plain data serialises"));
    let mut f = |v: f64| h.update(v.to_le_bytes());
    for r in &ds.records {
        for tr in [&r.desired, &r.command, &r.achieved] {
            f(tr.dt);
            f(tr.len() as f64);
            for m in [&tr.pos, &tr.vel, &tr.acc] {
                m.iter().for_each(|&v| f(v));
            }
        }
        f(r.payload_kg);
        f(r.speed);
        f(r.extra_s);
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}
