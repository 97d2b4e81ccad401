//! CSV logs: the sample table of [`Dataset::export_csv`](crate::Dataset::export_csv)
//! (`samples.csv`), so an exported dataset imports back, and any logger can write it.
//!
//! # Layout
//! Comma-separated, no quoting, one header line, one row per sample:
//!
//! | column | content |
//! |---|---|
//! | `record` | recording id (any text); the rows of one recording are consecutive |
//! | `time` | time (s), increasing within a recording; any time base, any rate |
//! | `desired_pos_<joint>` | θd (rad); empty past the desired end |
//! | `command_pos_<joint>` | what was sent (rad); empty past the desired end |
//! | `achieved_pos_<joint>` | θa (rad), on every row |
//! | `{desired,command,achieved}_{vel,acc}_<joint>` | optional: rad/s, rad/s² |
//!
//! for every joint of the arm (other columns, `sample` for one, are ignored). Rows on the
//! arm's grid (`time = t0 + k dt`) are taken as they are; other times are resampled onto the
//! grid from each recording's first row by linear interpolation. Missing velocities and
//! accelerations are cubic-spline derivatives ([`traj::spline_derivative_columns`]) of the
//! positions and velocities. The extra time is the settle rule applied to the achieved rows.

use std::path::Path;

use nalgebra::DMatrix;
use traj::{spline_derivative_columns, Trajectory};

use super::settle::unfinished;
use super::{Arm, ImportError, ImportOptions, ImportReport, Skipped, Source};
use crate::recording::Recording;
use crate::settle::Settle;

const PARTS: [&str; 3] = ["desired", "command", "achieved"];
const CHANNELS: [&str; 3] = ["pos", "vel", "acc"];

/// Whether `path` names a CSV file (by its extension).
pub fn is_csv(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
}

/// Where each wanted column is: `[part][channel][joint]`, `None` if absent.
type Columns = [[Vec<Option<usize>>; 3]; 3];

struct Table {
    record: usize,
    time: usize,
    cols: Columns,
}

fn header(path: &Path, line: &str, joints: &[String]) -> Result<Table, ImportError> {
    let names: Vec<&str> = line.trim_end_matches('\r').split(',').collect();
    let find = |n: &str| names.iter().position(|c| c.trim() == n);
    let err = |field: String, detail: &str| ImportError::Csv {
        path: path.to_path_buf(),
        line: 1,
        field,
        detail: detail.into(),
    };
    let record = find("record").ok_or_else(|| err("record".into(), "column missing"))?;
    let time = find("time").ok_or_else(|| err("time".into(), "column missing"))?;
    let cols: Columns = std::array::from_fn(|p| {
        std::array::from_fn(|c| {
            joints
                .iter()
                .map(|j| find(&format!("{}_{}_{j}", PARTS[p], CHANNELS[c])))
                .collect()
        })
    });
    for (p, part) in PARTS.iter().enumerate() {
        for (c, ch) in CHANNELS.iter().enumerate() {
            let have = cols[p][c].iter().filter(|x| x.is_some()).count();
            if (c == 0 && have < joints.len()) || (have > 0 && have < joints.len()) {
                let j = cols[p][c].iter().position(Option::is_none).unwrap_or(0);
                return Err(err(format!("{part}_{ch}_{}", joints[j]), "column missing"));
            }
        }
    }
    Ok(Table { record, time, cols })
}

/// One recording's rows: times (s) and per part/channel the row-major values.
#[derive(Default)]
struct Rows {
    id: String,
    first_line: usize,
    time: Vec<f64>,
    /// `[part][channel]`: values, row-major (N per row).
    values: [[Vec<f64>; 3]; 3],
    /// Rows with desired (and command) values.
    desired_rows: usize,
}

/// Import a CSV sample table (see the module docs).
pub(crate) fn import(
    path: &Path,
    arm: &Arm,
    options: &ImportOptions,
) -> Result<(Vec<Recording>, ImportReport), ImportError> {
    let text = std::fs::read_to_string(path).map_err(|source| crate::RecordError::Io {
        action: "read",
        path: path.to_path_buf(),
        source,
    })?;
    let mut lines = text.lines().enumerate();
    let Some((_, first)) = lines.next() else {
        return Err(csv_err(path, 1, "header", "the file is empty".into()));
    };
    let table = header(path, first, &arm.joints)?;
    let mut groups: Vec<Rows> = Vec::new();
    for (i, line) in lines {
        let line_no = i + 1;
        let line = line.trim_end_matches('\r');
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').collect();
        let cell = |c: usize| cells.get(c).map_or("", |s| s.trim());
        let id = cell(table.record);
        if groups.last().is_none_or(|g| g.id != id) {
            if groups.iter().any(|g| g.id == id) {
                let detail = format!("recording {id:?} continues after another one");
                return Err(csv_err(path, line_no, "record", detail));
            }
            groups.push(Rows {
                id: id.to_string(),
                first_line: line_no,
                ..Rows::default()
            });
        }
        let g = groups.last_mut().expect("pushed");
        let t = number(path, line_no, "time", cell(table.time))?;
        if let Some(&last) = g.time.last() {
            if t <= last {
                let detail = format!("{t} s is not after the previous row's {last} s");
                return Err(csv_err(path, line_no, "time", detail));
            }
        }
        g.time.push(t);
        let row = g.time.len() - 1;
        let starts = |p: usize| table.cols[p][0][0].is_some_and(|c| !cell(c).is_empty());
        let desired = starts(0);
        let field = |p: usize| format!("{}_pos_{}", PARTS[p], arm.joints[0]);
        if desired != starts(1) {
            let detail = "desired and command must end on the same row".into();
            return Err(csv_err(path, line_no, &field(1), detail));
        }
        if desired && row != g.desired_rows {
            let detail = "a value after the desired end (an empty row above)".into();
            return Err(csv_err(path, line_no, &field(0), detail));
        }
        for (p, part) in PARTS.iter().enumerate() {
            if p < 2 && !desired {
                continue;
            }
            for (c, channel) in CHANNELS.iter().enumerate() {
                for (j, col) in table.cols[p][c].iter().enumerate() {
                    let Some(col) = *col else { continue };
                    let field = format!("{part}_{channel}_{}", arm.joints[j]);
                    let v = number(path, line_no, &field, cell(col))?;
                    g.values[p][c].push(v);
                }
            }
        }
        if desired {
            g.desired_rows += 1;
        }
    }
    let mut records = Vec::new();
    let mut skipped = Vec::new();
    for (index, g) in groups.into_iter().enumerate() {
        match recording(&g, arm, options) {
            Ok(r) => records.push(r),
            Err(reason) => skipped.push(Skipped {
                index,
                time_ns: (g.time[0] * 1e9).round() as i64,
                reason: format!("recording {:?} (line {}): {reason}", g.id, g.first_line),
            }),
        }
    }
    let report = ImportReport {
        source: Source::Csv,
        skipped,
        duplicates: 0,
    };
    Ok((records, report))
}

fn csv_err(path: &Path, line: usize, field: &str, detail: String) -> ImportError {
    ImportError::Csv {
        path: path.to_path_buf(),
        line,
        field: field.into(),
        detail,
    }
}

fn number(path: &Path, line: usize, field: &str, cell: &str) -> Result<f64, ImportError> {
    match cell.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(csv_err(path, line, field, format!("is {v}"))),
        Err(_) if cell.is_empty() => Err(csv_err(path, line, field, "is empty".into())),
        Err(_) => Err(csv_err(
            path,
            line,
            field,
            format!("{cell:?} is not a number"),
        )),
    }
}

/// One recording on the arm's grid, or why not.
fn recording(g: &Rows, arm: &Arm, options: &ImportOptions) -> Result<Recording, String> {
    let (n, dt) = (arm.joints.len(), arm.dt());
    if g.desired_rows < 2 {
        return Err(format!(
            "{} desired rows, at least 2 needed",
            g.desired_rows
        ));
    }
    let t0 = g.time[0];
    let span = |rows: usize| g.time[rows - 1] - t0;
    let len_d = (span(g.desired_rows) / dt - 1e-6).ceil() as usize + 1;
    let len_a = (span(g.time.len()) / dt + 1e-6).floor() as usize + 1;
    if len_a < len_d {
        return Err(format!(
            "the achieved rows end before the desired ones ({len_a} < {len_d} grid samples)"
        ));
    }
    let part = |p: usize, rows: usize, len: usize| -> Result<Trajectory, String> {
        let grid = |c: usize| -> Option<DMatrix<f64>> {
            let v = &g.values[p][c];
            (!v.is_empty()).then(|| resample(&g.time[..rows], v, n, t0, dt, len))
        };
        let pos = grid(0).expect("positions are required");
        let vel = match grid(1) {
            Some(v) => v,
            None => spline_derivative_columns(dt, &pos).map_err(|e| e.to_string())?,
        };
        let acc = match grid(2) {
            Some(a) => a,
            None => spline_derivative_columns(dt, &vel).map_err(|e| e.to_string())?,
        };
        Ok(Trajectory {
            dt,
            joints: arm.joints.clone(),
            pos,
            vel,
            acc,
        })
    };
    let desired = part(0, g.desired_rows, len_d)?;
    let command = part(1, g.desired_rows, len_d)?;
    let achieved = part(2, g.time.len(), len_a)?;
    let target: Vec<f64> = desired.pos.row(len_d - 1).iter().copied().collect();
    let mut tracker = Settle::new(&options.settle, dt);
    let mut extra = None;
    let mut row = vec![0.0; n];
    for r in len_d - 1..len_a {
        row.iter_mut()
            .enumerate()
            .for_each(|(j, v)| *v = achieved.pos[(r, j)]);
        extra = tracker.push(&row, &target).extra_s();
        if extra.is_some() {
            break;
        }
    }
    let speed = desired.vel.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Ok(Recording {
        desired,
        command,
        achieved,
        payload_kg: options.payload_kg,
        speed,
        extra_s: extra.unwrap_or_else(|| unfinished(&tracker)),
    })
}

/// `len` grid samples `t0 + k dt` of row-major `values` (N per row) at `time`, linear
/// between rows, held past the last row. Rows within 10⁻⁶ dt of the grid come out exactly.
fn resample(time: &[f64], values: &[f64], n: usize, t0: f64, dt: f64, len: usize) -> DMatrix<f64> {
    let tol = 1e-6 * dt;
    let mut out = DMatrix::zeros(len, n);
    let mut i = 0;
    for k in 0..len {
        let t = k as f64 * dt;
        let at = |i: usize| time[i] - t0;
        while i + 1 < time.len() && at(i + 1) <= t + tol {
            i += 1;
        }
        let exact = (at(i) - t).abs() <= tol || i + 1 == time.len();
        let w = if exact {
            0.0
        } else {
            (t - at(i)) / (at(i + 1) - at(i))
        };
        for j in 0..n {
            let a = values[i * n + j];
            out[(k, j)] = if exact {
                a
            } else {
                (1.0 - w) * a + w * values[(i + 1) * n + j]
            };
        }
    }
    out
}

/// Columns of a CSV header: the joints found (suffixes of `achieved_pos_*`) and row count.
pub(crate) fn summary(path: &Path) -> Result<(Vec<String>, u64, Option<f64>), ImportError> {
    let text = std::fs::read_to_string(path).map_err(|source| crate::RecordError::Io {
        action: "read",
        path: path.to_path_buf(),
        source,
    })?;
    let mut lines = text.lines();
    let head = lines.next().unwrap_or_default();
    let joints = head
        .split(',')
        .filter_map(|c| c.trim().strip_prefix("achieved_pos_"))
        .map(str::to_string)
        .collect();
    let rows: Vec<&str> = lines.filter(|l| !l.trim().is_empty()).collect();
    let time_col = head.split(',').position(|c| c.trim() == "time");
    let times: Vec<f64> = time_col.map_or(Vec::new(), |c| {
        rows.iter()
            .filter_map(|r| r.split(',').nth(c)?.trim().parse().ok())
            .collect()
    });
    let steps: Vec<f64> = times
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .collect();
    let rate = (!steps.is_empty()).then(|| steps.len() as f64 / steps.iter().sum::<f64>());
    Ok((joints, rows.len() as u64, rate))
}
