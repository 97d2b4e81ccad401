//! Mutation fuzzing of the trajectory CSV parser (`traj::csv::parse`): whatever the text, it
//! returns a trajectory that passes `Trajectory::validate` with the header's joints, equal time
//! steps and the first time as its time base, or a `CsvError::Line` naming the file; it never
//! panics or hangs. The long run's counts are in BENCHMARKS.md ("Fuzzing").

#[path = "../../../tests/fuzz/mod.rs"]
mod fuzz;

use std::path::Path;
use traj::csv::{parse, write, CsvError};
use traj::Trajectory;

/// A valid 3-joint file of 12 samples starting at t = 1000 s.
fn seed_text() -> String {
    let joints: Vec<String> = ["s0", "s1", "e0"].iter().map(|s| s.to_string()).collect();
    let mut tr = Trajectory::zeros(0.05, joints, 12);
    for t in 0..12 {
        for j in 0..3 {
            let x = 0.1 * t as f64 + j as f64;
            tr.pos[(t, j)] = x.sin();
            tr.vel[(t, j)] = x.cos();
            tr.acc[(t, j)] = -x.sin();
        }
    }
    let mut out = Vec::new();
    write(&mut out, &tr, 1000.0).unwrap();
    String::from_utf8(out).unwrap()
}

/// Tokens of this format that mutations splice in.
const TOKENS: [&str; 10] = [
    "t", "s0_pos", "s1_vel", "e0_acc", "s0_vel", "x_pos", "_pos", "1000.05", "0.05", "t,",
];

#[test]
fn mutated_csv_never_panics_and_accepted_files_are_valid() {
    let seed = seed_text();
    let path = Path::new("fuzz.csv");
    assert!(parse(&seed, path).is_ok(), "the seed file must parse");
    let s = fuzz::run(
        "trajectory csv",
        4000,
        seed.as_str(),
        |rng, text| fuzz::mutate_text(rng, text, &TOKENS, 64 * 1024),
        |text: &String| match parse(text, path) {
            Ok(r) => {
                let tr = &r.traj;
                tr.validate().expect("an accepted trajectory is valid");
                assert!(tr.len() >= 2 && tr.dt > 0.0 && tr.dt.is_finite());
                assert!(r.t0.is_finite());
                let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
                assert_eq!(header.len(), 1 + 3 * tr.dof());
                for (j, name) in tr.joints.iter().enumerate() {
                    assert_eq!(header[1 + j].trim(), format!("{name}_pos"));
                    assert!(!tr.joints[..j].contains(name), "duplicate joint {name}");
                }
                true
            }
            Err(CsvError::Line {
                path: p,
                line,
                what,
            }) => {
                assert_eq!(p, path);
                assert!(line >= 1 && !what.is_empty());
                false
            }
            Err(e) => panic!("parse from text gave an I/O error: {e}"),
        },
    );
    fuzz::assert_clean(&s);
}
