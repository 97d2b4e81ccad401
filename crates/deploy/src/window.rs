//! The model input at step t: the window of the point t and the k desired points after it,
//! `[x(t), x(t+1), …, x(t+k)]` with x = `[θ, θ̇, θ̈]` (rad, rad/s, rad/s²; N joints each), so
//! 3N(k + 1) elements ([`width`]). k is the model's *lookahead* (`ModelFile::lookahead`); the
//! paper's models have k = 1, the 6N-element window `[θ(t), θ̇(t), θ̈(t), θ(t+1), θ̇(t+1),
//! θ̈(t+1)]`.
//!
//! Training (`learn`) and inference share this one definition. Every model predicts its
//! output *relative to the window's own next point* `[θ, θ̇](t+1)` (elements
//! [`NEXT`]`·N .. (NEXT+2)·N`, whatever k): inference adds that point back (see
//! [`crate::Net::step`]).
//!
//! **Past the trajectory's end** a future point repeats the final point (the arm holds there):
//! the point t + j of a trajectory of `len` points is the point min(t + j, len − 1), in
//! training and inference alike. The window at t ≤ len − 2 of a k = 1 model never reaches
//! past the end.

use nalgebra::DMatrix;

/// Offset of `[θ(t+1), θ̇(t+1)]` in a window, in units of N: the base residual outputs are
/// measured from.
pub const NEXT: usize = 3;

/// The most future points a model may look ahead: a bound on the window's size (a model
/// file or a training option beyond it is refused).
pub const MAX_LOOKAHEAD: usize = 1000;

/// Checks that `lookahead` is 1 to [`MAX_LOOKAHEAD`]; the message names the value.
pub fn check_lookahead(lookahead: usize) -> Result<(), String> {
    if (1..=MAX_LOOKAHEAD).contains(&lookahead) {
        Ok(())
    } else {
        Err(format!(
            "lookahead {lookahead}: need 1 to {MAX_LOOKAHEAD} future points (the residual base \
             is t + 1)"
        ))
    }
}

/// Values in the window of a model with `lookahead` future points over `n` joints: 3N(k + 1).
pub fn width(n: usize, lookahead: usize) -> usize {
    3 * n * (lookahead + 1)
}

/// Writes the window at step `t` with `lookahead` future points of the first `len` rows of
/// `(pos, vel, acc)` into `out` ([`width`] values), each future point past row `len − 1`
/// repeating that row (module docs).
pub fn window(
    pos: &DMatrix<f64>,
    vel: &DMatrix<f64>,
    acc: &DMatrix<f64>,
    len: usize,
    t: usize,
    lookahead: usize,
    out: &mut [f64],
) {
    let n = pos.ncols();
    let last = len.saturating_sub(1);
    for (p, point) in out
        .chunks_exact_mut((3 * n).max(1))
        .take(lookahead + 1)
        .enumerate()
    {
        let s = (t + p).min(last);
        for (m, part) in [pos, vel, acc]
            .into_iter()
            .zip(point.chunks_exact_mut(n.max(1)))
        {
            for (j, v) in part.iter_mut().enumerate() {
                *v = m[(s, j)];
            }
        }
    }
}
