//! CSV import: the export's sample table comes back as the same dataset, other rates are
//! resampled, and malformed files are errors naming the line and the column.

mod ros_common;

use std::fmt::Write as _;
use std::path::Path;

use record::import::{self, ImportError, ImportOptions};
use ros_common::synth::{self, Motion};

fn arm() -> record::import::Arm {
    synth::arm()
}

/// A dataset from a synthetic log, exported to CSV and imported again, is unchanged.
#[test]
fn the_exported_sample_table_imports_to_the_same_dataset() {
    let dir = tempfile::tempdir().unwrap();
    let ms = Motion::chain(vec![Motion::new(1.0, 1.0), Motion::new(1.5, -0.6)]);
    let log = synth::log(&ms, 1.0, 10_000_000, 3_000_000, true);
    let bag = dir.path().join("a.bag");
    record::ros::write_bag1(&bag, &log.messages).unwrap();
    let options = ImportOptions {
        payload_kg: 1.25,
        ..ImportOptions::default()
    };
    let (data, _) = import::import(&bag, &arm(), &options).unwrap();
    data.export_csv(&dir.path().join("csv")).unwrap();
    let (back, report) =
        import::import(&dir.path().join("csv/samples.csv"), &arm(), &options).unwrap();
    assert!(report.skipped.is_empty());
    assert_eq!(back, data);
}

/// θd(t) = sin(t), θa(t) = sin(t − 0.02) written at 100 Hz from t = 3.001 s without
/// velocities: on the 20 Hz grid, positions within h²/8 · max|θ''| = 1.25e-5 (h = 10 ms) of
/// the closed form; velocities (spline derivatives) within 1e-3 rad/s inside the recording.
#[test]
fn other_rates_are_resampled_and_missing_derivatives_differentiated() {
    let dir = tempfile::tempdir().unwrap();
    let joints = synth::joints();
    let mut text = String::from("record,time");
    for p in ["desired", "command", "achieved"] {
        for j in &joints {
            write!(text, ",{p}_pos_{j}").unwrap();
        }
    }
    text.push_str(",achieved_pos_other\n");
    let t0 = 3.001;
    for k in 0..=300 {
        let t = k as f64 * 0.01;
        write!(text, "7,{}", t0 + t).unwrap();
        for p in 0..3 {
            for j in 0..3 {
                let lag = if p == 2 { 0.02 } else { 0.0 };
                if p < 2 && k > 250 {
                    text.push(',');
                } else {
                    write!(text, ",{}", (t - lag + j as f64).sin()).unwrap();
                }
            }
        }
        text.push_str(",9\n");
    }
    let path = dir.path().join("log.csv");
    std::fs::write(&path, text).unwrap();
    let (data, _) = import::import(&path, &arm(), &ImportOptions::default()).unwrap();
    let r = &data.records[0];
    assert_eq!((r.desired.len(), r.achieved.len()), (51, 61));
    for k in 0..61 {
        let t = k as f64 * 0.05;
        for j in 0..3 {
            let want = (t - 0.02 + j as f64).sin();
            assert!(
                (r.achieved.pos[(k, j)] - want).abs() <= 1.25e-5 + 1e-12,
                "k={k}"
            );
            if k < 51 {
                assert!((r.desired.pos[(k, j)] - (t + j as f64).sin()).abs() <= 1.25e-5 + 1e-12);
            }
            if (2..59).contains(&k) {
                let e = (r.achieved.vel[(k, j)] - (t - 0.02 + j as f64).cos()).abs();
                assert!(e < 1e-3, "vel k={k} j={j}: {e}");
            }
        }
    }
    // `list` sees the CSV's joints (by the achieved columns) and its rate.
    let listed = import::list(&path).unwrap();
    assert_eq!(listed[0].joints.len(), 4);
    assert_eq!(listed[0].info.count, 301);
    assert!((listed[0].info.rate_hz.unwrap() - 100.0).abs() < 1e-6);
}

fn csv_error(dir: &Path, text: &str) -> (usize, String, String) {
    let path = dir.join("bad.csv");
    std::fs::write(&path, text).unwrap();
    match import::import(&path, &arm(), &ImportOptions::default()).unwrap_err() {
        ImportError::Csv {
            line,
            field,
            detail,
            path: p,
        } => {
            assert_eq!(p, path);
            (line, field, detail)
        }
        e => panic!("{e}"),
    }
}

fn good_header() -> String {
    let mut h = String::from("record,time");
    for p in ["desired", "command", "achieved"] {
        for j in synth::joints() {
            write!(h, ",{p}_pos_{j}").unwrap();
        }
    }
    h
}

#[test]
fn malformed_files_name_the_line_and_the_column() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let h = good_header();
    let row = |id: &str, t: f64, v: &str| format!("{id},{t}{}\n", format!(",{v}").repeat(9));

    let missing = h.replace(",achieved_pos_arm_joint_2", "");
    let (line, field, _) = csv_error(d, &format!("{missing}\n"));
    assert_eq!((line, field.as_str()), (1, "achieved_pos_arm_joint_2"));

    let text = format!("{h}\n{}{}", row("a", 0.0, "0.1"), row("a", 0.05, "x"));
    let (line, field, detail) = csv_error(d, &text);
    assert_eq!((line, field.as_str()), (3, "desired_pos_arm_joint_1"));
    assert!(detail.contains("not a number"), "{detail}");

    let text = format!("{h}\n{}{}", row("a", 0.0, "0.1"), row("a", 0.05, "NaN"));
    let (line, _, detail) = csv_error(d, &text);
    assert_eq!((line, detail.as_str()), (3, "is NaN"));

    let text = format!("{h}\n{}{}", row("a", 0.1, "0.1"), row("a", 0.1, "0.2"));
    let (line, field, _) = csv_error(d, &text);
    assert_eq!((line, field.as_str()), (3, "time"));

    let text = format!(
        "{h}\n{}{}{}",
        row("a", 0.0, "0.1"),
        row("b", 0.0, "0.1"),
        row("a", 0.05, "0.1")
    );
    let (line, field, _) = csv_error(d, &text);
    assert_eq!((line, field.as_str()), (4, "record"));

    let empty_desired = format!("a,0.05{}{}\n", ",".repeat(6), ",0.1".repeat(3));
    let text = format!(
        "{h}\n{}{empty_desired}{}",
        row("a", 0.0, "0.1"),
        row("a", 0.1, "0.1")
    );
    let (line, field, _) = csv_error(d, &text);
    assert_eq!((line, field.as_str()), (4, "desired_pos_arm_joint_1"));
}

/// Mutated CSV text never panics the import (errors are fine).
#[test]
fn mutated_csv_never_panics() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = good_header();
    text.push_str(",achieved_vel_arm_joint_1,achieved_vel_arm_joint_2,achieved_vel_arm_joint_3\n");
    for k in 0..40 {
        let v = if k < 30 { "0.5" } else { "" };
        let d = format!(",{v}").repeat(6);
        writeln!(text, "r,{}{d}{}", k as f64 * 0.05, ",0.25".repeat(6)).unwrap();
    }
    let path = dir.path().join("m.csv");
    std::fs::write(&path, &text).unwrap();
    assert!(import::import(&path, &arm(), &ImportOptions::default()).is_ok());
    let bytes = text.into_bytes();
    let iters: usize = std::env::var("ROS_FUZZ_ITERS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000);
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    let alphabet = b",.-0123456789eE\nNaNinf ";
    for _ in 0..iters {
        let mut b = bytes.clone();
        for _ in 0..1 + next() % 4 {
            let i = (next() % b.len() as u64) as usize;
            match next() % 3 {
                0 => b[i] = alphabet[(next() % alphabet.len() as u64) as usize],
                1 => {
                    b.remove(i);
                }
                _ => b.insert(i, alphabet[(next() % alphabet.len() as u64) as usize]),
            }
        }
        std::fs::write(&path, &b).unwrap();
        let _ = import::import(&path, &arm(), &ImportOptions::default());
        let _ = import::list(&path);
    }
}
