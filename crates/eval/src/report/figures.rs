//! The report's figures: the shoulder-yaw example (paper Fig. 5), the end-effector path and its
//! error (Fig. 6), error against maximum speed (Fig. 4), and one pre-grasp clearance trace.
//!
//! Colours and dashes follow the paper: desired blue solid, baseline red dashed, FIN-DWH green
//! dash-dotted, FIN-DWH command magenta dotted. Every legend sits in a column beside its panel.
//! The panels of one figure that share a time axis share its range: the whole achieved motion,
//! settling included, during which the desired trajectory holds its final point (the inner
//! controller holds the last command), so errors are drawn to the end as well.

use super::format::summed_over;
use super::plot::{line_panel, padded_range, path3_panel, png, Axes, Line, Line3, Stroke};
use crate::experiments::examples::{ExampleData, PregraspTrace};
use crate::results::SpeedRow;
use crate::EvalError;
use plotters::prelude::*;
use std::path::Path;

const DESIRED: (RGBColor, Stroke) = (BLUE, Stroke::Solid);
const BASELINE: (RGBColor, Stroke) = (RED, Stroke::Dashed);
const FIN_DWH: (RGBColor, Stroke) = (RGBColor(0, 150, 0), Stroke::LongDashed);
const COMMAND: (RGBColor, Stroke) = (MAGENTA, Stroke::Dotted);
/// The ILC oracle in the speed sweep: grey, dotted (a bound, not a method).
const ILC: (RGBColor, Stroke) = (RGBColor(110, 110, 110), Stroke::Dotted);

/// Pixel sizes of the figures.
pub(crate) const JOINT_SIZE: (u32, u32) = (1600, 900);
pub(crate) const EEF_SIZE: (u32, u32) = (1100, 1200);
pub(crate) const SPEED_SIZE: (u32, u32) = (1600, 560);
pub(crate) const PREGRASP_SIZE: (u32, u32) = (1600, 520);

fn line(label: &str, (color, dash): (RGBColor, Stroke), points: Vec<(f64, f64)>) -> Line {
    Line {
        label: label.to_string(),
        color,
        dash,
        points,
        bars: Vec::new(),
        marks: Vec::new(),
    }
}

/// Samples of a series against time, `dt` apart (s).
fn timed(dt: f64, ys: impl IntoIterator<Item = f64>) -> Vec<(f64, f64)> {
    ys.into_iter()
        .enumerate()
        .map(|(i, y)| (i as f64 * dt, y))
        .collect()
}

/// Desired minus achieved over the whole achieved series, the desired holding its last sample
/// after it ends.
fn error(desired: &[f64], achieved: &[f64]) -> Vec<f64> {
    let last = desired.last().copied().unwrap_or(0.0);
    achieved
        .iter()
        .enumerate()
        .map(|(i, a)| desired.get(i).copied().unwrap_or(last) - a)
        .collect()
}

/// Time of the last sample of the longest series (s).
fn t_end(dt: f64, lens: impl IntoIterator<Item = usize>) -> f64 {
    dt * lens.into_iter().max().unwrap_or(1).saturating_sub(1).max(1) as f64
}

/// Shoulder-yaw position, velocity and their errors against time, 2 × 2 panels over one time
/// range.
pub(crate) fn joint_example(path: &Path, ex: &ExampleData) -> Result<(), EvalError> {
    let j = &ex.joint;
    let dt = ex.dt;
    let all = [
        &j.pos_desired,
        &j.pos_baseline,
        &j.pos_fin_dwh,
        &j.pos_command,
        &j.vel_desired,
        &j.vel_baseline,
        &j.vel_fin_dwh,
        &j.vel_command,
    ];
    let time = 0.0..t_end(dt, all.iter().map(|v| v.len()));
    png(path, JOINT_SIZE, |root| {
        let panels = root.split_evenly((2, 2));
        let name = &ex.joint_name;
        let series = |desired: &[f64], base: &[f64], ours: &[f64], cmd: &[f64]| {
            vec![
                line("desired", DESIRED, timed(dt, desired.iter().copied())),
                line("baseline", BASELINE, timed(dt, base.iter().copied())),
                line("FIN-DWH", FIN_DWH, timed(dt, ours.iter().copied())),
                line("FIN-DWH command", COMMAND, timed(dt, cmd.iter().copied())),
            ]
        };
        let errors = |desired: &[f64], base: &[f64], ours: &[f64]| {
            vec![
                line("baseline", BASELINE, timed(dt, error(desired, base))),
                line("FIN-DWH", FIN_DWH, timed(dt, error(desired, ours))),
            ]
        };
        let captions = [
            format!("{name}: position"),
            format!("{name}: position error"),
            format!("{name}: velocity"),
            format!("{name}: velocity error"),
        ];
        let axes = |k: usize, y: &'static str| Axes {
            caption: &captions[k],
            x: "time (s)",
            y,
            x_range: Some(time.clone()),
            ..Axes::default()
        };
        line_panel(
            &panels[0],
            &axes(0, "position (rad)"),
            &series(
                &j.pos_desired,
                &j.pos_baseline,
                &j.pos_fin_dwh,
                &j.pos_command,
            ),
        )?;
        line_panel(
            &panels[1],
            &axes(1, "desired - achieved (rad)"),
            &errors(&j.pos_desired, &j.pos_baseline, &j.pos_fin_dwh),
        )?;
        line_panel(
            &panels[2],
            &axes(2, "velocity (rad/s)"),
            &series(
                &j.vel_desired,
                &j.vel_baseline,
                &j.vel_fin_dwh,
                &j.vel_command,
            ),
        )?;
        line_panel(
            &panels[3],
            &axes(3, "desired - achieved (rad/s)"),
            &errors(&j.vel_desired, &j.vel_baseline, &j.vel_fin_dwh),
        )
    })
}

/// End-effector path in 3-D with titled axes (top) and its position error against time over the
/// whole achieved motion (bottom).
pub(crate) fn eef_example(path: &Path, ex: &ExampleData) -> Result<(), EvalError> {
    let e = &ex.eef;
    let as3 = |p: &[[f64; 3]]| p.iter().map(|q| (q[0], q[1], q[2])).collect::<Vec<_>>();
    let dist_cm = |a: &[[f64; 3]]| -> Vec<f64> {
        let last = e.desired_m.last().copied().unwrap_or([0.0; 3]);
        a.iter()
            .enumerate()
            .map(|(i, a)| {
                let d = e.desired_m.get(i).copied().unwrap_or(last);
                100.0
                    * ((d[0] - a[0]).powi(2) + (d[1] - a[1]).powi(2) + (d[2] - a[2]).powi(2)).sqrt()
            })
            .collect()
    };
    let lens = [e.desired_m.len(), e.baseline_m.len(), e.fin_dwh_m.len()];
    let time = 0.0..t_end(ex.dt, lens);
    png(path, EEF_SIZE, |root| {
        let (top, bottom) = root.split_vertically(750);
        let path3 = |label: &str, (color, dash): (RGBColor, Stroke), p: &[[f64; 3]]| Line3 {
            label: label.into(),
            color,
            dash,
            points: as3(p),
        };
        let paths = [
            path3("desired", DESIRED, &e.desired_m),
            path3("baseline", BASELINE, &e.baseline_m),
            path3("FIN-DWH", FIN_DWH, &e.fin_dwh_m),
        ];
        path3_panel(
            &top,
            "end-effector path (robot base frame, z up)",
            ["x (m)", "y (m)", "z (m)"],
            &paths,
        )?;
        line_panel(
            &bottom,
            &Axes {
                caption: "end-effector position error",
                x: "time (s)",
                y: "error (cm)",
                x_range: Some(time),
                ..Axes::default()
            },
            &[
                line("baseline", BASELINE, timed(ex.dt, dist_cm(&e.baseline_m))),
                line("FIN-DWH", FIN_DWH, timed(ex.dt, dist_cm(&e.fin_dwh_m))),
            ],
        )
    })
}

/// Horizontal offset of the two methods in the speed figure, as a fraction of the smallest gap
/// between speeds, so their 95 % CI bars do not overlap.
const SPEED_OFFSET: f64 = 0.06;

/// Mean joint position and velocity error against maximum joint speed, with 95 % CI bars; the
/// baseline is drawn slightly left of each speed, FIN-DWH slightly right and the ILC oracle (when
/// present) at the speed itself.
pub(crate) fn speed_sweep(path: &Path, rows: &[SpeedRow], joints: usize) -> Result<(), EvalError> {
    let mut speeds: Vec<f64> = rows.iter().map(|r| r.speed).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    let gap = speeds
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    let offset = SPEED_OFFSET * if gap.is_finite() { gap } else { 0.2 };
    let curve = |method: &str, label: &str, look: (RGBColor, Stroke), shift: f64, vel: bool| {
        let pick = |r: &SpeedRow| if vel { r.vel } else { r.pos };
        let rows: Vec<&SpeedRow> = rows.iter().filter(|r| r.method == method).collect();
        let x = |r: &SpeedRow| r.speed + shift * offset;
        Line {
            label: label.to_string(),
            color: look.0,
            dash: look.1,
            points: rows.iter().map(|r| (x(r), pick(r).mean)).collect(),
            bars: rows
                .iter()
                .map(|r| {
                    (
                        x(r),
                        pick(r).mean - pick(r).ci95,
                        pick(r).mean + pick(r).ci95,
                    )
                })
                .collect(),
            marks: Vec::new(),
        }
    };
    let x_title =
        format!("maximum joint speed (rad/s; methods offset by ±{offset:.3} for legibility)");
    let y_pos = format!("error per point, {} (rad)", summed_over(joints));
    let y_vel = format!("error per point, {} (rad/s)", summed_over(joints));
    png(path, SPEED_SIZE, |root| {
        let (left, right) = root.split_horizontally(SPEED_SIZE.0 / 2);
        for (area, caption, y, vel) in [
            (
                &left,
                "a) position error vs max speed (mean, bars: 95% CI)",
                &y_pos,
                false,
            ),
            (
                &right,
                "b) velocity error vs max speed (mean, bars: 95% CI)",
                &y_vel,
                true,
            ),
        ] {
            line_panel(
                area,
                &Axes {
                    caption,
                    x: &x_title,
                    y,
                    ..Axes::default()
                },
                &[
                    curve("baseline", "baseline", BASELINE, -1.0, vel),
                    curve("fin_dwh", "FIN-DWH", FIN_DWH, 1.0, vel),
                    curve("ilc", "ILC (oracle)", ILC, 0.0, vel),
                ]
                .into_iter()
                .filter(|l| !l.points.is_empty())
                .collect::<Vec<_>>(),
            )?;
        }
        Ok(())
    })
}

/// Clearance below which the pre-grasp figure's left panel starts: the final approach (m).
const APPROACH_ZOOM_M: f64 = 0.15;
/// Clearance below which its right panel starts: the closest approach (m).
const CONTACT_ZOOM_M: f64 = 0.03;

/// First time a clearance trace comes below `d` (m), over all traces.
fn first_below(all: &[&Vec<(f64, f64)>], d: f64) -> f64 {
    let t = all
        .iter()
        .filter_map(|v| v.iter().find(|p| p.1 < d).map(|p| p.0))
        .fold(f64::INFINITY, f64::min);
    if t.is_finite() {
        t
    } else {
        0.0
    }
}

/// Sphere–box distance against time for one pre-grasp placement (cm), the contact region
/// (below 0) shaded and each path's closest approach marked and named in the legend: the final
/// approach (left) and, zoomed in, the closest approach (right).
pub(crate) fn pregrasp(path: &Path, trace: &PregraspTrace) -> Result<(), EvalError> {
    let all = [&trace.desired_m, &trace.baseline_m, &trace.fin_dwh_m];
    let t_end = all
        .iter()
        .filter_map(|v| v.last().map(|p| p.0))
        .fold(0.0, f64::max);
    let closest = |v: &[(f64, f64)]| {
        v.iter()
            .copied()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(t, d)| (t, 100.0 * d))
    };
    let lines = |from: f64| -> Vec<Line> {
        [
            ("desired", DESIRED, &trace.desired_m),
            ("baseline", BASELINE, &trace.baseline_m),
            ("FIN-DWH", FIN_DWH, &trace.fin_dwh_m),
        ]
        .into_iter()
        .map(|(name, look, v)| {
            let min = closest(v);
            let label = min.map_or(name.to_string(), |(_, d)| format!("{name} (min {d:.2} cm)"));
            let mut l = line(
                &label,
                look,
                v.iter()
                    .filter(|p| p.0 >= from)
                    .map(|&(t, d)| (t, 100.0 * d))
                    .collect(),
            );
            l.marks = min.into_iter().collect();
            l
        })
        .collect()
    };
    let (t_approach, t_contact) = (
        first_below(&all, APPROACH_ZOOM_M),
        first_below(&all, CONTACT_ZOOM_M),
    );
    let lowest = all
        .iter()
        .filter_map(|v| closest(v))
        .map(|p| p.1)
        .fold(0.0, f64::min);
    let zoom_y = padded_range([lowest.min(-0.5), 100.0 * CONTACT_ZOOM_M].into_iter());
    png(path, PREGRASP_SIZE, |root| {
        let (left, right) = root.split_horizontally(PREGRASP_SIZE.0 / 2);
        line_panel(
            &left,
            &Axes {
                caption: "pre-grasp: sphere to box distance, final approach",
                x: "time (s)",
                y: "signed distance (cm)",
                x_range: Some(padded_range([t_approach, t_end].into_iter())),
                contact: true,
                ..Axes::default()
            },
            &lines(t_approach),
        )?;
        line_panel(
            &right,
            &Axes {
                caption: "closest approach (zoomed)",
                x: "time (s)",
                y: "signed distance (cm)",
                x_range: Some(padded_range([t_contact, t_end].into_iter())),
                y_range: Some(zoom_y),
                contact: true,
            },
            &lines(t_contact),
        )
    })
}
