//! The payload head (`deploy::payload`): its gravity feature against the Jacobian-transpose
//! identity, what known weights add to the commands (the constant, the network's correction,
//! the desired motion), its place in the model file, and how bad heads are refused.

use deploy::payload::{CORRECTION_AT, FEATURES, HIGH_PASS_S};
use deploy::{Arch, DeployError, ModelFile, Net, PayloadHead, Stepper};
use nalgebra::{Matrix3, Vector3};
use robot::Model;
use traj::Trajectory;

/// Index of the gravity feature at the point itself, the constant, and the network's position
/// correction at the point itself (see the module docs' order).
const GRAVITY: usize = 0;
const CONSTANT: usize = FEATURES - 1;
const CORRECTION_HERE: usize =
    2 * (2 + deploy::payload::SCALES.len()) + HIGH_PASS_S.len() + 2 * (CORRECTION_AT.len() / 2);

const COM: [f64; 3] = [0.01, -0.02, 0.05];

/// A seeded FIN-DWH for Baxter's joints and limits, with a head of `weights`.
fn model(weights: Vec<f64>) -> ModelFile {
    let arm = Model::baxter_left();
    let mut m = deploy::testing::model(Arch::FinDwh, arm.nq(), 7);
    m.joints = arm.joint_names().to_vec();
    m.robot.name = arm.name().into();
    m.robot.limits = arm.limits().to_vec();
    let fin = m.fin.as_mut().unwrap();
    fin.joints = m.joints.clone();
    fin.robot = m.robot.clone();
    m.robot.payload_head = Some(PayloadHead {
        arm: arm.spec(),
        com: COM,
        radius: 0.04,
        weights,
    });
    m
}

/// `weight` on feature `k` of every joint, 0 elsewhere.
fn only(k: usize, weight: f64) -> Vec<f64> {
    (0..7 * FEATURES)
        .map(|i| if i % FEATURES == k { weight } else { 0.0 })
        .collect()
}

/// A smooth rest-to-rest move of Baxter's joints over 3 s at 20 Hz.
fn desired() -> Trajectory {
    let arm = Model::baxter_left();
    let (dt, t_len) = (0.05, 61);
    let mut d = Trajectory::zeros(dt, arm.joint_names().to_vec(), t_len);
    let start = [0.2, -0.6, 0.1, 1.2, 0.3, 0.4, -0.2];
    let stop = [-0.3, -0.2, 0.4, 0.8, -0.4, 1.0, 0.5];
    let period = dt * (t_len - 1) as f64;
    for t in 0..t_len {
        let s = t as f64 * dt / period;
        let (p, v, a) = (
            10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5),
            (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / period,
            (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3)) / (period * period),
        );
        for j in 0..7 {
            let span = stop[j] - start[j];
            d.pos[(t, j)] = start[j] + span * p;
            d.vel[(t, j)] = span * v;
            d.acc[(t, j)] = span * a;
        }
    }
    d
}

#[test]
fn the_gravity_feature_is_the_jacobian_transpose_of_a_kilogram_at_the_payload() {
    let arm = Model::baxter_left();
    let head = model(only(CONSTANT, 0.0)).robot.payload_head.unwrap();
    let built = head.build(arm.joint_names()).unwrap();
    let d = desired();
    let phi = built.features(&d, &d).unwrap();
    let mut data = robot::Data::new(&arm);
    for t in [0, 17, 33, 60] {
        let q: Vec<f64> = d.pos.row(t).iter().copied().collect();
        let jac = robot::jacobian(&arm, &mut data, &q).unwrap().clone();
        let rot = data.frame(arm.ee_frame()).rotation;
        let r = rot * Vector3::from(COM);
        let cross = Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0);
        // Linear velocity of the payload point: v_ee + ω × r = (J_lin − [r]× J_ang) q̇.
        let point = jac.fixed_rows::<3>(0) - cross * jac.fixed_rows::<3>(3);
        let hold = point.transpose() * Vector3::new(0.0, 0.0, 9.81);
        for j in 0..7 {
            let g = phi[(t * 7 + j) * FEATURES + GRAVITY];
            assert!(
                (g - hold[j]).abs() < 1e-9 * (1.0 + hold[j].abs()),
                "point {t} joint {j}: feature {g} N m, Jᵀ m g {} N m",
                hold[j]
            );
        }
    }
    // At rest the motion part is zero: the first and last points of a rest-to-rest move.
    for t in [0, 60] {
        for j in 0..7 {
            assert!(phi[(t * 7 + j) * FEATURES + 1].abs() < 1e-9, "point {t}");
        }
    }
}

#[test]
fn a_constant_weight_offsets_every_position_and_no_velocity() {
    let d = desired();
    let arm = Model::baxter_left();
    let plain = {
        let mut m = model(only(CONSTANT, 0.0));
        m.robot.payload_head = None;
        Net::new(&m).unwrap()
    };
    let headed = Net::new(&model(only(CONSTANT, 0.01))).unwrap();
    let (a, _) = deploy::feedforward(&plain, &d, arm.limits()).unwrap();
    let (b, _) = deploy::feedforward(&headed, &d, arm.limits()).unwrap();
    for t in 0..d.len() {
        for j in 0..7 {
            assert!(
                (b.pos[(t, j)] - a.pos[(t, j)] - 0.01).abs() < 1e-12,
                "({t}, {j})"
            );
            assert!((b.vel[(t, j)] - a.vel[(t, j)]).abs() < 1e-9, "({t}, {j})");
            assert_eq!(b.acc[(t, j)], a.acc[(t, j)], "({t}, {j})");
        }
    }
}

/// The desired-motion features sit just before the constant: θ̇d, θ̈d, tanh(θ̇d / 0.05 rad/s).
/// Each weight adds its multiple of that signal before the goal blend, and at the final point
/// (at rest, where all three are zero) nothing.
#[test]
fn weights_on_the_desired_motion_add_velocity_acceleration_and_friction_sign() {
    let d = desired();
    let arm = Model::baxter_left();
    let mut plain = model(only(CONSTANT, 0.0));
    plain.robot.payload_head = None;
    let net = Net::new(&plain).unwrap();
    let (base, _) = deploy::feedforward(&net, &d, arm.limits()).unwrap();
    let blend = net.goal_blend().samples(&d);
    let friction = d.vel.map(|v| (v / 0.05).tanh());
    let signals = [(0.02, &d.vel), (0.003, &d.acc), (0.004, &friction)];
    for (i, (w, signal)) in signals.iter().enumerate() {
        let headed = Net::new(&model(only(CONSTANT - 3 + i, *w))).unwrap();
        let (cmd, _) = deploy::feedforward(&headed, &d, arm.limits()).unwrap();
        let mut largest = 0.0f64;
        for t in 0..d.len() - blend {
            for j in 0..7 {
                let (got, want) = (cmd.pos[(t, j)] - base.pos[(t, j)], w * signal[(t, j)]);
                assert!(
                    (got - want).abs() < 1e-12,
                    "feature {i} ({t}, {j}): {got} vs {want}"
                );
                largest = largest.max(want.abs());
            }
        }
        assert!(largest > 1e-4, "feature {i} is exercised: {largest}");
        let last = d.len() - 1;
        for j in 0..7 {
            assert!((cmd.pos[(last, j)] - base.pos[(last, j)]).abs() < 1e-12);
        }
    }
}

#[test]
fn a_weight_on_the_correction_scales_it_and_fades_onto_the_rest_offset_at_the_goal() {
    let d = desired();
    let arm = Model::baxter_left();
    let mut plain = model(only(CONSTANT, 0.0));
    plain.robot.payload_head = None;
    let net = Net::new(&plain).unwrap();
    let (corrected, _) = deploy::corrected(&net, &d).unwrap();
    let headed = Net::new(&model(only(CORRECTION_HERE, 0.5))).unwrap();
    let (cmd, _) = deploy::feedforward(&headed, &d, arm.limits()).unwrap();
    let (base, _) = deploy::feedforward(&net, &d, arm.limits()).unwrap();
    let blend = net.goal_blend().samples(&d);
    assert!(
        blend < d.len() - 2,
        "the test needs points before the blend"
    );
    for t in 0..d.len() - blend {
        for j in 0..7 {
            let want = 0.5 * (corrected.pos[(t, j)] - d.pos[(t, j)]);
            let got = cmd.pos[(t, j)] - base.pos[(t, j)];
            assert!((got - want).abs() < 1e-12, "({t}, {j}): {got} vs {want}");
        }
    }
    // The rest offset of a correction-only head is zero: the goal is the network's own.
    for j in 0..7 {
        let end = d.len() - 1;
        assert!((cmd.pos[(end, j)] - base.pos[(end, j)]).abs() < 1e-12);
    }
}

#[test]
fn a_head_survives_the_file_and_its_commands_stay_inside_the_limits() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("head.safetensors");
    let m = model(only(GRAVITY, 0.3));
    m.save(&path).unwrap();
    let back = ModelFile::load(&path).unwrap();
    assert!(back == m, "the head round-trips");
    assert_eq!(back.to_bytes().unwrap(), m.to_bytes().unwrap());
    let d = desired();
    let arm = Model::baxter_left();
    let (a, _) = deploy::feedforward(&Net::new(&m).unwrap(), &d, arm.limits()).unwrap();
    let (b, _) = deploy::feedforward(&Net::new(&back).unwrap(), &d, arm.limits()).unwrap();
    assert_eq!(a, b);

    // 0.3 rad per N m of a kilogram's gravity torque drives several joints far past their
    // limits: every command is clamped back inside and counted.
    let (cmd, report) = deploy::feedforward(&Net::new(&m).unwrap(), &d, arm.limits()).unwrap();
    assert!(report.total() > 0, "nothing was clamped: {report:?}");
    for (j, l) in arm.limits().iter().enumerate() {
        for t in 0..d.len() {
            let p = cmd.pos[(t, j)];
            assert!(l.lower <= p && p <= l.upper, "({t}, {j}): {p}");
        }
    }
}

#[test]
fn bad_heads_are_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    type Spoil = Box<dyn Fn(&mut PayloadHead)>;
    let cases: Vec<(&str, Spoil)> = vec![
        (
            "weights for 7 joints",
            Box::new(|h| h.weights.pop().map(drop).unwrap()),
        ),
        ("weight 5 is NaN", Box::new(|h| h.weights[5] = f64::NAN)),
        ("com", Box::new(|h| h.com[1] = f64::INFINITY)),
        ("radius -1", Box::new(|h| h.radius = -1.0)),
        (
            "a limit is infinite",
            Box::new(|h| h.arm.joints[2].limit.as_mut().unwrap().velocity = f64::INFINITY),
        ),
        (
            "arm joints",
            Box::new(|h| h.arm.joints.iter_mut().for_each(|j| j.name.push('x'))),
        ),
    ];
    for (want, spoil) in cases {
        let mut m = model(only(CONSTANT, 0.0));
        spoil(m.robot.payload_head.as_mut().unwrap());
        let e = Net::new(&m).unwrap_err();
        assert!(
            matches!(&e, DeployError::Param { name, what } if name == "robot.payload_head" && what.contains(want)),
            "{want}: {e}"
        );
        assert!(m.to_bytes().is_err(), "{want}: never written");
    }
    // A file whose head was spoilt after writing is refused with its path.
    let path = dir.path().join("spoilt.safetensors");
    let good = model(only(CONSTANT, 0.0));
    let mut bytes = good.to_bytes().unwrap();
    // Same length, so the safetensors header still parses: the metadata is JSON in a string.
    let (from, to) = (b"radius\\\":0.04", b"radius\\\":-1.0");
    let at = bytes
        .windows(from.len())
        .position(|w| w == from)
        .expect("the radius is in the metadata");
    bytes[at..at + to.len()].copy_from_slice(to);
    std::fs::write(&path, &bytes).unwrap();
    let e = ModelFile::load(&path).unwrap_err().to_string();
    assert!(
        e.contains("spoilt.safetensors") && e.contains("radius"),
        "{e}"
    );
}

#[test]
fn the_stream_refuses_a_model_with_a_head() {
    let m = model(only(CONSTANT, 0.0));
    let limits = m.robot.limits.clone();
    let e = Stepper::new(Net::new(&m).unwrap(), limits).unwrap_err();
    assert!(matches!(e, DeployError::NotStreamable), "{e}");
    assert!(e.to_string().contains("payload head"), "{e}");
}

/// SplitMix64, for seeded weights in the property test.
fn mix(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *seed;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn any_head_gives_finite_commands_inside_the_limits_or_a_typed_error() {
    let d = desired();
    let arm = Model::baxter_left();
    let mut seed = 99;
    for case in 0..40 {
        let scale = 10f64.powf(6.0 * mix(&mut seed) - 4.0);
        let mut weights: Vec<f64> = (0..7 * FEATURES)
            .map(|_| scale * (2.0 * mix(&mut seed) - 1.0))
            .collect();
        if case % 7 == 3 {
            weights[case] = [f64::NAN, f64::INFINITY, 1e308][case % 3];
        }
        let m = model(weights);
        let Ok(net) = Net::new(&m) else {
            continue;
        };
        match deploy::feedforward(&net, &d, arm.limits()) {
            Ok((cmd, _)) => {
                for (j, l) in arm.limits().iter().enumerate() {
                    for t in 0..d.len() {
                        let (p, v) = (cmd.pos[(t, j)], cmd.vel[(t, j)]);
                        assert!(p.is_finite() && v.is_finite() && cmd.acc[(t, j)].is_finite());
                        assert!(l.lower <= p && p <= l.upper, "case {case} ({t}, {j}): {p}");
                        assert!(v.abs() <= l.velocity, "case {case} ({t}, {j}): {v}");
                    }
                }
            }
            Err(e) => assert!(
                matches!(e, DeployError::NonFinite { .. }),
                "case {case}: {e}"
            ),
        }
    }
}
