//! Zero-phase Savitzky–Golay smoothing.
//!
//! Each output sample is the value, at that sample, of the least-squares polynomial of degree
//! `order` fitted to the `window` samples around it. The fit is symmetric, so the filter has no
//! phase lag (it is used off-line on a whole command sequence before it is sent; the paper uses
//! window 21, order 2 on 20 Hz joint positions and velocities; Foresight's deployment uses
//! order 3, which smooths identically away from the ends).
//!
//! Edges follow scipy's `savgol_filter(mode='interp')`: the first and last `window / 2` outputs
//! are the polynomial fitted to the first (last) `window` samples, evaluated at those samples.
//!
//! All fits share one matrix: the hat (projection) matrix `H = Q Qᵀ` of the Vandermonde matrix
//! of the window's abscissae, where `Q` is its thin QR factor. Row `c = window / 2` of `H` is
//! the interior convolution kernel; rows `0..c` and `c+1..window` give the edge values. The
//! filter is unit-agnostic: it maps samples to samples of the same unit.

use nalgebra::DMatrix;

use crate::error::{check_finite, TrajError};

/// A Savitzky–Golay filter with its fit matrix precomputed; [`SavGol::apply`] does not allocate.
#[derive(Clone, Debug)]
pub struct SavGol {
    window: usize,
    order: usize,
    /// Hat matrix, `window × window`: row `s` maps a window of samples to the fitted value at `s`.
    hat: DMatrix<f64>,
}

impl SavGol {
    /// A filter with an odd `window` (samples) and polynomial `order < window`.
    pub fn new(window: usize, order: usize) -> Result<Self, TrajError> {
        if window.is_multiple_of(2) {
            return Err(TrajError::EvenWindow { window });
        }
        if order >= window {
            return Err(TrajError::OrderTooHigh { order, window });
        }
        let half = (window / 2) as f64;
        let scale = if half > 0.0 { 1.0 / half } else { 1.0 };
        // Centred, scaled abscissae in [-1, 1] keep the Vandermonde matrix well conditioned.
        let vander = DMatrix::from_fn(window, order + 1, |r, c| {
            ((r as f64 - half) * scale).powi(c as i32)
        });
        let q = vander.qr().q();
        let hat = &q * q.transpose();
        Ok(Self { window, order, hat })
    }

    /// Window length (samples).
    pub fn window(&self) -> usize {
        self.window
    }

    /// Polynomial order.
    pub fn order(&self) -> usize {
        self.order
    }

    /// Smooth `x` into `out` (same length, at least `window` samples, all finite).
    pub fn apply(&self, x: &[f64], out: &mut [f64]) -> Result<(), TrajError> {
        let (n, w) = (x.len(), self.window);
        if n < w {
            return Err(TrajError::TooShort {
                what: "savgol input",
                len: n,
                min: w,
            });
        }
        if out.len() != n {
            return Err(TrajError::Dimension {
                what: "savgol output",
                expected: n,
                got: out.len(),
            });
        }
        check_finite("savgol input", x)?;
        let c = w / 2;
        let dot = |row: usize, start: usize| -> f64 {
            (0..w).map(|k| self.hat[(row, k)] * x[start + k]).sum()
        };
        for (i, o) in out.iter_mut().enumerate() {
            *o = if i < c {
                dot(i, 0)
            } else if i + c >= n {
                dot(w - (n - i), n - w)
            } else {
                dot(c, i - c)
            };
        }
        Ok(())
    }

    /// Smooth every column of `m` (e.g. one joint per column) into a new matrix.
    pub fn apply_columns(&self, m: &DMatrix<f64>) -> Result<DMatrix<f64>, TrajError> {
        let mut out = DMatrix::zeros(m.nrows(), m.ncols());
        for j in 0..m.ncols() {
            let col = m.column(j);
            let src = col.as_slice();
            self.apply(src, out.column_mut(j).as_mut_slice())?;
        }
        Ok(out)
    }
}

/// Smooth `x` with a Savitzky–Golay filter of odd `window` and `order < window` (allocating).
pub fn savgol(x: &[f64], window: usize, order: usize) -> Result<Vec<f64>, TrajError> {
    let filter = SavGol::new(window, order)?;
    let mut out = vec![0.0; x.len()];
    filter.apply(x, &mut out)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testdata::{f64s, vectors};

    #[test]
    fn matches_scipy_interp_mode() {
        let cases = vectors()["savgol"].as_array().unwrap().clone();
        assert_eq!(cases.len(), 5);
        for case in cases {
            let get = |k: &str| f64s(&case, k);
            let (x, y) = (get("x"), get("y"));
            let w = case["window"].as_u64().unwrap() as usize;
            let p = case["order"].as_u64().unwrap() as usize;
            let out = savgol(&x, w, p).unwrap();
            for (i, (a, b)) in out.iter().zip(&y).enumerate() {
                assert!(
                    (a - b).abs() < 1e-9,
                    "window {w} order {p} sample {i}: {a} vs scipy {b}"
                );
            }
        }
    }

    #[test]
    fn preserves_polynomials_up_to_order() {
        // A least-squares fit of degree 2 reproduces any quadratic exactly, edges included.
        let x: Vec<f64> = (0..40)
            .map(|i| 0.3 - 0.02 * i as f64 + 0.001 * (i * i) as f64)
            .collect();
        let out = savgol(&x, 21, 2).unwrap();
        for (a, b) in out.iter().zip(&x) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn orders_two_and_three_differ_only_at_the_ends() {
        // For a centred window the odd basis term is orthogonal to the even ones and vanishes
        // at the centre, so SG smoothing of order 2m and 2m + 1 share the interior kernel;
        // the end fits differ, and the cubic one reproduces a cubic exactly.
        let x: Vec<f64> = (0..60)
            .map(|i| {
                let t = i as f64 * 0.05;
                (3.0 * t).sin() + 0.2 * (11.0 * t).cos() + 0.01 * t.powi(3)
            })
            .collect();
        let (q2, q3) = (savgol(&x, 21, 2).unwrap(), savgol(&x, 21, 3).unwrap());
        for i in 10..50 {
            assert!((q2[i] - q3[i]).abs() < 1e-12, "interior sample {i}");
        }
        assert!((q2[0] - q3[0]).abs() > 1e-4 && (q2[59] - q3[59]).abs() > 1e-4);
        let cubic: Vec<f64> = (0..40).map(|i| (0.1 * i as f64 - 1.5).powi(3)).collect();
        let out = savgol(&cubic, 21, 3).unwrap();
        assert!(out.iter().zip(&cubic).all(|(a, b)| (a - b).abs() < 1e-10));
        let out2 = savgol(&cubic, 21, 2).unwrap();
        assert!(
            (out2[0] - cubic[0]).abs() > 1e-3,
            "a quadratic end fit bends a cubic"
        );
    }

    #[test]
    fn rejects_bad_arguments() {
        let x = vec![0.0; 30];
        assert_eq!(savgol(&x, 20, 2), Err(TrajError::EvenWindow { window: 20 }));
        assert_eq!(savgol(&x, 0, 0), Err(TrajError::EvenWindow { window: 0 }));
        assert_eq!(
            savgol(&x, 5, 5),
            Err(TrajError::OrderTooHigh {
                order: 5,
                window: 5
            })
        );
        assert_eq!(
            savgol(&x, 31, 2),
            Err(TrajError::TooShort {
                what: "savgol input",
                len: 30,
                min: 31
            })
        );
        let mut y = x.clone();
        y[7] = f64::NAN;
        assert!(matches!(
            savgol(&y, 21, 2),
            Err(TrajError::NonFinite { index: 7, .. })
        ));
        let f = SavGol::new(5, 2).unwrap();
        let mut out = vec![0.0; 29];
        assert!(matches!(
            f.apply(&x, &mut out),
            Err(TrajError::Dimension { .. })
        ));
    }
}
