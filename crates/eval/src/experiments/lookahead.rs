//! Lookahead windows (the paper's future work): DWH and FIN-DWH whose input window holds the
//! desired points t … t + k instead of the paper's t and t + 1 (`deploy::window`), for each k
//! asked, on the first main evaluation motions, against the baseline on the same motions and
//! noise.
//!
//! Every model is trained as `reproduce` trains its method ([`Learned::config`]: the budgeted
//! preset and the seed) with the window's lookahead set to k, once per training seed. For each
//! seed one FIN with the paper's window is trained first and frozen inside that seed's
//! FIN-DWHs: it reads the first 6N values of the k-window (its own window), so the FIN-DWHs
//! differ only in what their DWH sees. With the paper's window (the FIN, and DWH and FIN-DWH
//! at k = 1) that training is the main run's, so the study takes those models from the
//! [`Trained`] it is given (the main run's, on the same data) and trains only what it lacks.
//! Models are trained two at a time, each on its own thread (as [`crate::schedule`] does),
//! and written to
//! `<work>/lookahead/<key>_k<k>.safetensors` for the first seed and
//! `<key>_k<k>.seed<s>.safetensors` for the others. Each row is over the per-trajectory mean
//! across seeds, with the seeds' spread, as in the main table. The runtime is the first seed's
//! model's: one `deploy::feedforward` call per trajectory, timed one trajectory at a time, as
//! in Table I's runtime column.
//!
//! For each k > 1 one more FIN-DWH reads k FIN predictions (`deploy::ModelFile::fin_steps`):
//! the same FIN run on each of the k paper windows inside the k-window, so the DWH sees the
//! arm predicted at t + 1, …, t + k (`<work>/lookahead/fin_dwh_k<k>_s<k>.safetensors`).

use super::execute::{evaluate, Control};
use super::main_table::{over_seeds, simulator};
use super::setup::Setup;
use super::Scale;
use crate::results::LookaheadRow;
use crate::schedule::{Learned, Trained};
use crate::EvalError;
use deploy::ModelFile;
use learn::{Epoch, RunOptions, TrainConfig};
use record::Dataset;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Hears every epoch of every model of the study: the training seed, the lookahead k, the
/// method (FIN, DWH or FIN-DWH) and learn's report.
pub type LookaheadEpoch = Arc<dyn Fn(u64, usize, Learned, &Epoch) + Send + Sync>;

/// The methods compared for each k, in table order.
const METHODS: [Learned; 2] = [Learned::Dwh, Learned::FinDwh];

/// One training of the study: a method with a lookahead and (FIN-DWH) FIN steps.
#[derive(Clone, Copy)]
struct Job {
    method: Learned,
    k: usize,
    fin_steps: usize,
}

impl Job {
    /// The study's jobs for lookahead `k`: [`METHODS`], then FIN-DWH with `k` FIN steps when
    /// k > 1.
    fn for_lookahead(k: usize) -> impl Iterator<Item = Job> {
        let paper = METHODS.map(|method| Job {
            method,
            k,
            fin_steps: 1,
        });
        let steps = (k > 1).then_some(Job {
            method: Learned::FinDwh,
            k,
            fin_steps: k,
        });
        paper.into_iter().chain(steps)
    }

    /// `<method>_k<k>`, with `_s<s>` for more than one FIN step.
    fn key(self) -> String {
        match self.fin_steps {
            1 => format!("{}_k{}", self.method.key(), self.k),
            s => format!("{}_k{}_s{s}", self.method.key(), self.k),
        }
    }

    /// The model file for training seed `seed`; `primary` (the first seed) has no suffix.
    fn out(self, dir: &Path, seed: u64, primary: bool) -> PathBuf {
        crate::schedule::seed_file(dir, &self.key(), seed, primary)
    }

    fn config(self, seed: u64) -> TrainConfig {
        TrainConfig {
            lookahead: self.k,
            fin_steps: self.fin_steps,
            ..self.method.config(seed)
        }
    }
}

/// Trains `jobs` two at a time with training seed `seed` (`primary`: the first), gathered in
/// job order, and tunes each inverse model's correction lead and goal blend on the plant of
/// `setup` with the last training motions of `data` ([`super::tune`]).
fn train_jobs(
    setup: &Setup,
    jobs: &[Job],
    data: &Dataset,
    (seed, primary): (u64, bool),
    dir: &Path,
    fin: Option<&ModelFile>,
    on_epoch: &LookaheadEpoch,
) -> Result<Vec<ModelFile>, EvalError> {
    let mut done = Vec::with_capacity(jobs.len());
    for pair in jobs.chunks(2) {
        let trained = std::thread::scope(|s| {
            let handles: Vec<_> = pair
                .iter()
                .map(|&job| {
                    let on_epoch = on_epoch.clone();
                    s.spawn(move || {
                        let opts = RunOptions {
                            progress: Some(Arc::new(move |e: &Epoch| {
                                on_epoch(seed, job.k, job.method, e)
                            })),
                            resume: false,
                        };
                        let (arch, cfg) = (job.method.arch(), job.config(seed));
                        let out = job.out(dir, seed, primary);
                        learn::train(arch, data, &cfg, fin, &out, &opts).map_err(|source| {
                            EvalError::Learn {
                                method: format!("{} (seed {seed})", job.key()),
                                source: Box::new(source),
                            }
                        })
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
                .collect::<Result<Vec<_>, _>>()
        })?;
        done.extend(trained);
    }
    let sim = simulator(setup, 0.0)?;
    for (job, model) in jobs.iter().zip(&mut done) {
        if job.method != Learned::Fin {
            let out = job.out(dir, seed, primary);
            super::tune::tune_and_save(setup, &sim, model, data, &job.key(), &out)?;
        }
    }
    Ok(done)
}

/// For each lookahead in `ks` (each 1 to `deploy::window::MAX_LOOKAHEAD`), trains DWH,
/// FIN-DWH and (k > 1) FIN-DWH with k FIN steps on `data` with each training seed of
/// `main.seeds` (at least one; the first is the primary) and evaluates them on the first
/// `n_eval` (at least 2) main evaluation motions at the main tables' speed: one row per model,
/// in the order of `ks`, DWH first, over the seeds, with the improvement over the baseline on
/// the same motions. The FIN, DWH and FIN-DWH that `main` holds for a seed stand in for that
/// seed's paper-window trainings: they must come from [`crate::train_all`] on the same `data`
/// (not checked); DWH and FIN-DWH are taken only with the seed's FIN and only with the
/// paper's window, freezing that FIN (checked).
/// New models go to `<work>/lookahead/`; `on_epoch` hears every epoch (from the training
/// threads).
pub fn lookahead_study(
    setup: &Setup,
    data: &Dataset,
    ks: &[usize],
    main: &Trained,
    n_eval: usize,
    work: &Path,
    on_epoch: LookaheadEpoch,
) -> Result<Vec<LookaheadRow>, EvalError> {
    let seeds = &main.seeds;
    if n_eval < 2 {
        return Err(EvalError::InvalidOption {
            what: "n_eval",
            value: format!("{n_eval} (at least 2 for a confidence interval)"),
        });
    }
    if seeds.is_empty() {
        return Err(EvalError::InvalidOption {
            what: "lookahead training seeds",
            value: "[] (at least one)".into(),
        });
    }
    if let Some(&k) = ks
        .iter()
        .find(|&&k| deploy::window::check_lookahead(k).is_err())
    {
        return Err(EvalError::InvalidOption {
            what: "lookahead",
            value: format!("{k} (1 to {})", deploy::window::MAX_LOOKAHEAD),
        });
    }
    let dir = work.join("lookahead");
    std::fs::create_dir_all(&dir).map_err(|source| EvalError::Io {
        path: dir.clone(),
        source,
    })?;
    let fin_job = Job {
        method: Learned::Fin,
        k: 1,
        fin_steps: 1,
    };
    let jobs: Vec<Job> = ks.iter().flat_map(|&k| Job::for_lookahead(k)).collect();
    let mut per_seed = Vec::with_capacity(seeds.len());
    for (i, &seed) in seeds.iter().enumerate() {
        let run = (seed, i == 0);
        let held_fin = main.get(Learned::Fin, seed);
        let fin = match held_fin {
            Some(fin) => fin.clone(),
            None => train_jobs(setup, &[fin_job], data, run, &dir, None, &on_epoch)?.remove(0),
        };
        // Only with the seed's FIN, so every FIN-DWH of the seed freezes the same one; one
        // entry per job, the main run's model where it stands in for the training.
        let held: Vec<Option<&ModelFile>> = jobs
            .iter()
            .map(|j| {
                let paper = held_fin.is_some() && (j.k, j.fin_steps) == (1, 1);
                paper.then(|| main.get(j.method, seed)).flatten()
            })
            .collect();
        for (job, m) in jobs
            .iter()
            .zip(&held)
            .filter_map(|(j, m)| m.map(|m| (j, m)))
        {
            let frozen = m.fin.as_ref().is_none_or(|f| f.params == fin.params);
            if (m.lookahead, m.fin_steps) != (1, 1) || !frozen {
                return Err(EvalError::InvalidOption {
                    what: "main run's model for the lookahead study",
                    value: format!(
                        "{} (seed {seed}): lookahead {}, {} FIN steps{} (must be the paper's \
                         window, freezing the seed's FIN)",
                        job.method.key(),
                        m.lookahead,
                        m.fin_steps,
                        if frozen { "" } else { ", another FIN" }
                    ),
                });
            }
        }
        let todo: Vec<Job> = jobs
            .iter()
            .zip(&held)
            .filter_map(|(j, m)| m.is_none().then_some(*j))
            .collect();
        let mut trained =
            train_jobs(setup, &todo, data, run, &dir, Some(&fin), &on_epoch)?.into_iter();
        let models = held.iter().map(|m| m.cloned().or_else(|| trained.next()));
        per_seed.push(models.collect::<Option<Vec<ModelFile>>>().ok_or(
            EvalError::MissingModel {
                experiment: "lookahead study",
                model: "a trained lookahead model",
            },
        )?);
    }

    let motions =
        crate::calibrate::eval_motions(setup.profile, n_eval, Scale::paper().speed, setup.seed)?;
    let sim = simulator(setup, 0.0)?;
    let baseline = evaluate(
        setup,
        &sim,
        Control::Baseline,
        ("baseline", "lookahead: baseline"),
        &motions,
        0,
        false,
    )?
    .stats("baseline")?;
    jobs.iter()
        .enumerate()
        .map(|(j, job)| {
            let key = job.key();
            let mut runs = Vec::with_capacity(seeds.len());
            for (&seed, models) in seeds.iter().zip(&per_seed) {
                let stage = format!("lookahead: {key} (seed {seed})");
                let control = Control::Learned(&models[j]);
                let run = evaluate(setup, &sim, control, (&key, &stage), &motions, 0, false)?;
                runs.push((seed, run));
            }
            Ok(LookaheadRow {
                lookahead: job.k,
                method: job.method.key().to_string(),
                fin_steps: job.fin_steps,
                params: deploy::arch::count(&per_seed[0][j].specs()),
                summary: over_seeds(&key, runs, baseline)?,
            })
        })
        .collect()
}
