//! The pre-grasp example (paper Sec. IV-C, Fig. 7), over random placements.
//!
//! Each trial is a fast evaluation motion whose final pose is taken as a pre-grasp pose. An
//! object (a box) stands just beyond it along the final approach direction, so an arm that
//! overshoots the goal hits it. The end effector is a sphere of `sphere_radius_m` around the
//! gripper frame origin; at the goal the sphere is `margin_m` from the box's near face. The
//! clearance of a run is the minimum signed sphere–box distance along its achieved path at the
//! sensor rate (1 kHz on Baxter's profile), including the settling after the desired end; a
//! negative clearance is a collision.
//!
//! Approach direction: from the last point of the desired end-effector path at least
//! `approach_window_m` before the goal, to the goal.

use super::execute::{baseline_and_fin_dwh, Evaluated};
use super::main_table::simulator;
use super::path::eef_positions;
use super::setup::{Methods, Setup};
use crate::geometry::OrientedBox;
use crate::results::{PregraspSummary, PregraspTrial};
use crate::stat::Stat;
use crate::EvalError;
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use traj::{Domain, Generator, Sample};

pub use super::examples::PregraspTrace;

/// Index of the first pre-grasp motion in traj's evaluation domain: far beyond any main set,
/// so placements never repeat a main-table motion (or, by domain, a training one).
pub const FIRST_INDEX: u64 = 1 << 40;

/// Sizes of the check (m).
#[derive(Clone, Debug, PartialEq)]
pub struct PregraspGeometry {
    /// Sphere around the gripper frame origin standing in for the gripper.
    pub sphere_radius_m: f64,
    /// Gap between that sphere at the goal and the box's near face.
    pub margin_m: f64,
    /// Half side lengths: along the approach, across it (horizontal), and the third axis.
    pub box_half_extents_m: [f64; 3],
    /// Path length before the goal over which the approach direction is taken.
    pub approach_window_m: f64,
    /// Rate of the plotted clearance trace (Hz); the minimum uses every sensor sample.
    pub trace_hz: f64,
}

impl Default for PregraspGeometry {
    /// A 4 cm gripper sphere 1 cm short of a 6 × 10 × 20 cm box (a cereal-box-sized object).
    fn default() -> Self {
        PregraspGeometry {
            sphere_radius_m: 0.04,
            margin_m: 0.01,
            box_half_extents_m: [0.03, 0.05, 0.10],
            approach_window_m: 0.05,
            trace_hz: 100.0,
        }
    }
}

/// Unit approach direction at the end of `path`.
fn approach(path: &[Point3<f64>], window: f64) -> Vector3<f64> {
    let goal = path[path.len() - 1];
    let from = path
        .iter()
        .rev()
        .find(|p| (goal - **p).norm() >= window)
        .unwrap_or(&path[0]);
    let d = goal - from;
    if d.norm() > 1e-9 {
        d.normalize()
    } else {
        Vector3::x()
    }
}

/// The box beyond `goal` along `dir`: its x axis along the approach, y horizontal across it.
pub fn place_box(goal: &Point3<f64>, dir: &Vector3<f64>, g: &PregraspGeometry) -> OrientedBox {
    let up = if dir.cross(&Vector3::z()).norm() > 1e-3 {
        Vector3::z()
    } else {
        Vector3::x()
    };
    let y = up.cross(dir).normalize();
    let z = dir.cross(&y);
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[*dir, y, z]));
    let h = Vector3::from(g.box_half_extents_m);
    let centre = goal + dir * (g.sphere_radius_m + g.margin_m + h.x);
    OrientedBox {
        pose: Isometry3::from_parts(
            Translation3::from(centre.coords),
            UnitQuaternion::from_rotation_matrix(&rot),
        ),
        half_extents: h,
    }
}

/// Sphere–box distance at every sample of a run's sensor trace, as (time, distance) pairs.
fn clearances(
    arm: &robot::Model,
    run: &Evaluated,
    i: usize,
    obj: &OrientedBox,
    g: &PregraspGeometry,
) -> Result<Vec<(f64, f64)>, EvalError> {
    let e = &run.executions[i];
    let trace = e.full_rate.as_ref().unwrap_or(&e.recording.achieved);
    let path = eef_positions(arm, "pre-grasp achieved path", &trace.pos)?;
    Ok(path
        .iter()
        .enumerate()
        .map(|(k, p)| {
            (
                k as f64 * trace.dt,
                obj.sphere_distance(p, g.sphere_radius_m),
            )
        })
        .collect())
}

fn min_of(v: &[(f64, f64)]) -> f64 {
    v.iter().map(|p| p.1).fold(f64::INFINITY, f64::min)
}

/// Keep about `hz` samples per second of a (time, value) trace.
fn decimate(v: &[(f64, f64)], hz: f64) -> Vec<(f64, f64)> {
    let dt = if v.len() > 1 { v[1].0 - v[0].0 } else { 1.0 };
    let step = ((1.0 / (hz * dt)).round() as usize).max(1);
    v.iter().step_by(step).copied().collect()
}

/// `n` random placements at maximum joint speed `speed` (rad/s): collisions and minimum
/// clearances of the baseline and FIN-DWH, and the clearance trace of the first placement.
pub fn pregrasp(
    setup: &Setup,
    methods: &Methods,
    n: usize,
    speed: f64,
    geometry: &PregraspGeometry,
) -> Result<(PregraspSummary, PregraspTrace), EvalError> {
    let fin_dwh = methods.require_fin_dwh("the pre-grasp experiment")?;
    let sim = simulator(setup, 0.0)?;
    let arm = sim.arm();
    let traj_err = |source| EvalError::Traj {
        what: "pre-grasp motions".into(),
        source,
    };
    let mut gen = Generator::new(arm, setup.profile.gen_config()).map_err(traj_err)?;
    let motions: Vec<Sample> = (0..n as u64)
        .map(|i| traj::motion(&mut gen, Domain::Eval, setup.seed, FIRST_INDEX + i, speed))
        .collect::<Result<_, _>>()
        .map_err(traj_err)?;
    let first = FIRST_INDEX as usize;
    let (base, ours) =
        baseline_and_fin_dwh(setup, &sim, fin_dwh, "pre-grasp", &motions, first, true)?;

    let mut trials = Vec::with_capacity(n);
    let mut trace = None;
    for (i, m) in motions.iter().enumerate() {
        let desired = eef_positions(arm, "pre-grasp desired path", &m.traj.pos)?;
        let goal = desired[desired.len() - 1];
        let dir = approach(&desired, geometry.approach_window_m);
        let obj = place_box(&goal, &dir, geometry);
        let d: Vec<(f64, f64)> = desired
            .iter()
            .enumerate()
            .map(|(k, p)| {
                (
                    k as f64 * m.traj.dt,
                    obj.sphere_distance(p, geometry.sphere_radius_m),
                )
            })
            .collect();
        let b = clearances(arm, &base, i, &obj, geometry)?;
        let o = clearances(arm, &ours, i, &obj, geometry)?;
        trials.push(PregraspTrial {
            goal_m: [goal.x, goal.y, goal.z],
            approach: [dir.x, dir.y, dir.z],
            box_centre_m: obj.pose.translation.vector.into(),
            desired_clearance_m: min_of(&d),
            baseline_clearance_m: min_of(&b),
            fin_dwh_clearance_m: min_of(&o),
        });
        if trace.is_none() {
            trace = Some(PregraspTrace {
                desired_m: d,
                baseline_m: decimate(&b, geometry.trace_hz),
                fin_dwh_m: decimate(&o, geometry.trace_hz),
            });
        }
    }
    let count = |f: fn(&PregraspTrial) -> f64| trials.iter().filter(|t| f(t) < 0.0).count();
    let cm = |f: fn(&PregraspTrial) -> f64, what: &str| {
        Stat::of(
            what,
            &trials.iter().map(|t| 100.0 * f(t)).collect::<Vec<_>>(),
        )
    };
    let summary = PregraspSummary {
        trials: n,
        sphere_radius_m: geometry.sphere_radius_m,
        margin_m: geometry.margin_m,
        box_half_extents_m: geometry.box_half_extents_m,
        desired_collisions: count(|t| t.desired_clearance_m),
        baseline_collisions: count(|t| t.baseline_clearance_m),
        fin_dwh_collisions: count(|t| t.fin_dwh_clearance_m),
        baseline_clearance_cm: cm(|t| t.baseline_clearance_m, "pregrasp.baseline_clearance_cm")?,
        fin_dwh_clearance_cm: cm(|t| t.fin_dwh_clearance_m, "pregrasp.fin_dwh_clearance_cm")?,
        per_trial: trials,
    };
    let trace = trace.ok_or(EvalError::InvalidOption {
        what: "pre-grasp placements",
        value: "0".into(),
    })?;
    Ok((summary, trace))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_box_sits_margin_beyond_the_sphere_at_the_goal() {
        let g = PregraspGeometry::default();
        for dir in [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 0.6, -0.8),
            Vector3::new(0.0, 0.0, -1.0),
        ] {
            let goal = Point3::new(0.7, 0.2, 0.1);
            let obj = place_box(&goal, &dir, &g);
            // At the goal the sphere clears the near face by exactly the margin ...
            assert!(
                (obj.sphere_distance(&goal, g.sphere_radius_m) - g.margin_m).abs() < 1e-12,
                "{dir}"
            );
            // ... an overshoot of twice the margin along the approach touches it by one margin ...
            let over = goal + dir * (2.0 * g.margin_m);
            assert!((obj.sphere_distance(&over, g.sphere_radius_m) + g.margin_m).abs() < 1e-12);
            // ... and coming from behind along the approach it only gets farther.
            let back = goal - dir * 0.1;
            assert!(
                (obj.sphere_distance(&back, g.sphere_radius_m) - (g.margin_m + 0.1)).abs() < 1e-12
            );
        }
    }

    #[test]
    fn approach_uses_the_last_window_of_the_path() {
        // An L-shaped path: along +y, then the final 10 cm along +x.
        let mut path: Vec<Point3<f64>> = (0..10)
            .map(|i| Point3::new(0.0, 0.02 * i as f64, 0.0))
            .collect();
        let corner = path[9];
        path.extend((1..=10).map(|i| corner + Vector3::new(0.01 * i as f64, 0.0, 0.0)));
        let d = approach(&path, 0.05);
        assert!((d - Vector3::x()).norm() < 1e-12, "{d}");
    }
}
