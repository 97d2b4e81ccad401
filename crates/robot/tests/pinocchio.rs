//! Both arms, built in and loaded from their official URDFs, against Pinocchio 4.1.0
//! (tests/fixtures/pinocchio/{baxter,sawyer}_vectors.json): joint order and limits, the lumped
//! bodies of the reduced model, FK of two frames, RNEA, CRBA, gravity, nonlinear effects and
//! ABA on 21 states, each to 1e-9 relative to the largest entry of the reference.

mod common;

use common::{assert_close, baxter_urdf, cases, pinocchio_vectors, rows_of, sawyer_urdf, vec_of};
use robot::{aba, crba, fk, gravity, nle, rnea, Data, Model};
use serde_json::Value;

const TOL: f64 = 1e-9;

/// One model with the vectors it must match: (what, model, vectors).
fn arms() -> Vec<(&'static str, Model, Value)> {
    let baxter = pinocchio_vectors("baxter");
    let sawyer = pinocchio_vectors("sawyer");
    vec![
        ("built-in Baxter", Model::baxter_left(), baxter.clone()),
        (
            "baxter.urdf",
            Model::from_urdf_file(&baxter_urdf(), "base", "left_gripper").unwrap(),
            baxter,
        ),
        ("built-in Sawyer", Model::sawyer_right(), sawyer.clone()),
        (
            "sawyer.urdf",
            Model::from_urdf_file(&sawyer_urdf(), "base", "right_hand").unwrap(),
            sawyer,
        ),
    ]
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|s| s.as_str().expect("string").to_string())
        .collect()
}

#[test]
fn joint_order_and_limits_match() {
    for (what, model, v) in arms() {
        assert_eq!(
            model.joint_names(),
            strings(&v["meta"]["joint_order"]).as_slice(),
            "{what}"
        );
        let limits = model.limits();
        let sampling = &v["meta"]["sampling"];
        for (field, got) in [
            (
                "q_lower",
                limits.iter().map(|l| l.lower).collect::<Vec<_>>(),
            ),
            ("v_max", limits.iter().map(|l| l.velocity).collect()),
        ] {
            assert_close(
                &format!("{what} {field}"),
                &got,
                &vec_of(&sampling[field]),
                TOL,
            );
        }
        if let Some(upper) = sampling.get("q_upper") {
            let got: Vec<f64> = limits.iter().map(|l| l.upper).collect();
            assert_close(&format!("{what} q_upper"), &got, &vec_of(upper), TOL);
        }
    }
}

#[test]
fn lumped_bodies_match() {
    for (what, model, v) in arms() {
        for (i, name) in model.joint_names().iter().enumerate() {
            let want = &v["meta"]["reduced_model_bodies"][name];
            let body = model.body(i);
            let label = format!("{what} {name}");
            assert_close(
                &format!("{label} mass"),
                &[body.mass],
                &[want["mass"].as_f64().unwrap()],
                TOL,
            );
            assert_close(
                &format!("{label} com"),
                body.com.as_slice(),
                &vec_of(&want["com_in_joint_frame"]),
                TOL,
            );
            let inertia: Vec<f64> = rows_of(&want["inertia_about_com_in_joint_frame"]).concat();
            let got: Vec<f64> = body.inertia.transpose().iter().copied().collect();
            assert_close(&format!("{label} inertia"), &got, &inertia, TOL);
        }
    }
}

#[test]
fn forward_kinematics_matches() {
    for (what, model, v) in arms() {
        let mut data = Data::new(&model);
        let frames = strings(&v["meta"]["ee_frames"]);
        for case in cases(&v) {
            fk(&model, &mut data, &vec_of(&case["q"])).unwrap();
            for frame in &frames {
                let want = &case["fk"][frame];
                let pose = data.frame(model.frame_id(frame).unwrap());
                let label = format!("{what} {frame}");
                assert_close(
                    &label,
                    pose.translation.vector.as_slice(),
                    &vec_of(&want["position"]),
                    TOL,
                );
                let rot = pose.rotation.to_rotation_matrix();
                let got: Vec<f64> = rot.matrix().transpose().iter().copied().collect();
                assert_close(&label, &got, &rows_of(&want["rotation"]).concat(), TOL);
            }
        }
    }
}

#[test]
fn dynamics_matches() {
    for (what, model, v) in arms() {
        let mut data = Data::new(&model);
        for case in cases(&v) {
            let (q, qd, qdd) = (vec_of(&case["q"]), vec_of(&case["v"]), vec_of(&case["a"]));
            let label = |s: &str| format!("{what} {s}");
            let tau = rnea(&model, &mut data, &q, &qd, &qdd).unwrap().to_vec();
            assert_close(&label("rnea"), &tau, &vec_of(&case["rnea_tau"]), TOL);
            let g = gravity(&model, &mut data, &q).unwrap().to_vec();
            assert_close(&label("gravity"), &g, &vec_of(&case["gravity_tau"]), TOL);
            let b = nle(&model, &mut data, &q, &qd).unwrap().to_vec();
            assert_close(&label("nle"), &b, &vec_of(&case["nonlinear_effects"]), TOL);
            let m = crba(&model, &mut data, &q).unwrap();
            let got: Vec<f64> = m.transpose().iter().copied().collect();
            assert_close(
                &label("mass matrix"),
                &got,
                &rows_of(&case["mass_matrix"]).concat(),
                TOL,
            );
            let ddq = aba(&model, &mut data, &q, &qd, &vec_of(&case["aba_tau_in"])).unwrap();
            assert_close(&label("aba"), ddq, &vec_of(&case["aba_ddq"]), TOL);
        }
    }
}

/// The placeholder inertials Pinocchio's generator flagged are exactly the links Foresight
/// warns about, each merged into the same body.
#[test]
fn sawyer_warnings_name_the_placeholder_links() {
    let v = pinocchio_vectors("sawyer");
    let mut want: Vec<(String, String)> = v["meta"]["urdf_inertial_warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| {
            let s = |k: &str| w[k].as_str().unwrap().to_string();
            (s("link"), s("merged_into_body"))
        })
        .collect();
    want.sort();
    for model in [
        Model::sawyer_right(),
        Model::from_urdf_file(&sawyer_urdf(), "base", "right_hand").unwrap(),
    ] {
        let mut got: Vec<(String, String)> = model
            .warnings()
            .iter()
            .map(|w| match w {
                robot::LoadWarning::ImplausibleInertia { link, joint, .. } => {
                    (link.clone(), joint.clone())
                }
            })
            .collect();
        got.sort();
        assert_eq!(got, want);
        for w in model.warnings() {
            assert!(w.to_string().contains("triangle inequality"), "{w}");
        }
    }
    assert!(Model::baxter_left().warnings().is_empty());
}
