//! Example data behind the figures: one held-out trajectory executed by the baseline and by
//! FIN-DWH (paper Figs. 5 and 6), and one pre-grasp clearance trace.

use super::execute::baseline_and_fin_dwh;
use super::main_table::simulator;
use super::path::eef_positions;
use super::setup::{Methods, Setup};
use crate::EvalError;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use traj::Sample;

/// One joint's signals against time; the desired and command series have T samples, the
/// achieved ones run on while the arm settles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointSeries {
    /// Positions (rad).
    pub pos_desired: Vec<f64>,
    pub pos_baseline: Vec<f64>,
    pub pos_fin_dwh: Vec<f64>,
    pub pos_command: Vec<f64>,
    /// Velocities (rad/s).
    pub vel_desired: Vec<f64>,
    pub vel_baseline: Vec<f64>,
    pub vel_fin_dwh: Vec<f64>,
    pub vel_command: Vec<f64>,
}

/// End-effector positions (m, base frame) from forward kinematics of each path's samples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EefPaths {
    pub desired_m: Vec<[f64; 3]>,
    pub baseline_m: Vec<[f64; 3]>,
    pub fin_dwh_m: Vec<[f64; 3]>,
}

/// Signed sphere–box distance against time for one pre-grasp placement: (time s, distance m)
/// pairs; the desired path at the command rate, the achieved ones at the sensor rate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PregraspTrace {
    pub desired_m: Vec<(f64, f64)>,
    pub baseline_m: Vec<(f64, f64)>,
    pub fin_dwh_m: Vec<(f64, f64)>,
}

/// Everything the example figures draw.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExampleData {
    /// Index of the trajectory in the evaluation set.
    pub index: usize,
    /// Name of the plotted joint (shoulder yaw, `left_s0` on Baxter).
    pub joint_name: String,
    /// Sample period (s).
    pub dt: f64,
    pub joint: JointSeries,
    pub eef: EefPaths,
    /// A pre-grasp clearance trace, when the pre-grasp experiment ran.
    pub pregrasp: Option<PregraspTrace>,
}

fn check_all<'a>(field: &str, values: impl IntoIterator<Item = &'a f64>) -> Result<(), EvalError> {
    match values.into_iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(EvalError::NonFinite {
            field: field.to_string(),
            value,
        }),
        None => Ok(()),
    }
}

impl ExampleData {
    /// Refuse NaN or infinity anywhere in the plotted data, naming the series.
    pub fn check_finite(&self) -> Result<(), EvalError> {
        let j = &self.joint;
        for (name, v) in [
            ("pos_desired", &j.pos_desired),
            ("pos_baseline", &j.pos_baseline),
            ("pos_fin_dwh", &j.pos_fin_dwh),
            ("pos_command", &j.pos_command),
            ("vel_desired", &j.vel_desired),
            ("vel_baseline", &j.vel_baseline),
            ("vel_fin_dwh", &j.vel_fin_dwh),
            ("vel_command", &j.vel_command),
        ] {
            check_all(&format!("examples.joint.{name}"), v)?;
        }
        for (name, v) in [
            ("desired_m", &self.eef.desired_m),
            ("baseline_m", &self.eef.baseline_m),
            ("fin_dwh_m", &self.eef.fin_dwh_m),
        ] {
            check_all(&format!("examples.eef.{name}"), v.iter().flatten())?;
        }
        if let Some(p) = &self.pregrasp {
            for (name, v) in [
                ("desired_m", &p.desired_m),
                ("baseline_m", &p.baseline_m),
                ("fin_dwh_m", &p.fin_dwh_m),
            ] {
                check_all(
                    &format!("examples.pregrasp.{name}"),
                    v.iter().flat_map(|(t, d)| [t, d]),
                )?;
            }
        }
        Ok(())
    }
}

fn column(m: &DMatrix<f64>, j: usize) -> Vec<f64> {
    m.column(j).iter().copied().collect()
}

fn points(p: &[nalgebra::Point3<f64>]) -> Vec<[f64; 3]> {
    p.iter().map(|p| [p.x, p.y, p.z]).collect()
}

/// Run the baseline and FIN-DWH on one motion (`index` of the main set, whose noise seed it
/// reuses) and gather what the figures draw: the shoulder-yaw joint (the joint whose name ends
/// in `s0`, else the first) and the end-effector paths.
pub fn examples(
    setup: &Setup,
    methods: &Methods,
    motion: &Sample,
    index: usize,
) -> Result<ExampleData, EvalError> {
    let fin_dwh = methods.require_fin_dwh("the example figures")?;
    let sim = simulator(setup, 0.0)?;
    let one = std::slice::from_ref(motion);
    let (base, ours) = baseline_and_fin_dwh(setup, &sim, fin_dwh, "example", one, index, false)?;
    let (b, o) = (&base.executions[0].recording, &ours.executions[0].recording);
    let command = &o.command;
    let desired = &motion.traj;
    let j = desired
        .joints
        .iter()
        .position(|n| n.ends_with("s0"))
        .unwrap_or(0);
    let arm = sim.arm();
    Ok(ExampleData {
        index,
        joint_name: desired.joints[j].clone(),
        dt: desired.dt,
        joint: JointSeries {
            pos_desired: column(&desired.pos, j),
            pos_baseline: column(&b.achieved.pos, j),
            pos_fin_dwh: column(&o.achieved.pos, j),
            pos_command: column(&command.pos, j),
            vel_desired: column(&desired.vel, j),
            vel_baseline: column(&b.achieved.vel, j),
            vel_fin_dwh: column(&o.achieved.vel, j),
            vel_command: column(&command.vel, j),
        },
        eef: EefPaths {
            desired_m: points(&eef_positions(arm, "example desired path", &desired.pos)?),
            baseline_m: points(&eef_positions(
                arm,
                "example baseline path",
                &b.achieved.pos,
            )?),
            fin_dwh_m: points(&eef_positions(
                arm,
                "example FIN-DWH path",
                &o.achieved.pos,
            )?),
        },
        pregrasp: None,
    })
}
