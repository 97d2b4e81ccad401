//! The model input at step t: the 6N-element window
//! `[θ(t), θ̇(t), θ̈(t), θ(t+1), θ̇(t+1), θ̈(t+1)]` (rad, rad/s, rad/s²; N joints each).
//!
//! Training (`learn`) and inference share this one definition. Every model predicts its
//! output *relative to the window's own next point* `[θ, θ̇](t+1)` (elements
//! [`NEXT`]`·N .. (NEXT+2)·N`): inference adds that point back (see [`crate::Net::step`]).

use nalgebra::DMatrix;

/// Offset of `[θ(t+1), θ̇(t+1)]` in a window, in units of N: the base residual outputs are
/// measured from.
pub const NEXT: usize = 3;

/// Writes the 6N-element window of `(pos, vel, acc)` at step `t` into `out`.
pub fn window(
    pos: &DMatrix<f64>,
    vel: &DMatrix<f64>,
    acc: &DMatrix<f64>,
    t: usize,
    out: &mut [f64],
) {
    let n = pos.ncols();
    for (k, (m, s)) in [
        (pos, t),
        (vel, t),
        (acc, t),
        (pos, t + 1),
        (vel, t + 1),
        (acc, t + 1),
    ]
    .into_iter()
    .enumerate()
    {
        for j in 0..n {
            out[k * n + j] = m[(s, j)];
        }
    }
}
