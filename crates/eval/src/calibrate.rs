//! The paper's protocol applied to the plant's baseline alone, to check (and tune) the profile
//! against the real Baxter's figures.
//!
//! On evaluation motions (traj's evaluation seed domain, never training motions):
//! - baseline (`position_w_id`) on `n_eval` motions at 1.0 rad/s: position, velocity and
//!   end-effector error and extra time, mean ± 95 % CI (paper: 0.069 rad, 0.325 rad/s,
//!   2.98 cm, 0.75 s);
//! - plain `position` mode on the same motions (paper: 0.157 rad);
//! - the baseline at maximum speeds 0.2 … 1.4 rad/s, `n_sweep` motions each (see
//!   [`eval_motions`] for the slow speeds);
//! - the baseline with payloads 0.25, 0.5, 1.1 kg on the first `n_payload` motions
//!   (paper: 0.074, 0.080, 0.108 rad), preceded by the same motions without payload (0 kg).

use crate::metrics;
use crate::paper::{self, BASELINE};
use crate::stat::Stat;
use crate::EvalError;
use record::Recording;
use robot::Data;
use serde::{Deserialize, Serialize};
use sim::{collect, Mode, Profile};
use traj::Sample;

/// How much of the protocol to run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibrateOptions {
    /// Motions at 1.0 rad/s for the baseline and position-mode figures (paper: 100).
    pub n_eval: usize,
    /// Motions per speed of the sweep.
    pub n_sweep: usize,
    /// Motions per payload (paper: 20).
    pub n_payload: usize,
    /// Speeds of the sweep (rad/s).
    pub speeds: Vec<f64>,
    /// Payloads (kg).
    pub payloads: Vec<f64>,
}

impl Default for CalibrateOptions {
    /// The full protocol.
    fn default() -> Self {
        Self {
            n_eval: 100,
            n_sweep: 20,
            n_payload: 20,
            speeds: vec![0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4],
            payloads: paper::PAYLOAD.iter().map(|p| p.kg).collect(),
        }
    }
}

impl CalibrateOptions {
    /// A quick subset: 30 motions for the main figures, 10 per sweep speed and payload.
    pub fn quick() -> Self {
        Self {
            n_eval: 30,
            n_sweep: 10,
            n_payload: 10,
            ..Self::default()
        }
    }
}

/// The four tracking figures of one controller.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Figures {
    /// Joint position error per point, summed over joints (rad).
    pub pos: Stat,
    /// Joint velocity error per point, summed over joints (rad/s).
    pub vel: Stat,
    /// End-effector error per point (cm).
    pub eef_cm: Stat,
    /// Extra time to settle after the desired end (s).
    pub extra_s: Stat,
}

/// Mean errors at one maximum speed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpeedPoint {
    pub speed: f64,
    pub pos: f64,
    pub vel: f64,
}

/// Mean errors with one payload.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PayloadPoint {
    pub kg: f64,
    pub pos: f64,
    pub vel: f64,
}

/// What a profile is calibrated against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Targets {
    /// The real Baxter's figures (the paper, [`crate::paper`]): the four baseline figures
    /// within ±25 % (extra time ±30 %), position mode ≥ 1.6× the baseline, the error rising
    /// with speed, and 1.1 kg raising the position error by 30–80 %.
    Paper,
    /// As hard as Baxter, for an arm without published figures (Sawyer): a baseline position
    /// error of 0.05–0.12 rad, position mode ≥ 1.6× the baseline, the error rising with speed
    /// at every step, and 2 kg (about half of Sawyer's rated 4 kg, unverified) raising it by
    /// 30–80 %.
    AsHardAsBaxter,
}

impl Targets {
    /// The targets of `profile`: the paper's for the Baxter profile, else as hard as Baxter.
    pub fn for_profile(profile: &Profile) -> Targets {
        if profile.name == "baxter" {
            Targets::Paper
        } else {
            Targets::AsHardAsBaxter
        }
    }

    /// The payload whose effect is checked (kg).
    pub fn payload_kg(self) -> f64 {
        match self {
            Targets::Paper => 1.1,
            Targets::AsHardAsBaxter => 2.0,
        }
    }
}

/// Everything `foresight calibrate` measures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibrationReport {
    /// What the figures are checked against.
    pub targets: Targets,
    pub baseline: Figures,
    pub position_mode: Figures,
    pub speed_sweep: Vec<SpeedPoint>,
    pub payload: Vec<PayloadPoint>,
}

/// One pass/fail check of a report against the calibration targets.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    pub name: String,
    pub value: f64,
    pub target: String,
    pub ok: bool,
}

/// Per-recording metrics: (pos, vel, eef_cm, extra_s).
fn recording_metrics(profile: &Profile, recs: &[Recording]) -> Result<Vec<[f64; 4]>, EvalError> {
    let model = profile.model()?;
    let mut data = Data::new(&model);
    recs.iter()
        .map(|r| metrics::recording(&model, &mut data, r))
        .collect()
}

/// Mean ± 95 % CI of the four metrics over `recs`.
pub fn figures(profile: &Profile, recs: &[Recording]) -> Result<Figures, EvalError> {
    let m = recording_metrics(profile, recs)?;
    let stat = |k: usize, name: &str| -> Result<Stat, EvalError> {
        let xs: Vec<f64> = m.iter().map(|r| r[k]).collect();
        Stat::of(name, &xs)
    };
    Ok(Figures {
        pos: stat(0, "pos")?,
        vel: stat(1, "vel")?,
        eef_cm: stat(2, "eef_cm")?,
        extra_s: stat(3, "extra_s")?,
    })
}

fn means(profile: &Profile, recs: &[Recording]) -> Result<(f64, f64), EvalError> {
    let m = recording_metrics(profile, recs)?;
    let n = m.len().max(1) as f64;
    Ok((
        m.iter().map(|r| r[0]).sum::<f64>() / n,
        m.iter().map(|r| r[1]).sum::<f64>() / n,
    ))
}

/// Evaluation motions at `speed` (traj's evaluation domain, so never training motions).
///
/// Below 0.5 rad/s the generator's 4.5 s duration cap cannot be met (a 0.2 rad/s motion needs
/// about 5.3 s), so the cap is stretched by 0.5/speed there; faster sets use the defaults.
pub fn eval_motions(
    profile: &Profile,
    n: usize,
    speed: f64,
    seed: u64,
) -> Result<Vec<Sample>, EvalError> {
    let model = profile.model()?;
    let cfg = traj::kinds::speed_config(&profile.gen_config(), speed);
    Ok(traj::eval_set(&model, &cfg, n, speed, seed)?)
}

/// Run the protocol. `seed` selects the evaluation motions and the sensor noise.
pub fn run(
    profile: &Profile,
    seed: u64,
    opts: &CalibrateOptions,
) -> Result<CalibrationReport, EvalError> {
    let quiet = |_: usize| {};
    let targets = Targets::for_profile(profile);
    let mut payloads = opts.payloads.clone();
    if !payloads
        .iter()
        .any(|&kg| (kg - targets.payload_kg()).abs() < 1e-9)
    {
        payloads.push(targets.payload_kg());
    }
    let main = eval_motions(profile, opts.n_eval.max(opts.n_payload), 1.0, seed)?;
    let eval = &main[..opts.n_eval];
    let base = collect(profile, eval, Mode::PositionWId, 0.0, seed, quiet)?;
    let pos_mode = collect(profile, eval, Mode::Position, 0.0, seed, quiet)?;
    let mut speed_sweep = Vec::new();
    for &speed in &opts.speeds {
        let motions = eval_motions(profile, opts.n_sweep, speed, seed)?;
        let recs = collect(profile, &motions, Mode::PositionWId, 0.0, seed, quiet)?;
        let (pos, vel) = means(profile, &recs)?;
        speed_sweep.push(SpeedPoint { speed, pos, vel });
    }
    let (pos0, vel0) = means(profile, &base[..opts.n_payload.min(base.len())])?;
    let mut payload = vec![PayloadPoint {
        kg: 0.0,
        pos: pos0,
        vel: vel0,
    }];
    for &kg in &payloads {
        let recs = collect(
            profile,
            &main[..opts.n_payload],
            Mode::PositionWId,
            kg,
            seed,
            quiet,
        )?;
        let (pos, vel) = means(profile, &recs)?;
        payload.push(PayloadPoint { kg, pos, vel });
    }
    Ok(CalibrationReport {
        targets,
        baseline: figures(profile, &base)?,
        position_mode: figures(profile, &pos_mode)?,
        speed_sweep,
        payload,
    })
}

impl CalibrationReport {
    /// Mean baseline position error without payload on the payload study's motions.
    fn unloaded_pos(&self) -> f64 {
        self.payload
            .iter()
            .find(|p| p.kg == 0.0)
            .map_or(self.baseline.pos.mean, |p| p.pos)
    }

    /// The checks of [`Targets`] on this report.
    pub fn checks(&self) -> Vec<Check> {
        let b = &self.baseline;
        let mut out = match self.targets {
            Targets::Paper => self.paper_checks(),
            Targets::AsHardAsBaxter => vec![Check {
                name: "baseline pos (rad)".into(),
                value: b.pos.mean,
                target: "0.05 .. 0.12".into(),
                ok: (0.05..=0.12).contains(&b.pos.mean),
            }],
        };
        let ratio = self.position_mode.pos.mean / b.pos.mean;
        out.push(Check {
            name: "position mode / baseline pos".into(),
            value: ratio,
            target: ">= 1.6 (paper 2.3)".into(),
            ok: ratio >= 1.6,
        });
        let increasing = self.speed_sweep.windows(2).all(|w| w[1].pos > w[0].pos);
        out.push(Check {
            name: "pos error grows with speed".into(),
            value: self.speed_sweep.last().map_or(0.0, |s| s.pos),
            target: "strictly increasing".into(),
            ok: increasing && !self.speed_sweep.is_empty(),
        });
        let kg = self.targets.payload_kg();
        if let Some(p) = self.payload.iter().find(|p| (p.kg - kg).abs() < 1e-9) {
            let rise = p.pos / self.unloaded_pos() - 1.0;
            let paper = match self.targets {
                Targets::Paper => " (paper 0.57)",
                Targets::AsHardAsBaxter => "",
            };
            out.push(Check {
                name: format!("{kg} kg payload pos rise"),
                value: rise,
                target: format!("0.30 .. 0.80{paper}"),
                ok: (0.3..=0.8).contains(&rise),
            });
        }
        out
    }

    /// The four baseline figures against the real Baxter's.
    fn paper_checks(&self) -> Vec<Check> {
        let within = |name: &str, value: f64, target: f64, tol: f64| Check {
            name: name.to_string(),
            value,
            target: format!("{target} ±{:.0}%", tol * 100.0),
            ok: (value - target).abs() <= tol * target,
        };
        let b = &self.baseline;
        vec![
            within("baseline pos (rad)", b.pos.mean, BASELINE.pos.mean, 0.25),
            within("baseline vel (rad/s)", b.vel.mean, BASELINE.vel.mean, 0.25),
            within(
                "baseline eef (cm)",
                b.eef_cm.mean,
                BASELINE.eef_cm.mean,
                0.25,
            ),
            within(
                "baseline extra time (s)",
                b.extra_s.mean,
                BASELINE.extra_s.mean,
                0.30,
            ),
        ]
    }

    /// A plain-text table of the report next to the paper's figures, and the checks.
    pub fn table(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let row = |s: &mut String, name: &str, f: &Figures, paper: [f64; 4]| {
            let _ = writeln!(
                s,
                "{name:<15} {:>7.4} ±{:<7.4} {:<7} {:>7.4} ±{:<7.4} {:<7} {:>6.3} ±{:<6.3} {:<7} {:>6.3} ±{:<6.3} {:<7}",
                f.pos.mean, f.pos.ci95, fmt_paper(paper[0]),
                f.vel.mean, f.vel.ci95, fmt_paper(paper[1]),
                f.eef_cm.mean, f.eef_cm.ci95, fmt_paper(paper[2]),
                f.extra_s.mean, f.extra_s.ci95, fmt_paper(paper[3]),
            );
        };
        let _ = writeln!(
            s,
            "{:<15} {:<24} {:<24} {:<22} {:<22}",
            "controller",
            "pos rad (paper)",
            "vel rad/s (paper)",
            "eef cm (paper)",
            "extra s (paper)"
        );
        row(
            &mut s,
            "position_w_id",
            &self.baseline,
            [
                BASELINE.pos.mean,
                BASELINE.vel.mean,
                BASELINE.eef_cm.mean,
                BASELINE.extra_s.mean,
            ],
        );
        row(
            &mut s,
            "position",
            &self.position_mode,
            [paper::POSITION_MODE_POS.0, f64::NAN, f64::NAN, f64::NAN],
        );
        let _ = writeln!(
            s,
            "\nspeed sweep (baseline)\n{:>8} {:>8} {:>8}",
            "rad/s", "pos", "vel"
        );
        for p in &self.speed_sweep {
            let _ = writeln!(s, "{:>8.2} {:>8.4} {:>8.4}", p.speed, p.pos, p.vel);
        }
        let _ = writeln!(
            s,
            "\npayload (baseline)\n{:>8} {:>8} {:>8} {:>12}",
            "kg", "pos", "vel", "paper pos/vel"
        );
        for p in &self.payload {
            let ref_ = paper::payload(p.kg).map_or("-".to_string(), |x| {
                format!("{}/{}", x.baseline_pos.mean, x.baseline_vel.mean)
            });
            let _ = writeln!(
                s,
                "{:>8.2} {:>8.4} {:>8.4} {:>12}",
                p.kg, p.pos, p.vel, ref_
            );
        }
        let _ = writeln!(s, "\nchecks");
        for c in self.checks() {
            let _ = writeln!(
                s,
                "  [{}] {:<30} {:>8.4}   target {}",
                if c.ok { "ok" } else { "FAIL" },
                c.name,
                c.value,
                c.target
            );
        }
        s
    }
}

/// The paper's value in brackets, `(0.75)`, or `(-)` where it gives none; padded outside the
/// brackets by the caller.
fn fmt_paper(v: f64) -> String {
    if v.is_nan() {
        "(-)".to_string()
    } else {
        format!("({v})")
    }
}
