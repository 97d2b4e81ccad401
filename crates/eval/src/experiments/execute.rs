//! Running one method over many motions: feed-forward commands (sequential, timed), plant
//! runs (parallel, deterministic), and the per-trajectory metrics of [`crate::metrics`].

use super::setup::Setup;
use crate::results::{Improvement, MethodSummary};
use crate::stat::Stat;
use crate::EvalError;
use deploy::ModelFile;
use rayon::prelude::*;
use robot::{Data, JointLimit, Model};
use sim::{ExecuteOptions, Execution, Mode, Simulator};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;
use traj::{Sample, Trajectory};

/// What drives the inner controller.
#[derive(Clone, Copy)]
pub(crate) enum Control<'a> {
    /// The desired trajectory sent unchanged in plain position mode.
    Position,
    /// The desired trajectory sent unchanged to `position_w_id` (the paper's baseline).
    Baseline,
    /// A learned model's filtered feed-forward commands sent to `position_w_id`.
    Learned(&'a ModelFile),
    /// The ILC oracle's commands, learned per motion by repeating it ([`super::ilc`]).
    Ilc(&'a super::ilc::IlcOptions),
}

/// Feed-forward commands of one model for a set of motions.
pub(crate) struct Commands {
    pub commands: Vec<Trajectory>,
    /// Wall time of each feed-forward call (s).
    pub runtime_s: Vec<f64>,
    /// Command points clamped to the joint limits, over all motions.
    pub clamped: usize,
    /// Whether `runtime_s` was measured (false for the ILC oracle, which is not deployable).
    pub timed: bool,
}

/// One method's runs over a set of motions.
pub(crate) struct Evaluated {
    pub executions: Vec<Execution>,
    pub commands: Option<Commands>,
    /// Per motion: [pos (rad), vel (rad/s), eef (cm), extra (s)].
    pub metrics: Vec<[f64; 4]>,
    /// Per motion: the simulator-only velocity diagnostics (rad/s), true vs desired and
    /// measured vs true ([`crate::metrics::true_vel_errors`]).
    pub true_vel: Vec<[f64; 2]>,
}

/// Feed-forward for every motion, one at a time so each call is timed alone. The deployable
/// network is built once, outside the timing; each timed call is `deploy::feedforward` (model,
/// Savitzky–Golay filter, limit check) for one trajectory.
pub(crate) fn feedforward_all(
    model: &ModelFile,
    key: &str,
    motions: &[Sample],
    limits: &[JointLimit],
) -> Result<Commands, EvalError> {
    let learn_err = |index: usize| {
        move |source| EvalError::Deploy {
            method: key.to_string(),
            index,
            source: Box::new(source),
        }
    };
    let net = deploy::Net::new(model).map_err(learn_err(0))?;
    let mut out = Commands {
        commands: Vec::with_capacity(motions.len()),
        runtime_s: Vec::new(),
        clamped: 0,
        timed: true,
    };
    for (index, m) in motions.iter().enumerate() {
        let start = Instant::now();
        let (command, report) =
            deploy::feedforward(&net, &m.traj, limits).map_err(learn_err(index))?;
        out.runtime_s.push(start.elapsed().as_secs_f64());
        out.clamped += report.total();
        out.commands.push(command);
    }
    Ok(out)
}

/// Per-trajectory metrics of executions against their desired trajectories.
pub(crate) fn metrics(arm: &Model, executions: &[Execution]) -> Result<Vec<[f64; 4]>, EvalError> {
    let mut data = Data::new(arm);
    executions
        .iter()
        .map(|e| crate::metrics::recording(arm, &mut data, &e.recording))
        .collect()
}

/// Run `control` on every motion. Motion `i` gets noise seed `sim::job_seed(seed, first + i)`,
/// so equal indices see equal noise across methods. `full_rate` also keeps the control-rate
/// sensor trace (for the pre-grasp check).
pub(crate) fn evaluate(
    setup: &Setup,
    sim: &Simulator,
    control: Control,
    (key, stage): (&str, &str),
    motions: &[Sample],
    first: usize,
    full_rate: bool,
) -> Result<Evaluated, EvalError> {
    let (mode, commands) = match control {
        Control::Position => (Mode::Position, None),
        Control::Baseline => (Mode::PositionWId, None),
        Control::Learned(model) => (
            Mode::PositionWId,
            Some(feedforward_all(model, key, motions, sim.arm().limits())?),
        ),
        Control::Ilc(opts) => {
            let commands = motions
                .par_iter()
                .enumerate()
                .map(|(i, m)| {
                    let seed = sim::job_seed(setup.seed, first + i);
                    super::ilc::learn(sim, &m.traj, m.speed, seed, opts).map(|l| l.command)
                })
                .collect::<Result<Vec<_>, _>>()?;
            let c = Commands {
                commands,
                runtime_s: Vec::new(),
                clamped: 0,
                timed: false,
            };
            (Mode::PositionWId, Some(c))
        }
    };
    let done = AtomicUsize::new(0);
    let total = motions.len();
    (setup.progress)(stage, 0, total);
    let executions = motions
        .par_iter()
        .enumerate()
        .map(|(i, m)| {
            let command = commands.as_ref().map_or(&m.traj, |c| &c.commands[i]);
            let seed = sim::job_seed(setup.seed, first + i);
            let out = sim.run(
                mode,
                &m.traj,
                command,
                m.speed,
                seed,
                ExecuteOptions { full_rate },
            );
            (setup.progress)(stage, done.fetch_add(1, Ordering::Relaxed) + 1, total);
            out.map_err(|source| EvalError::Sim {
                method: key.to_string(),
                index: first + i,
                source: Box::new(source),
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let metrics = metrics(sim.arm(), &executions)?;
    let true_vel = executions
        .iter()
        .map(|e| {
            let r = &e.recording;
            crate::metrics::true_vel_errors(&r.desired, &r.achieved, &e.true_vel)
        })
        .collect::<Result<_, _>>()?;
    Ok(Evaluated {
        executions,
        commands,
        metrics,
        true_vel,
    })
}

/// The baseline and then FIN-DWH on the same motions and noise seeds, with the progress stages
/// `"{what}: baseline"` and `"{what}: fin_dwh"`.
pub(crate) fn baseline_and_fin_dwh(
    setup: &Setup,
    sim: &Simulator,
    fin_dwh: &ModelFile,
    what: &str,
    motions: &[Sample],
    first: usize,
    full_rate: bool,
) -> Result<(Evaluated, Evaluated), EvalError> {
    let run = |key, control| {
        let stage = format!("{what}: {key}");
        evaluate(
            setup,
            sim,
            control,
            (key, &stage),
            motions,
            first,
            full_rate,
        )
    };
    Ok((
        run("baseline", Control::Baseline)?,
        run("fin_dwh", Control::Learned(fin_dwh))?,
    ))
}

impl Evaluated {
    /// Mean and CI of the four metrics, `key` naming the method in errors.
    pub fn stats(&self, key: &str) -> Result<[Stat; 4], EvalError> {
        let col = |k: usize, name: &str| {
            let xs: Vec<f64> = self.metrics.iter().map(|m| m[k]).collect();
            Stat::of(&format!("{key}.{name}"), &xs)
        };
        Ok([
            col(0, "pos")?,
            col(1, "vel")?,
            col(2, "eef_cm")?,
            col(3, "extra_s")?,
        ])
    }

    /// Mean and CI of true-velocity diagnostic `k` (0 true vs desired, 1 measured vs true).
    fn true_stat(&self, key: &str, k: usize, name: &str) -> Result<Stat, EvalError> {
        let xs: Vec<f64> = self.true_vel.iter().map(|v| v[k]).collect();
        Stat::of(&format!("{key}.{name}"), &xs)
    }

    /// The table row, with the improvement over `baseline` when given.
    pub fn summary(
        &self,
        key: &str,
        baseline: Option<[Stat; 4]>,
    ) -> Result<MethodSummary, EvalError> {
        let [pos, vel, eef_cm, extra_s] = self.stats(key)?;
        let runtime_s = match &self.commands {
            Some(c) if c.timed => Some(Stat::of(&format!("{key}.runtime_s"), &c.runtime_s)?),
            _ => None,
        };
        Ok(MethodSummary {
            vel_true: Some(self.true_stat(key, 0, "vel_true")?),
            vel_sensor: Some(self.true_stat(key, 1, "vel_sensor")?),
            n: self.metrics.len(),
            pos,
            vel,
            eef_cm,
            extra_s,
            runtime_s,
            clamped_points: self.commands.as_ref().map(|c| c.clamped),
            improvement_pct: baseline.map(|b| Improvement::over(b, [pos, vel, eef_cm, extra_s])),
            seeds: None,
        })
    }
}
