//! The learned methods of the paper's tables and how `reproduce` trains them: the one list the
//! training schedule, the evaluation and the report share.
//!
//! Every method is trained once per training seed (`reproduce`: three), on the same dataset.
//! The trainings form a queue of [`Job`]s run by one worker thread per core, each with candle
//! single-threaded; a FIN-DWH job waits for the FIN of its seed, which it freezes inside (or,
//! for the ablation, starts from). The longest jobs are queued first, so the two cores stay
//! busy. Every model is deterministic for its seed, so the order of completion changes nothing.

use crate::experiments::Methods;
use crate::EvalError;
use deploy::{Arch, ModelFile};
use learn::{Epoch, RunOptions, TrainConfig};
use record::Dataset;
use std::path::Path;
use std::sync::{Arc, Condvar, Mutex};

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
    /// Every learned method, in the order its jobs are queued: the FIN first (FIN-DWH needs
    /// it), then the longest trainings.
    pub const ALL: [Learned; 6] = [
        Learned::Fin,
        Learned::FinDwhUnfrozen,
        Learned::FinDwh,
        Learned::Dwh,
        Learned::Rnn,
        Learned::Fc,
    ];

    /// The method that must be trained first, with the same seed: the FIN of FIN-DWH.
    pub fn needs(self) -> Option<Learned> {
        matches!(self, Learned::FinDwh | Learned::FinDwhUnfrozen).then_some(Learned::Fin)
    }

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

/// One training: a method with its training seed (initialisation, split, shuffling).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Job {
    pub method: Learned,
    pub seed: u64,
}

impl Job {
    /// The model file `<work>/<key>.safetensors` for the first training seed, and
    /// `<key>.seed<seed>.safetensors` for the others.
    pub fn file(self, work: &Path, first_seed: u64) -> std::path::PathBuf {
        seed_file(work, self.method.key(), self.seed, self.seed == first_seed)
    }
}

/// The model file of `key` trained with `seed`: `<dir>/<key>.safetensors` for the primary
/// (first) training seed, `<dir>/<key>.seed<seed>.safetensors` for the others.
pub(crate) fn seed_file(dir: &Path, key: &str, seed: u64, primary: bool) -> std::path::PathBuf {
    if primary {
        dir.join(format!("{key}.safetensors"))
    } else {
        dir.join(format!("{key}.seed{seed}.safetensors"))
    }
}

/// The training jobs for `seeds` (the first is the primary seed): every method for each seed,
/// except the FIN-unfrozen ablation, which only the primary seed trains (it is one row of the
/// ablation table, not a method of the comparison). Queued FINs first, then by method in
/// [`Learned::ALL`] order, seeds in turn.
pub fn jobs(seeds: &[u64]) -> Vec<Job> {
    let mut out = Vec::new();
    for method in Learned::ALL {
        for (i, &seed) in seeds.iter().enumerate() {
            if method != Learned::FinDwhUnfrozen || i == 0 {
                out.push(Job { method, seed });
            }
        }
    }
    out
}

/// Hears every epoch of every model: the job and learn's report.
pub type OnEpoch = Arc<dyn Fn(Job, &Epoch) + Send + Sync>;

/// The models trained by [`train_all`].
#[derive(Clone, Debug, Default)]
pub struct Trained {
    /// The training seeds, primary first.
    pub seeds: Vec<u64>,
    models: Vec<(Job, ModelFile)>,
}

impl Trained {
    /// Models trained elsewhere, for `seeds` (primary first): each `(job, file)` pair the
    /// model of `job`. [`crate::lookahead_study`] reuses what it holds instead of training it
    /// again; `Trained::new(seeds, vec![])` holds only the seeds.
    pub fn new(seeds: Vec<u64>, models: Vec<(Job, ModelFile)>) -> Self {
        Self { seeds, models }
    }

    /// The model of `method` trained with `seed`, when trained.
    pub fn get(&self, method: Learned, seed: u64) -> Option<&ModelFile> {
        self.models
            .iter()
            .find(|(j, _)| j.method == method && j.seed == seed)
            .map(|(_, f)| f)
    }

    /// The inverse models of one training seed, for the evaluation.
    pub fn methods(&self, seed: u64) -> Methods<'_> {
        Methods {
            fc: self.get(Learned::Fc, seed),
            rnn: self.get(Learned::Rnn, seed),
            dwh: self.get(Learned::Dwh, seed),
            fin_dwh: self.get(Learned::FinDwh, seed),
            fin_dwh_unfrozen: self.get(Learned::FinDwhUnfrozen, seed),
        }
    }

    /// Tunes the correction lead and goal blend of every inverse model on the plant of `setup`
    /// with the last training motions of `data` ([`crate::tune_and_save`]), rewriting each file
    /// under `work` where [`Job::file`] put it. Rows in [`jobs`] order, so the same for any
    /// completion order.
    pub fn tune(
        &mut self,
        setup: &crate::Setup,
        data: &Dataset,
        work: &Path,
    ) -> Result<Vec<crate::TuneRow>, EvalError> {
        let sim = crate::experiments::simulator(setup, 0.0)?;
        let first = self.seeds.first().copied().unwrap_or_default();
        let mut rows = Vec::new();
        for job in jobs(&self.seeds) {
            let Some((_, model)) = self.models.iter_mut().find(|(j, _)| *j == job) else {
                continue;
            };
            if job.method == Learned::Fin {
                continue;
            }
            let key = job.method.key();
            let path = job.file(work, first);
            let mut row = crate::tune_and_save(setup, &sim, model, data, key, &path)?;
            row.seed = job.seed;
            rows.push(row);
        }
        Ok(rows)
    }

    /// The inverse models of every training seed, primary first.
    pub fn per_seed(&self) -> Vec<(u64, Methods<'_>)> {
        self.seeds.iter().map(|&s| (s, self.methods(s))).collect()
    }
}

/// The queue the workers share.
struct Queue {
    pending: Vec<Job>,
    done: Vec<(Job, ModelFile)>,
    failed: Option<EvalError>,
}

/// Trains every job of [`jobs`]`(seeds)` on `data`, one worker per core, writing each model
/// where [`Job::file`] says; `on_epoch` hears every epoch of every model (from the workers).
pub fn train_all(
    data: &Dataset,
    seeds: &[u64],
    work: &Path,
    on_epoch: OnEpoch,
) -> Result<Trained, EvalError> {
    let Some(&first) = seeds.first() else {
        return Err(EvalError::InvalidOption {
            what: "training seeds",
            value: "none (at least one)".into(),
        });
    };
    if let Some(i) = (1..seeds.len()).find(|&i| seeds[..i].contains(&seeds[i])) {
        return Err(EvalError::InvalidOption {
            what: "training seeds",
            value: format!("{} given twice", seeds[i]),
        });
    }
    let pending = jobs(seeds);
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(pending.len());
    let queue = Mutex::new(Queue {
        pending,
        done: Vec::new(),
        failed: None,
    });
    let ready = Condvar::new();
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| worker(data, first, work, &on_epoch, &queue, &ready));
        }
    });
    let q = queue.into_inner().unwrap_or_else(|p| p.into_inner());
    if let Some(e) = q.failed {
        return Err(e);
    }
    Ok(Trained {
        seeds: seeds.to_vec(),
        models: q.done,
    })
}

/// One worker: takes the first pending job whose FIN is trained, trains it, and repeats until
/// the queue is empty or a job failed.
fn worker(
    data: &Dataset,
    first: u64,
    work: &Path,
    on_epoch: &OnEpoch,
    queue: &Mutex<Queue>,
    ready: &Condvar,
) {
    let lock = || queue.lock().unwrap_or_else(|p| p.into_inner());
    // A panicking training must not leave the other workers waiting for its FIN forever.
    struct Wake<'a>(&'a Mutex<Queue>, &'a Condvar);
    impl Drop for Wake<'_> {
        fn drop(&mut self) {
            if std::thread::panicking() {
                let mut q = self.0.lock().unwrap_or_else(|p| p.into_inner());
                q.pending.clear();
                self.1.notify_all();
            }
        }
    }
    let _wake = Wake(queue, ready);
    loop {
        let (job, fin) = {
            let mut q = lock();
            loop {
                if q.failed.is_some() || q.pending.is_empty() {
                    return;
                }
                let fin_of = |j: &Job, done: &[(Job, ModelFile)]| match j.method.needs() {
                    None => Some(None),
                    Some(m) => done
                        .iter()
                        .find(|(d, _)| d.method == m && d.seed == j.seed)
                        .map(|(_, f)| Some(f.clone())),
                };
                let next = q
                    .pending
                    .iter()
                    .enumerate()
                    .find_map(|(i, j)| fin_of(j, &q.done).map(|f| (i, f)));
                match next {
                    Some((i, fin)) => break (q.pending.remove(i), fin),
                    None => q = ready.wait(q).unwrap_or_else(|p| p.into_inner()),
                }
            }
        };
        let m = job.method;
        let on_epoch = on_epoch.clone();
        let opts = RunOptions {
            progress: Some(Arc::new(move |e: &Epoch| on_epoch(job, e))),
            resume: false,
        };
        let out = job.file(work, first);
        let result = learn::train(
            m.arch(),
            data,
            &m.config(job.seed),
            fin.as_ref(),
            &out,
            &opts,
        )
        .map_err(|source| EvalError::Learn {
            method: m.key().into(),
            source: Box::new(source),
        });
        let mut q = lock();
        match result {
            Ok(f) => q.done.push((job, f)),
            Err(e) => {
                q.failed.get_or_insert(e);
            }
        }
        ready.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_method_per_seed_the_ablation_once_and_fins_first() {
        let j = jobs(&[4, 9]);
        assert_eq!(j.len(), 2 * 5 + 1);
        assert_eq!(
            &j[..2],
            &[
                Job {
                    method: Learned::Fin,
                    seed: 4
                },
                Job {
                    method: Learned::Fin,
                    seed: 9
                }
            ]
        );
        let ablation: Vec<u64> = j
            .iter()
            .filter(|x| x.method == Learned::FinDwhUnfrozen)
            .map(|x| x.seed)
            .collect();
        assert_eq!(ablation, [4]);
        for m in [Learned::Fc, Learned::Rnn, Learned::Dwh, Learned::FinDwh] {
            assert_eq!(j.iter().filter(|x| x.method == m).count(), 2, "{m:?}");
        }
        // A job's FIN is queued before it.
        for (i, x) in j.iter().enumerate() {
            if let Some(need) = x.method.needs() {
                assert!(j[..i].iter().any(|y| y.method == need && y.seed == x.seed));
            }
        }
        let work = Path::new("w");
        assert_eq!(j[0].file(work, 4), work.join("fin.safetensors"));
        assert_eq!(j[1].file(work, 4), work.join("fin.seed9.safetensors"));
    }

    #[test]
    fn no_seed_or_a_repeated_seed_is_refused() {
        let data = Dataset {
            meta: record::DatasetMeta {
                version: 2,
                robot: "r".into(),
                dt: 0.05,
                joints: Vec::new(),
                limits: Vec::new(),
                profile: "p".into(),
                seed: 1,
                mode: "position_w_id".into(),
                goal_blend: Default::default(),
            },
            records: Vec::new(),
        };
        let quiet: OnEpoch = Arc::new(|_, _| {});
        let dir = Path::new("/nonexistent");
        for seeds in [&[][..], &[3, 3][..]] {
            let e = train_all(&data, seeds, dir, quiet.clone()).unwrap_err();
            assert!(e.to_string().contains("training seeds"), "{e}");
        }
    }
}
