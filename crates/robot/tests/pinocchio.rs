//! The built-in Baxter arm against Pinocchio 4.1.0 (tests/fixtures/pinocchio/baxter_vectors.json):
//! FK of two frames, RNEA, CRBA, gravity, nonlinear effects and ABA on 21 states, each to
//! 1e-9 relative to the largest entry of the reference.

mod common;

use common::{assert_close, cases, pinocchio_vectors, rows_of, vec_of};
use robot::{aba, crba, fk, gravity, nle, rnea, Data, Model};

const TOL: f64 = 1e-9;

#[test]
fn joint_order_matches() {
    let v = pinocchio_vectors();
    let model = Model::baxter_left();
    let order: Vec<String> = v["meta"]["joint_order"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_string())
        .collect();
    assert_eq!(model.joint_names(), order.as_slice());
    assert_close(
        "q_lower",
        &model.limits().iter().map(|l| l.lower).collect::<Vec<_>>(),
        &vec_of(&v["meta"]["sampling"]["q_lower"]),
        TOL,
    );
    assert_close(
        "v_max",
        &model
            .limits()
            .iter()
            .map(|l| l.velocity)
            .collect::<Vec<_>>(),
        &vec_of(&v["meta"]["sampling"]["v_max"]),
        TOL,
    );
}

#[test]
fn lumped_bodies_match() {
    let v = pinocchio_vectors();
    let model = Model::baxter_left();
    for (i, name) in model.joint_names().iter().enumerate() {
        let want = &v["meta"]["reduced_model_bodies"][name];
        let body = model.body(i);
        assert_close(
            &format!("{name} mass"),
            &[body.mass],
            &[want["mass"].as_f64().unwrap()],
            TOL,
        );
        assert_close(
            &format!("{name} com"),
            body.com.as_slice(),
            &vec_of(&want["com_in_joint_frame"]),
            TOL,
        );
        let inertia: Vec<f64> = rows_of(&want["inertia_about_com_in_joint_frame"]).concat();
        let got: Vec<f64> = body.inertia.transpose().iter().copied().collect();
        assert_close(&format!("{name} inertia"), &got, &inertia, TOL);
    }
}

#[test]
fn forward_kinematics_matches() {
    let v = pinocchio_vectors();
    let model = Model::baxter_left();
    let mut data = Data::new(&model);
    for case in cases(&v) {
        fk(&model, &mut data, &vec_of(&case["q"])).unwrap();
        for frame in ["left_hand", "left_gripper"] {
            let want = &case["fk"][frame];
            let pose = data.frame(model.frame_id(frame).unwrap());
            assert_close(
                frame,
                pose.translation.vector.as_slice(),
                &vec_of(&want["position"]),
                TOL,
            );
            let rot = pose.rotation.to_rotation_matrix();
            let got: Vec<f64> = rot.matrix().transpose().iter().copied().collect();
            assert_close(frame, &got, &rows_of(&want["rotation"]).concat(), TOL);
        }
    }
}

#[test]
fn dynamics_matches() {
    let v = pinocchio_vectors();
    let model = Model::baxter_left();
    let mut data = Data::new(&model);
    for case in cases(&v) {
        let (q, qd, qdd) = (vec_of(&case["q"]), vec_of(&case["v"]), vec_of(&case["a"]));
        let tau = rnea(&model, &mut data, &q, &qd, &qdd).unwrap().to_vec();
        assert_close("rnea", &tau, &vec_of(&case["rnea_tau"]), TOL);
        let g = gravity(&model, &mut data, &q).unwrap().to_vec();
        assert_close("gravity", &g, &vec_of(&case["gravity_tau"]), TOL);
        let b = nle(&model, &mut data, &q, &qd).unwrap().to_vec();
        assert_close("nle", &b, &vec_of(&case["nonlinear_effects"]), TOL);
        let m = crba(&model, &mut data, &q).unwrap();
        let got: Vec<f64> = m.transpose().iter().copied().collect();
        assert_close(
            "mass matrix",
            &got,
            &rows_of(&case["mass_matrix"]).concat(),
            TOL,
        );
        let ddq = aba(&model, &mut data, &q, &qd, &vec_of(&case["aba_tau_in"])).unwrap();
        assert_close("aba", ddq, &vec_of(&case["aba_ddq"]), TOL);
    }
}
