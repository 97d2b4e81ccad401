//! The paper's experiments on the simulated arm, each on held-out evaluation motions.
//!
//! Held out: every motion comes from traj's evaluation domain (its own random streams, never
//! met by a training set for any seed). Plant noise for motion `i` is `sim::job_seed(seed, i)`,
//! the same for every method, so methods are compared on identical trajectories and noise
//! (paired), and the baseline numbers equal those of `foresight calibrate` for the same seed.
//! Plant runs are parallel (rayon) and gathered in input order, so results do not depend on the
//! thread count. Feed-forward is computed sequentially so its timing is not disturbed by
//! plant runs on other cores.

pub mod adaptation;
pub mod examples;
mod execute;
pub mod ilc;
mod kinds;
pub mod lookahead;
mod main_table;
mod path;
mod payload;
pub mod pregrasp;
mod setup;
mod speed;
pub mod tune;

pub use adaptation::{adaptation, own_runs, AdaptationPlan};
pub use examples::examples;
pub use kinds::{kinds_suite, mix_study, MixRow, MixStudy};
pub use lookahead::{lookahead_study, LookaheadEpoch};
pub use main_table::main_table;
pub(crate) use main_table::simulator;
pub use payload::payload_table;
pub use pregrasp::{pregrasp, PregraspGeometry};
pub use setup::{Methods, Progress, Setup};
pub use speed::speed_sweep;
pub use tune::{
    tune_and_save, tune_blend, tune_lead, tuning_motions, BlendPlan, LeadPlan, BLEND_MOTIONS,
    BLEND_POS_TOLERANCE, BLEND_SOONER_SE, LEAD_MOTIONS,
};

use crate::results::{Results, RunInfo};
use crate::EvalError;

/// How much of the protocol to run.
#[derive(Clone, Debug, PartialEq)]
pub struct Scale {
    /// Motions of the main tables (paper: 100).
    pub n_main: usize,
    /// Maximum joint speed of the main tables, payload, example and pre-grasp motions (rad/s).
    pub speed: f64,
    /// Motions per payload, the first of the main set (paper: 20).
    pub n_payload: usize,
    /// Payloads (kg; paper: 0.25, 0.5, 1.1).
    pub payloads: Vec<f64>,
    /// Maximum speeds of the sweep (rad/s).
    pub sweep_speeds: Vec<f64>,
    /// Motions per sweep speed.
    pub n_sweep: usize,
    /// Random pre-grasp placements.
    pub n_pregrasp: usize,
    /// Which main-set motion the example figures show.
    pub example_index: usize,
    /// Held-out motions per kind of the motion-kinds suite (the issue: 30).
    pub n_kinds: usize,
    /// Marks a reduced run in the report.
    pub quick: bool,
}

impl Scale {
    /// The paper's protocol.
    pub fn paper() -> Scale {
        Scale {
            n_main: 100,
            speed: 1.0,
            n_payload: 20,
            payloads: vec![0.25, 0.5, 1.1],
            sweep_speeds: vec![0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4],
            n_sweep: 20,
            n_pregrasp: 20,
            example_index: 0,
            n_kinds: 30,
            quick: false,
        }
    }

    /// A few motions per experiment, for a smoke test of the whole pipeline.
    pub fn quick() -> Scale {
        Scale {
            n_main: 6,
            n_payload: 3,
            payloads: vec![1.1],
            sweep_speeds: vec![0.4, 1.0, 1.4],
            n_sweep: 3,
            n_pregrasp: 3,
            n_kinds: 2,
            quick: true,
            ..Scale::paper()
        }
    }

    /// Reject sizes no confidence interval can be formed from, and bad speeds or payloads.
    pub fn validate(&self) -> Result<(), EvalError> {
        let bad = |what, value: String| Err(EvalError::InvalidOption { what, value });
        for (what, n) in [
            ("n_main", self.n_main),
            ("n_payload", self.n_payload),
            ("n_sweep", self.n_sweep),
            ("n_pregrasp", self.n_pregrasp),
            ("n_kinds", self.n_kinds),
        ] {
            if n < 2 {
                return bad(what, format!("{n} (at least 2 for a confidence interval)"));
            }
        }
        if self.n_payload > self.n_main {
            return bad(
                "n_payload",
                format!("{} exceeds n_main {}", self.n_payload, self.n_main),
            );
        }
        if self.example_index >= self.n_main {
            return bad(
                "example_index",
                format!("{} not below n_main {}", self.example_index, self.n_main),
            );
        }
        for &s in self.sweep_speeds.iter().chain([&self.speed]) {
            if !(s.is_finite() && s > 0.0) {
                return bad("speed", format!("{s} rad/s"));
            }
        }
        if let Some(kg) = self
            .payloads
            .iter()
            .find(|kg| !(kg.is_finite() && **kg > 0.0))
        {
            return bad("payload", format!("{kg} kg"));
        }
        Ok(())
    }
}

/// The whole protocol: main tables (with the ablation when its model is given), payload
/// table, speed sweep, pre-grasp placements, the motion-kinds suite and the example figures'
/// data. `per_seed` holds
/// the models of each training seed, primary first: the main tables use every seed, the other
/// experiments the primary seed's models.
pub fn run_all(
    setup: &Setup,
    per_seed: &[(u64, Methods)],
    scale: &Scale,
) -> Result<(Results, examples::ExampleData), EvalError> {
    scale.validate()?;
    let Some((_, methods)) = per_seed.first() else {
        return Err(EvalError::MissingModel {
            experiment: "the evaluation",
            model: "any trained model",
        });
    };
    let motions =
        crate::calibrate::eval_motions(setup.profile, scale.n_main, scale.speed, setup.seed)?;
    let table = main_table(setup, per_seed, &motions)?;
    let payload = payload_table(setup, methods, &motions[..scale.n_payload], &scale.payloads)?;
    let sweep = speed_sweep(setup, methods, &scale.sweep_speeds, scale.n_sweep)?;
    let (pre, trace) = pregrasp(
        setup,
        methods,
        scale.n_pregrasp,
        scale.speed,
        &PregraspGeometry::default(),
    )?;
    let mut ex = examples(
        setup,
        methods,
        &motions[scale.example_index],
        scale.example_index,
    )?;
    ex.pregrasp = Some(trace);
    let kinds = kinds_suite(setup, methods, scale.n_kinds, scale.speed)?;
    let results = Results {
        run: RunInfo {
            profile: setup.profile.name.clone(),
            seed: setup.seed,
            speed: scale.speed,
            quick: scale.quick,
            joints: motions.first().map_or(0, |m| m.traj.dof()),
            training_seeds: per_seed.iter().map(|(s, _)| *s).collect(),
        },
        methods: table,
        payload,
        speed_sweep: sweep,
        pregrasp: Some(pre),
        kinds: Some(kinds),
        lookahead: None,
        mixes: None,
        adaptation: None,
        tuning: None,
    };
    Ok((results, ex))
}
