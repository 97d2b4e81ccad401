//! The trajectory CSV format, shared by every command that reads or writes trajectories
//! (`feedforward`, `simulate`, `plan`).
//!
//! A header `t,<joint>_pos...,<joint>_vel...,<joint>_acc...` (N joints each, in column order),
//! then one row per sample: time (s), positions (rad), velocities (rad/s), accelerations
//! (rad/s²). Samples are equally spaced; the first time is kept as the trajectory's time base
//! and written back unchanged. Blank lines are allowed only at the end of the file.
//!
//! Written by hand: the format is a flat table of numbers, and what a robot engineer needs
//! from a reader here is an error naming the line, the column and the value, which this does
//! in fewer lines than adapting a general CSV crate.

use crate::trajectory::Trajectory;
use nalgebra::DMatrix;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A trajectory read from CSV with its time base.
#[derive(Clone, Debug, PartialEq)]
pub struct Timed {
    /// The samples.
    pub traj: Trajectory,
    /// Time of the first sample (s).
    pub t0: f64,
}

/// A CSV file that cannot be read as a trajectory.
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A line does not fit the format.
    #[error("{}, line {line}: {what}", path.display())]
    Line {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong, naming the column and the value.
        what: String,
    },
}

fn line_err(path: &Path, line: usize, what: impl Into<String>) -> CsvError {
    CsvError::Line {
        path: path.to_path_buf(),
        line,
        what: what.into(),
    }
}

/// Reads the file at `path`.
pub fn read(path: &Path) -> Result<Timed, CsvError> {
    let text = std::fs::read_to_string(path).map_err(|source| CsvError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&text, path)
}

/// Parses CSV `text`; `path` names it in errors.
pub fn parse(text: &str, path: &Path) -> Result<Timed, CsvError> {
    let lines: Vec<&str> = text.lines().collect();
    let used = lines
        .iter()
        .rposition(|l| !l.trim().is_empty())
        .map_or(0, |i| i + 1);
    let header = lines.first().copied().unwrap_or("");
    if used == 0 {
        return Err(line_err(path, 1, "empty file"));
    }
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    if cols.len() < 4 || !(cols.len() - 1).is_multiple_of(3) || cols[0] != "t" {
        return Err(line_err(
            path,
            1,
            "header must be t,<joint>_pos...,<joint>_vel...,<joint>_acc...",
        ));
    }
    let n = (cols.len() - 1) / 3;
    let mut joints = Vec::with_capacity(n);
    for j in 0..n {
        let name = cols[1 + j].strip_suffix("_pos").ok_or_else(|| {
            line_err(
                path,
                1,
                format!("column `{}` must end in _pos", cols[1 + j]),
            )
        })?;
        for (k, suffix) in [(1, "_vel"), (2, "_acc")] {
            if cols[1 + k * n + j] != format!("{name}{suffix}") {
                return Err(line_err(
                    path,
                    1,
                    format!("column {} must be {name}{suffix}", 2 + k * n + j),
                ));
            }
        }
        if joints.contains(&name.to_string()) {
            return Err(line_err(path, 1, format!("joint `{name}` appears twice")));
        }
        joints.push(name.to_string());
    }
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(used);
    for (i, l) in lines.iter().enumerate().take(used).skip(1) {
        if l.trim().is_empty() {
            return Err(line_err(path, i + 1, "blank line inside the data"));
        }
        let vals = l
            .split(',')
            .enumerate()
            .map(|(c, v)| {
                v.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        let col = cols.get(c).copied().unwrap_or("(beyond the header)");
                        let what = format!("column `{col}`: `{}` is not a finite number", v.trim());
                        line_err(path, i + 1, what)
                    })
            })
            .collect::<Result<Vec<f64>, _>>()?;
        if vals.len() != cols.len() {
            return Err(line_err(
                path,
                i + 1,
                format!("{} values, header has {}", vals.len(), cols.len()),
            ));
        }
        rows.push(vals);
    }
    if rows.len() < 2 {
        return Err(line_err(path, 2, "need at least 2 samples"));
    }
    let dt = rows[1][0] - rows[0][0];
    if !(dt.is_finite() && dt > 0.0) {
        return Err(line_err(
            path,
            3,
            format!("time step {dt} s must be positive"),
        ));
    }
    if let Some(k) =
        (1..rows.len()).find(|&k| ((rows[k][0] - rows[k - 1][0]) - dt).abs() > 1e-6 * dt.max(1.0))
    {
        return Err(line_err(
            path,
            k + 2,
            format!(
                "column `t`: time step {} s differs from the first one ({dt} s)",
                rows[k][0] - rows[k - 1][0]
            ),
        ));
    }
    let m = |k: usize| DMatrix::from_fn(rows.len(), n, |r, j| rows[r][1 + k * n + j]);
    Ok(Timed {
        t0: rows[0][0],
        traj: Trajectory {
            dt,
            joints,
            pos: m(0),
            vel: m(1),
            acc: m(2),
        },
    })
}

/// Writes `tr` in the format above, its first sample at time `t0` (s).
pub fn write(w: &mut dyn Write, tr: &Trajectory, t0: f64) -> std::io::Result<()> {
    write!(w, "t")?;
    for suffix in ["_pos", "_vel", "_acc"] {
        for j in &tr.joints {
            write!(w, ",{j}{suffix}")?;
        }
    }
    writeln!(w)?;
    for t in 0..tr.len() {
        write!(w, "{}", t0 + t as f64 * tr.dt)?;
        for m in [&tr.pos, &tr.vel, &tr.acc] {
            for j in 0..tr.dof() {
                write!(w, ",{}", m[(t, j)])?;
            }
        }
        writeln!(w)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_str(text: &str) -> Result<Timed, CsvError> {
        parse(text, Path::new("d.csv"))
    }

    #[test]
    fn round_trip_keeps_values_and_the_time_base() {
        let text = "t,a_pos,b_pos,a_vel,b_vel,a_acc,b_acc\n\
                    1000,0.1,0.2,1,2,10,20\n1000.05,0.3,0.4,3,4,30,40\n1000.1,0.5,0.6,5,6,50,60\n\n";
        let r = read_str(text).unwrap();
        assert_eq!(r.t0, 1000.0);
        assert!((r.traj.dt - 0.05).abs() < 1e-9);
        assert_eq!(r.traj.joints, ["a", "b"]);
        assert_eq!(r.traj.vel[(2, 1)], 6.0);
        let mut out = Vec::new();
        write(&mut out, &r.traj, r.t0).unwrap();
        let back = read_str(std::str::from_utf8(&out).unwrap()).unwrap();
        assert_eq!(back.t0, 1000.0);
        assert_eq!(back.traj.pos, r.traj.pos);
    }

    #[test]
    fn bad_cells_blank_rows_and_headers_are_named() {
        let h = "t,a_pos,a_vel,a_acc\n";
        let err = read_str(&format!("{h}0,0,0,0\n0.05,x,0,0\n")).unwrap_err();
        assert!(
            err.to_string().contains("line 3: column `a_pos`: `x`"),
            "{err}"
        );
        let err = read_str(&format!("{h}\n0,0,0,0\n0.05,0,0,0\n")).unwrap_err();
        assert!(err.to_string().contains("line 2: blank line"), "{err}");
        let err = read_str("t,a_pos,a_vel,b_acc\n0,0,0,0\n").unwrap_err();
        assert!(err.to_string().contains("must be a_acc"), "{err}");
        let err = read_str(&format!("{h}0,0,0,0\n0.05,0,0,0\n0.2,0,0,0\n")).unwrap_err();
        assert!(err.to_string().contains("line 4: column `t`"), "{err}");
        let err = read_str(&format!("{h}0,0,0,0\n0,0,0,0\n")).unwrap_err();
        assert!(err.to_string().contains("must be positive"), "{err}");
    }
}
