//! Dataset files: round trip, refusal of corrupt or foreign files with typed errors, the rules
//! checked on load, the CSV export, and a mutation fuzz loop over the parser.

#[path = "../../../tests/fuzz/mod.rs"]
mod fuzz;

use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use record::{Dataset, DatasetMeta, RecordError, Recording, DATASET_VERSION};
use robot::JointLimit;
use std::path::Path;
use traj::Trajectory;

const JOINTS: [&str; 3] = ["j0", "j1", "j2"];

fn traj(rng: &mut ChaCha8Rng, len: usize) -> Trajectory {
    let joints: Vec<String> = JOINTS.iter().map(|s| s.to_string()).collect();
    let mut m = || DMatrix::from_fn(len, 3, |_, _| rng.random_range(-1.0..1.0));
    Trajectory {
        dt: 0.05,
        joints,
        pos: m(),
        vel: m(),
        acc: m(),
    }
}

fn dataset() -> Dataset {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let records = (0..3)
        .map(|i| Recording {
            desired: traj(&mut rng, 10 + i),
            command: traj(&mut rng, 10 + i),
            achieved: traj(&mut rng, 14 + i),
            payload_kg: 0.5 * i as f64,
            speed: 0.8,
            extra_s: 0.1 * i as f64,
        })
        .collect();
    let limit = JointLimit {
        lower: -2.0,
        upper: 2.0,
        velocity: 1.5,
        effort: 10.0,
        acceleration: None,
    };
    Dataset {
        meta: DatasetMeta {
            version: DATASET_VERSION,
            robot: "test_arm".into(),
            dt: 0.05,
            joints: JOINTS.iter().map(|s| s.to_string()).collect(),
            limits: vec![limit; 3],
            profile: "test".into(),
            seed: 9,
            mode: "position_w_id".into(),
            goal_blend: Default::default(),
        },
        records,
    }
}

#[test]
fn round_trip_is_exact() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sub/d.fsd");
    let d = dataset();
    d.save(&path).unwrap();
    assert_eq!(Dataset::load(&path).unwrap(), d);
    assert_eq!(d.to_bytes().unwrap(), d.to_bytes().unwrap());
    // Only the dataset is left in the folder (the temporary file was renamed).
    assert_eq!(
        std::fs::read_dir(path.parent().unwrap()).unwrap().count(),
        1
    );
}

#[test]
fn corrupt_and_foreign_files_are_typed_errors() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d.fsd");
    let d = dataset();
    let bytes = d.to_bytes().unwrap();

    let truncated = &bytes[..bytes.len() - 100];
    assert!(matches!(
        Dataset::from_bytes(truncated, Path::new("t.fsd")),
        Err(RecordError::Format { .. })
    ));

    // Another version in the header: the outer version follows the meta object (keys are
    // sorted), so take the last match.
    let needle = format!("\\\"version\\\":{DATASET_VERSION}");
    let at = bytes
        .windows(needle.len())
        .rposition(|w| w == needle.as_bytes())
        .expect("version in header");
    let mut v9 = bytes.clone();
    v9[at + needle.len() - 1] = b'9';
    match Dataset::from_bytes(&v9, Path::new("v.fsd")) {
        Err(RecordError::Version {
            found,
            supported,
            path,
        }) => {
            assert_eq!((found.as_str(), supported), ("9", DATASET_VERSION));
            assert_eq!(path, Path::new("v.fsd"));
        }
        other => panic!("expected Version, got {other:?}"),
    }

    // A safetensors file that is not a dataset says what it is.
    let other = safetensors::serialize(
        Vec::<(String, safetensors::tensor::TensorView)>::new(),
        None,
    )
    .unwrap();
    let err = Dataset::from_bytes(&other, Path::new("o.fsd")).unwrap_err();
    assert!(matches!(err, RecordError::WrongKind { .. }), "{err}");
    assert!(
        err.to_string().contains("without Foresight metadata"),
        "{err}"
    );

    assert!(matches!(Dataset::load(&path), Err(RecordError::Io { .. })));

    // Non-finite values are refused on write, and nothing is written.
    let mut bad = d.clone();
    bad.records[1].achieved.vel[(4, 2)] = f64::INFINITY;
    match bad.save(&path) {
        Err(RecordError::Content { record, field, .. }) => {
            assert_eq!((record, field.as_str()), (1, "achieved"));
        }
        other => panic!("expected Content, got {other:?}"),
    }
    assert!(!path.exists());
}

/// Replaces every occurrence of `from` by `to` (same length) in the header of `bytes`.
fn patch(bytes: &[u8], from: &str, to: &str) -> Vec<u8> {
    assert_eq!(from.len(), to.len());
    let mut out = bytes.to_vec();
    let at = out
        .windows(from.len())
        .position(|w| w == from.as_bytes())
        .expect("pattern in file");
    out[at..at + to.len()].copy_from_slice(to.as_bytes());
    out
}

#[test]
fn documented_rules_are_checked_on_load() {
    let d = dataset();
    // Duplicate joint names.
    let dup = patch(&d.to_bytes().unwrap(), "\\\"j1\\\"", "\\\"j0\\\"");
    let err = Dataset::from_bytes(&dup, Path::new("dup.fsd")).unwrap_err();
    assert!(err.to_string().contains("appears twice"), "{err}");
    // T_a < T_d: the rules are checked on writing too.
    let mut short = d.clone();
    short.records[0].achieved = short.records[0].desired.clone();
    short.records[0].achieved.pos = short.records[0].achieved.pos.rows(0, 5).into_owned();
    short.records[0].achieved.vel = short.records[0].achieved.vel.rows(0, 5).into_owned();
    short.records[0].achieved.acc = short.records[0].achieved.acc.rows(0, 5).into_owned();
    let err = short.to_bytes().unwrap_err();
    assert!(err.to_string().contains("achieved ≥ command"), "{err}");
    // T_c < T_d is refused; a command tail (T_d < T_c ≤ T_a) is not, one past T_a is.
    let rows = |t: &Trajectory, n: usize| {
        let mut out = t.held(n.saturating_sub(t.len()));
        out.pos = out.pos.rows(0, n).into_owned();
        out.vel = out.vel.rows(0, n).into_owned();
        out.acc = out.acc.rows(0, n).into_owned();
        out
    };
    let r = &d.records[2];
    let (t_d, t_a) = (r.desired.len(), r.achieved.len());
    assert!(
        t_a > t_d,
        "the fixture's recording runs past its desired end"
    );
    for (t_c, ok) in [
        (t_d - 1, false),
        (t_d + 1, true),
        (t_a, true),
        (t_a + 1, false),
    ] {
        let mut c = d.clone();
        c.records[2].command = rows(&r.command, t_c);
        assert_eq!(c.validate().is_ok(), ok, "T_c {t_c} (T_d {t_d}, T_a {t_a})");
    }
    // A goal blend out of range is named by its field.
    let mut g = d.clone();
    g.meta.goal_blend.min_s = 2.0;
    match g.validate() {
        Err(RecordError::Content { field, .. }) => assert_eq!(field, "meta.goal_blend.min_s"),
        other => panic!("min_s > max_s accepted: {other:?}"),
    }
}

#[test]
fn overflowing_sample_counts_are_an_error_not_a_panic() {
    let d = dataset();
    let bytes = d.to_bytes().unwrap();
    // Overwrite desired.len with counts whose sum overflows u64.
    let st = safetensors::SafeTensors::deserialize(&bytes).unwrap();
    let lens = st.tensor("desired.len").unwrap();
    let start = lens.data().as_ptr() as usize - bytes.as_ptr() as usize;
    let mut bad = bytes.clone();
    for k in 0..3 {
        let v = if k == 0 { 1u64 } else { u64::MAX };
        bad[start + 8 * k..start + 8 * k + 8].copy_from_slice(&v.to_le_bytes());
    }
    let err = Dataset::from_bytes(&bad, Path::new("o.fsd")).unwrap_err();
    assert!(matches!(err, RecordError::Format { .. }), "{err}");
}

/// Keys and values of the dataset metadata that mutations splice in.
const TOKENS: [&str; 10] = [
    "foresight-dataset",
    "joints",
    "limits",
    "dt",
    "desired.len",
    "achieved.pos",
    "U64",
    "F64",
    "null",
    "j0",
];

#[test]
fn mutated_files_never_panic() {
    // The shared mutation fuzz loop (bytes anywhere, text in the JSON header); the long run is
    // in BENCHMARKS.md ("Fuzzing").
    let bytes = dataset().to_bytes().unwrap();
    let s = fuzz::run(
        "dataset",
        3000,
        bytes.as_slice(),
        |rng, b| fuzz::mutate_safetensors(rng, b, &TOKENS),
        |b: &Vec<u8>| match Dataset::from_bytes(b, Path::new("fuzz.fsd")) {
            Ok(d) => {
                d.validate().expect("a loaded dataset is valid");
                true
            }
            Err(e) => {
                assert!(e.to_string().contains("fuzz.fsd"), "{e}");
                false
            }
        },
    );
    fuzz::assert_clean(&s);
}

#[test]
fn csv_export_has_one_row_per_achieved_sample() {
    let dir = tempfile::tempdir().unwrap();
    let d = dataset();
    d.export_csv(dir.path()).unwrap();
    let samples = std::fs::read_to_string(dir.path().join("samples.csv")).unwrap();
    let rows: usize = d.records.iter().map(|r| r.achieved.len()).sum();
    assert_eq!(samples.lines().count(), rows + 1);
    let header: Vec<&str> = samples.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 3 + 3 * 9);
    assert_eq!(header[3], "desired_pos_j0");
    let first: Vec<&str> = samples.lines().nth(1).unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "achieved_pos_j0").unwrap();
    assert_eq!(
        first[col].parse::<f64>().unwrap(),
        d.records[0].achieved.pos[(0, 0)]
    );
    let records = std::fs::read_to_string(dir.path().join("records.csv")).unwrap();
    assert_eq!(records.lines().count(), d.records.len() + 1);
    let meta: DatasetMeta =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("meta.json")).unwrap())
            .unwrap();
    assert_eq!(meta, d.meta);
}
