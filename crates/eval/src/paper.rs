//! The paper's own numbers (Pavlichenko & Behnke 2021, Tables I–III and the text), printed beside
//! ours in the report. They were measured on a real Baxter; `ci95` is the half-width of the 95%
//! confidence interval of the mean.

//!
//! This is the one copy of the paper's numbers: calibration ([`crate::calibrate`]) and the
//! report read them from here.

use crate::stat::Stat;

/// A published mean with its 95% CI half-width (same unit as the column).
pub type PaperStat = Stat;

const fn ps(mean: f64, ci95: f64) -> PaperStat {
    Stat { mean, ci95 }
}

/// One row of Tables I and II plus the runtime quoted in the text.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperMethod {
    /// Key used in `results.json` (`baseline`, `fc`, `rnn`, `dwh`, `fin_dwh`).
    pub key: &'static str,
    /// Joint position error per point, summed over joints (rad).
    pub pos: PaperStat,
    /// Joint velocity error per point, summed over joints (rad/s).
    pub vel: PaperStat,
    /// End-effector position error per point (cm).
    pub eef_cm: PaperStat,
    /// Extra time to settle at the final point (s).
    pub extra_s: PaperStat,
    /// Feed-forward runtime per trajectory on an i7-6700HQ (s); `None` for the baseline.
    pub runtime_s: Option<f64>,
}

/// Tables I and II.
pub const METHODS: [PaperMethod; 5] = [
    PaperMethod {
        key: "baseline",
        pos: ps(0.069, 0.0062),
        vel: ps(0.325, 0.028),
        eef_cm: ps(2.981, 0.355),
        extra_s: ps(0.75, 0.091),
        runtime_s: None,
    },
    PaperMethod {
        key: "fc",
        pos: ps(0.047, 0.0061),
        vel: ps(0.243, 0.021),
        eef_cm: ps(1.397, 0.243),
        extra_s: ps(0.28, 0.029),
        runtime_s: Some(0.031),
    },
    PaperMethod {
        key: "rnn",
        pos: ps(0.042, 0.0042),
        vel: ps(0.227, 0.017),
        eef_cm: ps(1.151, 0.142),
        extra_s: ps(0.12, 0.013),
        runtime_s: Some(0.062),
    },
    PaperMethod {
        key: "dwh",
        pos: ps(0.040, 0.0037),
        vel: ps(0.218, 0.016),
        eef_cm: ps(1.109, 0.131),
        extra_s: ps(0.09, 0.010),
        runtime_s: Some(0.067),
    },
    PaperMethod {
        key: "fin_dwh",
        pos: ps(0.036, 0.0033),
        vel: ps(0.213, 0.015),
        eef_cm: ps(1.015, 0.122),
        extra_s: ps(0.06, 0.008),
        runtime_s: Some(0.085),
    },
];

/// Plain position mode's joint position error: mean and standard deviation (not a CI), rad.
pub const POSITION_MODE_POS: (f64, f64) = (0.157, 0.082);

/// The baseline row of Table I.
pub const BASELINE: PaperMethod = METHODS[0];

/// One row of Table III.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperPayload {
    pub kg: f64,
    pub baseline_pos: PaperStat,
    pub baseline_vel: PaperStat,
    pub fin_dwh_pos: PaperStat,
    pub fin_dwh_vel: PaperStat,
}

/// Table III.
pub const PAYLOAD: [PaperPayload; 3] = [
    PaperPayload {
        kg: 0.25,
        baseline_pos: ps(0.074, 0.014),
        baseline_vel: ps(0.341, 0.064),
        fin_dwh_pos: ps(0.039, 0.008),
        fin_dwh_vel: ps(0.217, 0.035),
    },
    PaperPayload {
        kg: 0.5,
        baseline_pos: ps(0.080, 0.016),
        baseline_vel: ps(0.347, 0.067),
        fin_dwh_pos: ps(0.042, 0.009),
        fin_dwh_vel: ps(0.226, 0.038),
    },
    PaperPayload {
        kg: 1.1,
        baseline_pos: ps(0.108, 0.019),
        baseline_vel: ps(0.378, 0.083),
        fin_dwh_pos: ps(0.071, 0.013),
        fin_dwh_vel: ps(0.256, 0.046),
    },
];

/// The paper's row for a method key, if it reports one.
pub fn method(key: &str) -> Option<&'static PaperMethod> {
    METHODS.iter().find(|m| m.key == key)
}

/// The paper's Table III row for a payload (kg), matched to within 1 g.
pub fn payload(kg: f64) -> Option<&'static PaperPayload> {
    PAYLOAD.iter().find(|p| (p.kg - kg).abs() < 1e-3)
}
