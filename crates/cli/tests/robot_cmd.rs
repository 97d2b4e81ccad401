//! `foresight robot --json` on both arms (built in and from their URDFs) against the Pinocchio
//! 4.1.0 vectors, `foresight robot ik` through FK, and the error handling of both.

use serde_json::Value;
use std::path::PathBuf;
use std::process::Output;

/// `<repo root>/tests/fixtures/<rel>`: the reference data the repository carries.
fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/fixtures")
        .join(rel)
}

fn pinocchio() -> Value {
    vectors("baxter")
}

/// The Pinocchio vectors of `arm` (`baxter`, `sawyer`).
fn vectors(arm: &str) -> Value {
    let path = fixture(&format!("pinocchio/{arm}_vectors.json"));
    serde_json::from_str(&std::fs::read_to_string(path).expect("vectors")).expect("json")
}

fn baxter_urdf() -> PathBuf {
    fixture("robots/baxter.urdf")
}

mod common;
#[path = "../../../tests/shared/mod.rs"]
mod shared;

use common::run;

/// Where the project's data folder is present, its copies must equal the fixtures.
#[test]
fn fixtures_equal_the_data_folder_copies_when_present() {
    for (rel, upstream) in [
        (
            "pinocchio/baxter_vectors.json",
            "robots/baxter_pinocchio_vectors.json",
        ),
        ("robots/baxter.urdf", "robots/baxter.urdf"),
    ] {
        shared::matches_upstream_if_present(&fixture(rel), upstream);
    }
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
    let got = json_of(&run(&["robot", "--json", "--mass-matrix"]));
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
    // M is opt-in.
    let plain = json_of(&run(&["robot", "--json"]));
    assert!(plain.get("mass_matrix").is_none());
    assert_close("gravity", &plain["gravity"], &want["gravity_tau"]);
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
    let got = json_of(&run(&[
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
        "--mass-matrix",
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
    let out = run(args);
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
    let out = run(&[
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

/// Sawyer, built in and from the official URDF (whose placeholder inertials load with a
/// warning on stderr), against Pinocchio at q = 0 and with dynamics on a sample.
#[test]
fn sawyer_matches_pinocchio() {
    let v = vectors("sawyer");
    let urdf = fixture("robots/sawyer.urdf");
    let urdf = urdf.to_str().unwrap();
    let from_urdf = ["--urdf", urdf, "--base", "base", "--tip", "right_hand"];
    let zero = &v["zero_configuration"];
    for source in [&["sawyer"][..], &from_urdf[..]] {
        let out = run(&[&["robot"], source, &["--json", "--mass-matrix"]].concat());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(
            stderr.matches("warning: inertia of link").count(),
            4,
            "{stderr}"
        );
        assert!(stderr.contains("`right_hand`"), "{stderr}");
        let got = json_of(&out);
        assert_eq!(got["joints"][6], "right_j6");
        assert_eq!(got["fk"]["frame"], "right_hand");
        let want_fk = &zero["fk"]["right_hand"];
        assert_close("position", &got["fk"]["position"], &want_fk["position"]);
        assert_close("rotation", &got["fk"]["rotation"], &want_fk["rotation"]);
        assert_close("gravity", &got["gravity"], &zero["gravity_tau"]);
        assert_close("mass matrix", &got["mass_matrix"], &zero["mass_matrix"]);
    }
    let want = &v["samples"][7];
    let (q, qd, a, tau) = (
        csv(&want["q"]),
        csv(&want["v"]),
        csv(&want["a"]),
        csv(&want["aba_tau_in"]),
    );
    let args = [
        &["robot"][..],
        &from_urdf[..],
        &[
            "--frame", "right_l6", "--q", &q, "--v", &qd, "--a", &a, "--tau", &tau, "--json",
        ],
    ]
    .concat();
    let got = json_of(&run(&args));
    let want_fk = &want["fk"]["right_l6"];
    assert_close("position", &got["fk"]["position"], &want_fk["position"]);
    assert_close("rotation", &got["fk"]["rotation"], &want_fk["rotation"]);
    assert_close("gravity", &got["gravity"], &want["gravity_tau"]);
    assert_close("rnea", &got["rnea"], &want["rnea_tau"]);
    assert_close("aba", &got["aba"], &want["aba_ddq"]);
}

/// `robot ik` to poses Pinocchio computed: the q it prints, run through `robot --q`, puts the
/// end effector there.
#[test]
fn ik_round_trip_through_fk() {
    for (arm, frame) in [("baxter", "left_gripper"), ("sawyer", "right_hand")] {
        let v = vectors(arm);
        for sample in [2, 9, 15] {
            let want = &v["samples"][sample]["fk"][frame];
            let r: Vec<Vec<f64>> = want["rotation"]
                .as_array()
                .unwrap()
                .iter()
                .map(flat)
                .collect();
            // URDF rpy of R = Rz(y) Ry(p) Rx(r).
            let rpy = [
                r[2][1].atan2(r[2][2]),
                (-r[2][0]).asin(),
                r[1][0].atan2(r[0][0]),
            ];
            let rpy = rpy.map(|x| format!("{x:?}")).join(",");
            let xyz = csv(&want["position"]);
            let got = json_of(&run(&[
                "robot", "ik", arm, "--xyz", &xyz, "--rpy", &rpy, "--json",
            ]));
            assert!(got["position_error"].as_f64().unwrap() <= 1e-6);
            let check = json_of(&run(&["robot", arm, "--q", &csv(&got["q"]), "--json"]));
            for (g, w) in flat(&check["fk"]["position"])
                .iter()
                .zip(flat(&want["position"]))
            {
                assert!((g - w).abs() <= 1e-6, "{arm} sample {sample}: {g} vs {w}");
            }
            for (g, w) in flat(&check["fk"]["rotation"])
                .iter()
                .zip(flat(&want["rotation"]))
            {
                assert!((g - w).abs() <= 1e-5, "{arm} sample {sample}: {g} vs {w}");
            }
        }
    }
}

#[test]
fn ik_errors_are_clear() {
    assert_fails_with(
        &["robot", "ik", "sawyer", "--xyz", "3,0,0.5"],
        "inverse kinematics did not converge",
    );
    assert_fails_with(
        &["robot", "ik", "--xyz", "1,2"],
        "--xyz has 2 values, 3 expected",
    );
    assert_fails_with(
        &["robot", "ik", "--xyz", "1e308,0,0"],
        "--xyz: 1e308 is outside",
    );
    assert_fails_with(
        &["robot", "ik", "--xyz", "0.5,0.5,0.2", "--tolerance", "0"],
        "must be positive",
    );
    let text = run(&["robot", "ik", "baxter", "--xyz", "0.6,0.6,0.2"]);
    assert!(text.status.success());
    let stdout = String::from_utf8_lossy(&text.stdout);
    assert!(
        stdout.contains("orientation free") && stdout.contains("q rad"),
        "{stdout}"
    );
}

/// Finite but absurd inputs are refused with their flag, instead of printing `null`.
#[test]
fn out_of_range_inputs_are_refused() {
    let zeros = "0,0,0,0,0,0,0";
    let huge = "1e308,0,0,0,0,0,0";
    assert_fails_with(
        &["robot", "--q", huge],
        "--q: 1e308 is outside the range ±1e3 rad",
    );
    assert_fails_with(
        &["robot", "--v", huge, "--a", zeros],
        "--v: 1e308 is outside",
    );
    assert_fails_with(
        &["robot", "--v", zeros, "--tau", huge],
        "--tau: 1e308 is outside",
    );
    assert_fails_with(
        &["robot", "--v", zeros, "--a", huge],
        "--a: 1e308 is outside",
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.urdf");
    let urdf = std::fs::read_to_string(baxter_urdf()).unwrap().replacen(
        r#"<mass value="5.70044"/>"#,
        r#"<mass value="1e308"/>"#,
        1,
    );
    std::fs::write(&path, urdf).unwrap();
    let path = path.to_str().unwrap();
    assert_fails_with(
        &[
            "robot",
            "--urdf",
            path,
            "--base",
            "base",
            "--tip",
            "left_gripper",
        ],
        &format!("{path}: mass of link `right_upper_shoulder` is 1e308 kg, outside the physical range ±1e6 kg"),
    );
}

/// A 10,000-joint chain prints what was asked in bounded size; its mass matrix is refused.
#[test]
fn long_chain_is_bounded() {
    let n = 10_000;
    let mut urdf = String::from(r#"<robot name="long"><link name="l0"/>"#);
    for i in 1..=n {
        urdf += &format!(
            r#"<link name="l{i}"><inertial><mass value="1"/><origin xyz="0 0 0.05"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
<joint name="j{i}" type="revolute"><parent link="l{}"/><child link="l{i}"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
"#,
            i - 1
        );
    }
    urdf += "</robot>";
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("long.urdf");
    std::fs::write(&path, urdf).unwrap();
    let path = path.to_str().unwrap();
    let tip = format!("l{n}");
    let args = [
        "robot", "--urdf", path, "--base", "l0", "--tip", &tip, "--json",
    ];
    let out = run(&args);
    assert!(out.stdout.len() < 1 << 20, "{} bytes", out.stdout.len());
    let got = json_of(&out);
    assert_eq!(got["joints"].as_array().unwrap().len(), n);
    // Straight up at q = 0: the tip is n × 0.1 m above the base, and gravity needs no torque.
    assert_close(
        "tip",
        &got["fk"]["position"],
        &serde_json::json!([0.0, 0.0, 1000.0]),
    );
    assert!(flat(&got["gravity"]).iter().all(|g| g.abs() < 1e-9));
    assert_fails_with(
        &[&args[..], &["--mass-matrix"]].concat(),
        "--mass-matrix: the model has 10000 joints, more than the 1000",
    );
}
