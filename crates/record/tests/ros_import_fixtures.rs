//! Import the logs Python `rosbags` wrote and compare with the datasets numpy and scipy
//! computed for them (`tests/fixtures/ros/import_fixtures.py`): one log per source kind, ROS 1
//! and ROS 2, with joints reordered in every message, extra joints, a 1 kHz stream, repeated
//! stamps and a split bag.

mod ros_common;

use record::import::{self, Arm, ImportOptions};
use serde_json::Value;

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

/// |got − want| per entry, against scipy's splines and BPoly and numpy's interp: both sides
/// compute the same formulas in a different order, so they agree to rounding (the largest
/// seen is ~1e-13; accelerations from splines of 20 Hz data amplify it by ~1/dt²).
const TOL: f64 = 1e-9;

#[test]
fn rosbags_logs_import_to_the_expected_datasets() {
    let doc = ros_common::expected();
    let imports = doc["imports"].as_array().expect("imports in expected.json");
    assert_eq!(imports.len(), 3);
    for entry in imports {
        let path = ros_common::fixtures().join(entry["path"].as_str().unwrap());
        let a = &entry["arm"];
        let joints: Vec<String> = a["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j.as_str().unwrap().to_string())
            .collect();
        let arm = Arm {
            robot: "fixture_arm".into(),
            limits: vec![
                ros_common::synth::limit(a["velocity_limit"].as_f64().unwrap());
                joints.len()
            ],
            joints,
            record_hz: a["record_hz"].as_f64().unwrap(),
        };
        let (data, report) = import::import(&path, &arm, &ImportOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let want = entry["records"].as_array().unwrap();
        let name = entry["path"].as_str().unwrap();
        assert!(report.skipped.is_empty(), "{name}: {:?}", report.skipped);
        assert_eq!(data.records.len(), want.len(), "{name}");
        for (i, (r, w)) in data.records.iter().zip(want).enumerate() {
            assert!(
                (r.extra_s - w["extra_s"].as_f64().unwrap()).abs() < 1e-12,
                "{name} {i}"
            );
            for (part, tr) in [("desired", &r.desired), ("achieved", &r.achieved)] {
                for (ch, m) in [("pos", &tr.pos), ("vel", &tr.vel), ("acc", &tr.acc)] {
                    let exp = matrix(&w[part][ch]);
                    assert_eq!(exp.len(), m.nrows(), "{name} {i} {part} rows");
                    for (k, row) in exp.iter().enumerate() {
                        for (j, &x) in row.iter().enumerate() {
                            let e = (m[(k, j)] - x).abs();
                            let tol = if ch == "acc" { 1e3 * TOL } else { TOL };
                            assert!(
                                e <= tol,
                                "{name} rec {i} {part}.{ch}[{k}][{j}]: {} vs {x}",
                                m[(k, j)]
                            );
                        }
                    }
                }
            }
            assert_eq!(r.command, r.desired);
        }
        if name.contains("goal_js") {
            assert!(
                report.duplicates > 0,
                "{name}: repeated stamps were dropped"
            );
        }
    }
}
