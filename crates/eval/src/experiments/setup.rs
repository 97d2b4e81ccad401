//! What every experiment takes: the plant, the seed and a progress sink ([`Setup`]), and the
//! trained models ([`Methods`]).

use crate::EvalError;
use deploy::ModelFile;
use sim::Profile;

/// Progress callback: (stage label, finished, total). Called from worker threads.
pub type Progress<'a> = &'a (dyn Fn(&str, usize, usize) + Sync);

/// What every experiment needs: the plant profile, the evaluation seed, and a progress sink.
#[derive(Clone, Copy)]
pub struct Setup<'a> {
    pub profile: &'a Profile,
    /// Seed of the evaluation motions and the plant noise.
    pub seed: u64,
    pub progress: Progress<'a>,
}

/// The trained models; any may be absent (its rows are then left out). FIN-DWH is required by
/// the payload, speed, example and pre-grasp experiments.
#[derive(Clone, Copy, Default)]
pub struct Methods<'a> {
    pub fc: Option<&'a ModelFile>,
    pub rnn: Option<&'a ModelFile>,
    pub dwh: Option<&'a ModelFile>,
    pub fin_dwh: Option<&'a ModelFile>,
    /// FIN-DWH trained with FIN unfrozen (the ablation).
    pub fin_dwh_unfrozen: Option<&'a ModelFile>,
}

impl<'a> Methods<'a> {
    /// The learned models present, with their `results.json` keys, in table order.
    pub fn learned(&self) -> Vec<(&'static str, &'a ModelFile)> {
        [
            ("fc", self.fc),
            ("rnn", self.rnn),
            ("dwh", self.dwh),
            ("fin_dwh", self.fin_dwh),
            ("fin_dwh_unfrozen", self.fin_dwh_unfrozen),
        ]
        .into_iter()
        .filter_map(|(k, m)| m.map(|m| (k, m)))
        .collect()
    }

    /// FIN-DWH, or a typed error naming the experiment that needs it.
    pub fn require_fin_dwh(&self, experiment: &'static str) -> Result<&'a ModelFile, EvalError> {
        self.fin_dwh.ok_or(EvalError::MissingModel {
            experiment,
            model: "fin_dwh",
        })
    }
}
