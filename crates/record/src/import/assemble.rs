//! A ROS log into recordings: pick the topics, plan one window per trajectory, then cut
//! every window from one pass over the feedback.

use super::commands::{self, Command};
use super::feedback::{Feedback, Sample};
use super::segments::{self, Motion};
use super::select::{select, Source};
use super::window::{Desired, Spec, Step, Window};
use super::{Arm, ImportError, ImportOptions, ImportReport, Skipped};
use crate::recording::Recording;
use crate::ros::Log;
use traj::Trajectory;

pub(crate) fn import_log(
    log: &Log,
    arm: &Arm,
    options: &ImportOptions,
) -> Result<(Vec<Recording>, ImportReport), ImportError> {
    let source = select(log, options)?;
    let mut skipped = Vec::new();
    let (specs, topic) = match &source {
        Source::Commands { commands, feedback } => {
            let cmds = commands::read(log, commands, &arm.joints, options.log_time)?;
            (from_commands(&cmds, arm, &mut skipped), feedback.clone())
        }
        Source::ControllerState { topic } => {
            let mut fb = Feedback::open(log, topic, &arm.joints, options.log_time)?;
            let motions = segments::motions(&mut fb, &arm.limits)?;
            fb.check_used(&arm.joints)?;
            (from_motions(&motions, arm, &mut skipped), topic.clone())
        }
        Source::Csv => unreachable!("a CSV is not a ROS log"),
    };
    let mut fb = Feedback::open(log, &topic, &arm.joints, options.log_time)?;
    let records = cut(&mut fb, specs, arm, options, &mut skipped)?;
    fb.check_used(&arm.joints)?;
    let report = ImportReport {
        source,
        skipped,
        duplicates: fb.duplicates,
    };
    Ok((records, report))
}

/// Number of grid samples from 0 to `end_ns` with the last one at or after the end.
fn grid_len(end_ns: i64, dt: f64) -> usize {
    (end_ns as f64 * 1e-9 / dt - 1e-6).ceil().max(0.0) as usize + 1
}

/// One window per non-empty command, its desired part sampled on the grid; each stops where
/// the next command (an empty one too: a stop) starts.
fn from_commands(cmds: &[Command], arm: &Arm, skipped: &mut Vec<Skipped>) -> Vec<Spec> {
    let dt = arm.dt();
    let n = arm.joints.len();
    let mut specs = Vec::new();
    for (i, c) in cmds.iter().enumerate() {
        let Some(path) = &c.path else { continue };
        let len = grid_len(path.end_ns(), dt);
        if len < 2 {
            skipped.push(Skipped {
                index: c.index,
                time_ns: c.start_ns,
                reason: "a single point (the start is the arm's current state, not logged \
                         in the command)"
                    .into(),
            });
            continue;
        }
        let mut tr = Trajectory::zeros(dt, arm.joints.clone(), len);
        let (mut p, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for k in 0..len {
            path.sample((k as f64 * dt * 1e9).round() as i64, &mut p, &mut v, &mut a);
            for j in 0..n {
                tr.pos[(k, j)] = p[j];
                tr.vel[(k, j)] = v[j];
                tr.acc[(k, j)] = a[j];
            }
        }
        specs.push(Spec {
            index: c.index,
            start_ns: c.start_ns,
            stop_ns: cmds.get(i + 1).map_or(i64::MAX, |n| n.start_ns),
            desired: Desired::Given(tr),
        });
    }
    specs
}

/// One window per finished motion of the controller reference.
fn from_motions(motions: &[Motion], arm: &Arm, skipped: &mut Vec<Skipped>) -> Vec<Spec> {
    let mut specs = Vec::new();
    for (i, m) in motions.iter().enumerate() {
        if m.unfinished {
            skipped.push(Skipped {
                index: m.index,
                time_ns: m.start_ns,
                reason: "the log ends while the reference still moves".into(),
            });
            continue;
        }
        specs.push(Spec {
            index: m.index,
            start_ns: m.start_ns,
            stop_ns: motions.get(i + 1).map_or(i64::MAX, |n| n.start_ns),
            desired: Desired::Reference {
                len: grid_len(m.end_ns.saturating_sub(m.start_ns), arm.dt()).max(2),
                target: m.target.clone(),
            },
        });
    }
    specs
}

/// Cut every window, in order, from one pass over the feedback.
fn cut(
    fb: &mut Feedback<'_>,
    specs: Vec<Spec>,
    arm: &Arm,
    options: &ImportOptions,
    skipped: &mut Vec<Skipped>,
) -> Result<Vec<Recording>, ImportError> {
    let max_gap_ns = (options.max_gap_s * 1e9).round() as i64;
    let (n, dt) = (arm.joints.len(), arm.dt());
    let mut specs = specs.into_iter();
    let open = |s: Spec| Window::new(s, n, dt, &options.settle);
    let mut active = specs.next().map(open);
    let mut records = Vec::new();
    let (mut cur, mut prev) = (Sample::default(), Sample::default());
    let mut has_prev = false;
    let mut close = |w: Window, step: Step, records: &mut Vec<Recording>| match step {
        Step::Done(extra) => {
            let (index, start) = (w.spec.index, w.spec.start_ns);
            let rec = w
                .finish(&arm.joints, extra, options.payload_kg)
                .map_err(|source| ImportError::Recording {
                    index,
                    time_ns: start,
                    source,
                })?;
            match rec {
                Some(r) => records.push(r),
                None => skipped.push(Skipped {
                    index,
                    time_ns: start,
                    reason: "the controller state carries no reference".into(),
                }),
            }
            Ok::<(), ImportError>(())
        }
        Step::Skip(reason) => {
            skipped.push(Skipped {
                index: w.spec.index,
                time_ns: w.spec.start_ns,
                reason,
            });
            Ok(())
        }
        Step::More => Ok(()),
    };
    while active.is_some() && fb.next_into(&mut cur)? {
        while let Some(w) = active.as_mut() {
            let step = w
                .feed(has_prev.then_some(&prev), &cur, max_gap_ns)
                .map_err(|g| ImportError::Gap {
                    path: fb.at.path.clone(),
                    topic: fb.at.topic.clone(),
                    time_ns: g.time_ns,
                    field: fb.time_field().into(),
                    gap_s: g.gap_ns as f64 * 1e-9,
                    limit_s: options.max_gap_s,
                })?;
            if step == Step::More {
                break;
            }
            let w = active.take().expect("active window");
            close(w, step, &mut records)?;
            active = specs.next().map(open);
        }
        std::mem::swap(&mut cur, &mut prev);
        has_prev = true;
    }
    if let Some(w) = active.take() {
        let step = w.end_of_log();
        close(w, step, &mut records)?;
    }
    for s in specs {
        let w = open(s);
        let step = w.end_of_log();
        close(w, step, &mut records)?;
    }
    Ok(records)
}
