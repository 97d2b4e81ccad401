//! `foresight robot --json` against the Pinocchio 4.1.0 vectors, and its error handling.

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

/// `<repo root>/tests/fixtures/<rel>`: the reference data the repository carries.
fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/fixtures")
        .join(rel)
}

fn pinocchio() -> Value {
    let path = fixture("pinocchio/baxter_vectors.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("vectors")).expect("json")
}

fn baxter_urdf() -> PathBuf {
    fixture("robots/baxter.urdf")
}

/// Where the project's data folder sits beside the repository (`<repo root>/../shared`, which
/// the fixtures were copied from), its copies must be the same; a bare clone checks nothing here.
#[test]
fn fixtures_equal_the_data_folder_copies_when_present() {
    let folder = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared");
    if !folder.is_dir() {
        return;
    }
    for (rel, upstream) in [
        (
            "pinocchio/baxter_vectors.json",
            "robots/baxter_pinocchio_vectors.json",
        ),
        ("robots/baxter.urdf", "robots/baxter.urdf"),
    ] {
        let path = folder.join(upstream);
        let theirs =
            std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
        assert!(
            std::fs::read(fixture(rel)).expect("fixture") == theirs,
            "tests/fixtures/{rel} differs from {}",
            path.display()
        );
    }
}

fn foresight(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args(args)
        .output()
        .expect("run foresight")
}

fn flat(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(items) => items.iter().flat_map(flat).collect(),
        other => vec![other.as_f64().expect("number")],
    }
}

fn assert_close(what: &str, got: &Value, want: &Value) {
    let (got, want) = (flat(got), flat(want));
    assert_eq!(got.len(), want.len(), "{what}");
    let scale = want.iter().fold(1e-300_f64, |s, w| s.max(w.abs()));
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() <= 1e-9 * scale, "{what}: got {g}, want {w}");
    }
}

fn csv(v: &Value) -> String {
    flat(v)
        .iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(",")
}

fn json_of(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object on stdout")
}

#[test]
fn zero_configuration_matches_pinocchio() {
    let want = &pinocchio()["zero_configuration"];
    let got = json_of(&foresight(&["robot", "--json"]));
    assert_eq!(got["joints"][0], "left_s0");
    assert_eq!(got["joints"].as_array().unwrap().len(), 7);
    assert_eq!(got["fk"]["frame"], "left_gripper");
    assert_close("q", &got["q"], &want["q"]);
    assert_close(
        "position",
        &got["fk"]["position"],
        &want["fk"]["left_gripper"]["position"],
    );
    assert_close(
        "rotation",
        &got["fk"]["rotation"],
        &want["fk"]["left_gripper"]["rotation"],
    );
    assert_close("gravity", &got["gravity"], &want["gravity_tau"]);
    assert_close("mass matrix", &got["mass_matrix"], &want["mass_matrix"]);
    assert!(got.get("rnea").is_none() && got.get("aba").is_none());
}

#[test]
fn sample_with_dynamics_from_the_urdf() {
    let want = &pinocchio()["samples"][3];
    let urdf = baxter_urdf();
    let (q, v, a, tau) = (
        csv(&want["q"]),
        csv(&want["v"]),
        csv(&want["a"]),
        csv(&want["aba_tau_in"]),
    );
    let got = json_of(&foresight(&[
        "robot",
        "--urdf",
        urdf.to_str().unwrap(),
        "--base",
        "base",
        "--tip",
        "left_gripper",
        "--frame",
        "left_hand",
        "--q",
        &q,
        "--v",
        &v,
        "--a",
        &a,
        "--tau",
        &tau,
        "--json",
    ]));
    assert_eq!(got["fk"]["frame"], "left_hand");
    assert_close(
        "position",
        &got["fk"]["position"],
        &want["fk"]["left_hand"]["position"],
    );
    assert_close(
        "rotation",
        &got["fk"]["rotation"],
        &want["fk"]["left_hand"]["rotation"],
    );
    assert_close("gravity", &got["gravity"], &want["gravity_tau"]);
    assert_close("mass matrix", &got["mass_matrix"], &want["mass_matrix"]);
    assert_close("rnea", &got["rnea"], &want["rnea_tau"]);
    assert_close("aba", &got["aba"], &want["aba_ddq"]);
}

fn assert_fails_with(args: &[&str], needle: &str) {
    let out = foresight(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} must fail");
    assert!(
        stderr.contains(needle),
        "{args:?}: stderr {stderr:?} lacks {needle:?}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.stdout.is_empty(), "no partial output");
}

#[test]
fn bad_input_is_a_clear_error() {
    assert_fails_with(&["robot", "--q", "1,2"], "--q has 2 values");
    assert_fails_with(
        &["robot", "--q", "0,0,0,x,0,0,0"],
        "`x` is not a finite number",
    );
    assert_fails_with(&["robot", "--q", "0,0,0,NaN,0,0,0"], "not a finite number");
    assert_fails_with(&["robot", "--frame", "nose"], "no frame `nose`");
    assert_fails_with(
        &[
            "robot",
            "--urdf",
            "/nonexistent.urdf",
            "--base",
            "a",
            "--tip",
            "b",
        ],
        "/nonexistent.urdf",
    );
    let urdf = baxter_urdf();
    assert_fails_with(
        &[
            "robot",
            "--urdf",
            urdf.to_str().unwrap(),
            "--base",
            "base",
            "--tip",
            "nose",
        ],
        "tip link `nose`",
    );
}

#[test]
fn a_missing_file_is_named_with_its_cause_said_once() {
    let out = foresight(&[
        "export",
        "/nonexistent/data.fsd",
        "--out",
        "/nonexistent/csv",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("/nonexistent/data.fsd"), "{stderr}");
    assert_eq!(
        stderr.matches("No such file or directory").count(),
        1,
        "{stderr}"
    );
}
