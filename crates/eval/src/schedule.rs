//! The learned methods of the paper's tables and how `reproduce` trains them: the one list the
//! training schedule, the evaluation and the report share.
//!
//! Training runs two models at a time (one per core of a 2-core machine), each on its own
//! thread with candle single-threaded: FIN with FC, then DWH with RNN, then the two FIN-DWH
//! variants, which both start from the trained FIN. Every model is deterministic for its seed,
//! so the order of completion changes nothing.

use crate::experiments::Methods;
use crate::EvalError;
use deploy::{Arch, ModelFile};
use learn::{Epoch, RunOptions, TrainConfig};
use record::Dataset;
use std::path::Path;
use std::sync::Arc;

/// A learned method of the tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Learned {
    /// The forward model, trained first and frozen inside FIN-DWH.
    Fin,
    /// The MLP inverse model.
    Fc,
    /// The recurrent inverse model.
    Rnn,
    /// The dynoNet Wiener–Hammerstein inverse model.
    Dwh,
    /// DWH with the frozen FIN's prediction appended to its input.
    FinDwh,
    /// The ablation: FIN-DWH with the FIN trained jointly.
    FinDwhUnfrozen,
}

impl Learned {
    /// The training phases, two models at a time.
    pub const PHASES: [[Learned; 2]; 3] = [
        [Learned::Fin, Learned::Fc],
        [Learned::Dwh, Learned::Rnn],
        [Learned::FinDwh, Learned::FinDwhUnfrozen],
    ];

    /// Key in `results.json` and file stem of the trained model.
    pub fn key(self) -> &'static str {
        match self {
            Learned::Fin => "fin",
            Learned::Fc => "fc",
            Learned::Rnn => "rnn",
            Learned::Dwh => "dwh",
            Learned::FinDwh => "fin_dwh",
            Learned::FinDwhUnfrozen => "fin_dwh_unfrozen",
        }
    }

    /// The architecture.
    pub fn arch(self) -> Arch {
        match self {
            Learned::Fin => Arch::Fin,
            Learned::Fc => Arch::Fc,
            Learned::Rnn => Arch::Rnn,
            Learned::Dwh => Arch::Dwh,
            Learned::FinDwh | Learned::FinDwhUnfrozen => Arch::FinDwh,
        }
    }

    /// The training options: the budgeted preset ([`TrainConfig::fast`]) with `seed`.
    pub fn config(self, seed: u64) -> TrainConfig {
        TrainConfig {
            seed,
            train_fin: self == Learned::FinDwhUnfrozen,
            ..TrainConfig::fast(self.arch())
        }
    }
}

/// Hears every epoch of every model: the method and learn's report.
pub type OnEpoch = Arc<dyn Fn(Learned, &Epoch) + Send + Sync>;

/// The models trained by [`train_all`].
#[derive(Clone, Debug, Default)]
pub struct Trained {
    models: Vec<(Learned, ModelFile)>,
}

impl Trained {
    /// The model of `method`, when trained.
    pub fn get(&self, method: Learned) -> Option<&ModelFile> {
        self.models
            .iter()
            .find(|(m, _)| *m == method)
            .map(|(_, f)| f)
    }

    /// The inverse models for the evaluation.
    pub fn methods(&self) -> Methods<'_> {
        Methods {
            fc: self.get(Learned::Fc),
            rnn: self.get(Learned::Rnn),
            dwh: self.get(Learned::Dwh),
            fin_dwh: self.get(Learned::FinDwh),
            fin_dwh_unfrozen: self.get(Learned::FinDwhUnfrozen),
        }
    }
}

/// Trains every learned method on `data` with `seed`, phase by phase, writing
/// `<work>/<key>.safetensors`; `on_epoch` hears every epoch of every model (from the training
/// threads).
pub fn train_all(
    data: &Dataset,
    seed: u64,
    work: &Path,
    on_epoch: OnEpoch,
) -> Result<Trained, EvalError> {
    let mut done = Trained::default();
    for phase in Learned::PHASES {
        let fin = done.get(Learned::Fin).cloned();
        let trained = std::thread::scope(|s| {
            let handles: Vec<_> = phase
                .iter()
                .map(|&m| {
                    let fin = fin.clone();
                    let on_epoch = on_epoch.clone();
                    s.spawn(move || {
                        let out = work.join(format!("{}.safetensors", m.key()));
                        let opts = RunOptions {
                            progress: Some(Arc::new(move |e: &Epoch| on_epoch(m, e))),
                            resume: false,
                        };
                        learn::train(m.arch(), data, &m.config(seed), fin.as_ref(), &out, &opts)
                            .map(|f| (m, f))
                            .map_err(|source| EvalError::Learn {
                                method: m.key().into(),
                                source: Box::new(source),
                            })
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
                .collect::<Result<Vec<_>, _>>()
        })?;
        done.models.extend(trained);
    }
    Ok(done)
}
