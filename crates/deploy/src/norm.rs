//! Per-channel standardisation of model inputs and outputs, fitted on the training split and
//! stored with the model. Inputs are windows (rad, rad/s, rad/s²), outputs [θ, θ̇] (rad, rad/s).

use serde::{Deserialize, Serialize};

/// Means and standard deviations of every input and output channel.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Norm {
    /// Input channel means.
    pub in_mean: Vec<f64>,
    /// Input channel standard deviations (never below [`Norm::MIN_STD`]).
    pub in_std: Vec<f64>,
    /// Output channel means.
    pub out_mean: Vec<f64>,
    /// Output channel standard deviations (never below [`Norm::MIN_STD`]).
    pub out_std: Vec<f64>,
}

/// Mean and standard deviation of each of the `width` columns of the row-major blocks
/// `blocks`, taken together in order (no concatenated copy is made).
fn moments(blocks: &[&[f64]], width: usize) -> (Vec<f64>, Vec<f64>) {
    let rows = || blocks.iter().flat_map(|b| b.chunks_exact(width));
    let n = (blocks.iter().map(|b| b.len()).sum::<usize>() / width).max(1) as f64;
    let mut mean = vec![0.0; width];
    for r in rows() {
        for (m, v) in mean.iter_mut().zip(r) {
            *m += v;
        }
    }
    mean.iter_mut().for_each(|m| *m /= n);
    let mut var = vec![0.0; width];
    for r in rows() {
        for ((s, v), m) in var.iter_mut().zip(r).zip(&mean) {
            *s += (v - m) * (v - m);
        }
    }
    let std = var
        .iter()
        .map(|s| (s / n).sqrt().max(Norm::MIN_STD))
        .collect();
    (mean, std)
}

impl Norm {
    /// Floor on a standard deviation, so constant channels (a locked joint) stay finite.
    pub const MIN_STD: f64 = 1e-6;

    /// Statistics of row-major inputs (`ni` wide) and outputs (`no` wide), each given as
    /// blocks of whole rows (one per trajectory) taken together.
    pub fn fit(x: &[&[f64]], ni: usize, y: &[&[f64]], no: usize) -> Norm {
        let (in_mean, in_std) = moments(x, ni);
        let (out_mean, out_std) = moments(y, no);
        Norm {
            in_mean,
            in_std,
            out_mean,
            out_std,
        }
    }

    /// Standardises one input row in place.
    pub fn input(&self, x: &mut [f64]) {
        for ((v, m), s) in x.iter_mut().zip(&self.in_mean).zip(&self.in_std) {
            *v = (*v - m) / s;
        }
    }

    /// Standardises one output row in place (training targets).
    pub fn output(&self, y: &mut [f64]) {
        for ((v, m), s) in y.iter_mut().zip(&self.out_mean).zip(&self.out_std) {
            *v = (*v - m) / s;
        }
    }

    /// Maps one standardised output row back to physical units in place.
    pub fn output_inv(&self, y: &mut [f64]) {
        for ((v, m), s) in y.iter_mut().zip(&self.out_mean).zip(&self.out_std) {
            *v = *v * s + m;
        }
    }

    /// (scale, shift) with `x·scale + shift` taking `self`'s standardised input channels
    /// `offset …` to `other`'s, one pair per channel of `other` that `self` has (used to feed
    /// the FIN inside FIN-DWH).
    pub fn input_map_into(&self, other: &Norm, offset: usize) -> (Vec<f64>, Vec<f64>) {
        self.in_mean
            .iter()
            .zip(&self.in_std)
            .skip(offset)
            .zip(other.in_mean.iter().zip(&other.in_std))
            .map(|((m, s), (mo, so))| (s / so, (m - mo) / so))
            .unzip()
    }
}
