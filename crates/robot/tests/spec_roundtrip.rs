//! `Model::spec` inverts `Model::from_spec`: the built-in arms rebuilt from their own spec (also
//! after a trip through TOML and JSON) give the same torques, frames, limits and names.

mod common;

use nalgebra::{Matrix3, Vector3};
use robot::{fk, rnea, Data, JointKind, Model, Payload, RobotSpec};
use std::f64::consts::PI;

use common::Rng;

impl Rng {
    /// Uniform in [-r, r].
    fn symmetric(&mut self, r: f64) -> f64 {
        r * (2.0 * self.uniform() - 1.0)
    }

    /// A state inside the limits: q in [lower, upper] (an infinite bound taken as ∓π),
    /// |v| ≤ the velocity limit, |a| ≤ the acceleration limit (10 rad/s² where there is none).
    fn state(&mut self, model: &Model) -> [Vec<f64>; 3] {
        let l = model.limits();
        let finite = |bound: f64, or: f64| if bound.is_finite() { bound } else { or };
        let q = l
            .iter()
            .map(|l| {
                let (lo, hi) = (finite(l.lower, -PI), finite(l.upper, PI));
                lo + (hi - lo) * self.uniform()
            })
            .collect();
        let v = l.iter().map(|l| self.symmetric(l.velocity)).collect();
        let a = l
            .iter()
            .map(|l| self.symmetric(l.acceleration.unwrap_or(10.0)))
            .collect();
        [q, v, a]
    }
}

const TOL: f64 = 1e-12;

fn arms() -> [Model; 2] {
    [Model::baxter_left(), Model::sawyer_right()]
}

/// A 1.3 kg load off-centre in the end-effector frame, with a full tensor.
fn payload() -> Payload {
    Payload {
        mass: 1.3,
        com: Vector3::new(0.02, -0.01, 0.07),
        inertia: Matrix3::new(
            4e-3, 2e-4, -1e-4, //
            2e-4, 5e-3, 3e-4, //
            -1e-4, 3e-4, 3e-3,
        ),
    }
}

/// |got − want| ≤ TOL · max(1, max |want|), entrywise.
fn assert_close(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = want.iter().fold(1.0_f64, |s, w| s.max(w.abs()));
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= TOL * scale,
            "{what}[{i}]: got {g:.17e}, want {w:.17e}"
        );
    }
}

/// RNEA of both models at 50 seeded states inside the limits.
fn assert_same_rnea(what: &str, a: &Model, b: &Model, seed: u64) {
    let (mut da, mut db) = (Data::new(a), Data::new(b));
    let mut rng = Rng(seed);
    for k in 0..50 {
        let [q, v, acc] = rng.state(a);
        let ta = rnea(a, &mut da, &q, &v, &acc).unwrap().to_vec();
        let tb = rnea(b, &mut db, &q, &v, &acc).unwrap();
        assert_close(&format!("{what}: rnea at state {k}"), tb, &ta);
    }
}

/// Every frame of `a` exists by name in `b`, at the same pose (position and rotation), at 50
/// seeded configurations; the end-effector frames have the same name.
fn assert_same_frames(what: &str, a: &Model, b: &Model, seed: u64) {
    assert_eq!(a.frame_count(), b.frame_count(), "{what}: frame count");
    assert_eq!(
        a.frame_name(a.ee_frame()),
        b.frame_name(b.ee_frame()),
        "{what}: end-effector frame"
    );
    let (mut da, mut db) = (Data::new(a), Data::new(b));
    let mut rng = Rng(seed);
    for k in 0..50 {
        let [q, _, _] = rng.state(a);
        fk(a, &mut da, &q).unwrap();
        fk(b, &mut db, &q).unwrap();
        for id in 0..a.frame_count() {
            let name = a.frame_name(id);
            let other = b
                .frame_id(name)
                .unwrap_or_else(|| panic!("{what}: no frame {name}"));
            let (fa, fb) = (da.frame(id), db.frame(other));
            let at = format!("{what}: frame {name} at state {k}");
            assert_close(
                &format!("{at}, position"),
                fb.translation.vector.as_slice(),
                fa.translation.vector.as_slice(),
            );
            assert_close(
                &format!("{at}, rotation"),
                fb.rotation.to_rotation_matrix().matrix().as_slice(),
                fa.rotation.to_rotation_matrix().matrix().as_slice(),
            );
        }
    }
}

/// Name, joint names, limits, bodies and gravity agree; RNEA and every frame agree.
fn assert_same_model(what: &str, a: &Model, b: &Model) {
    assert_eq!(a.name(), b.name(), "{what}: name");
    assert_eq!(a.joint_names(), b.joint_names(), "{what}: joint names");
    assert_eq!(a.limits(), b.limits(), "{what}: limits");
    assert_eq!(a.gravity(), b.gravity(), "{what}: gravity");
    for i in 0..a.nq() {
        let (ba, bb) = (a.body(i), b.body(i));
        assert_close(&format!("{what}: body {i} mass"), &[bb.mass], &[ba.mass]);
        assert_close(
            &format!("{what}: body {i} com"),
            bb.com.as_slice(),
            ba.com.as_slice(),
        );
        assert_close(
            &format!("{what}: body {i} inertia"),
            bb.inertia.as_slice(),
            ba.inertia.as_slice(),
        );
    }
    assert_same_rnea(what, a, b, 1);
    assert_same_frames(what, a, b, 2);
}

#[test]
fn built_in_arms_rebuild_from_their_spec() {
    for model in arms() {
        let rebuilt = Model::from_spec(&model.spec()).unwrap();
        assert_same_model(model.name(), &model, &rebuilt);
    }
}

#[test]
fn a_payload_attached_to_both_gives_the_same_torques() {
    for mut model in arms() {
        let mut rebuilt = Model::from_spec(&model.spec()).unwrap();
        model.set_payload(Some(payload()));
        rebuilt.set_payload(Some(payload()));
        assert_same_rnea(
            &format!("{} with payload", model.name()),
            &model,
            &rebuilt,
            3,
        );
    }
}

/// The payload is not part of the spec: a model with one writes the same spec as without.
#[test]
fn the_payload_is_not_written() {
    for mut model in arms() {
        let bare = toml::to_string(&model.spec()).unwrap();
        model.set_payload(Some(payload()));
        assert_eq!(toml::to_string(&model.spec()).unwrap(), bare);
        assert!(Model::from_spec(&model.spec()).unwrap().payload().is_none());
    }
}

#[test]
fn spec_round_trips_through_toml_and_json() {
    for model in arms() {
        let spec = model.spec();
        let toml_text = toml::to_string(&spec).unwrap();
        let from_toml = RobotSpec::from_toml_str(&toml_text, "spec()").unwrap();
        let json_text = serde_json::to_string(&spec).unwrap();
        let from_json: RobotSpec = serde_json::from_str(&json_text).unwrap();
        for (format, read) in [("toml", from_toml), ("json", from_json)] {
            let what = format!("{} via {format}", model.name());
            assert_same_model(&what, &model, &Model::from_spec(&read).unwrap());
        }
    }
}

/// A spec of a spec is the same spec: writing and rebuilding again changes nothing but
/// rounding, so a model file can be rewritten any number of times.
#[test]
fn spec_of_the_rebuilt_model_is_stable() {
    for model in arms() {
        let once = Model::from_spec(&model.spec()).unwrap();
        let twice = Model::from_spec(&once.spec()).unwrap();
        assert_same_model(&format!("{} twice", model.name()), &model, &twice);
        assert_eq!(once.spec().joints.len(), twice.spec().joints.len());
    }
}

/// Gravity is not part of the spec: the rebuilt model has the default, and the caller sets
/// the original's again.
#[test]
fn gravity_is_set_again_by_the_caller() {
    let mut model = Model::sawyer_right();
    model.set_gravity(Vector3::new(0.3, -0.2, -9.7));
    let mut rebuilt = Model::from_spec(&model.spec()).unwrap();
    assert_eq!(rebuilt.gravity(), robot::DEFAULT_GRAVITY);
    rebuilt.set_gravity(model.gravity());
    assert_same_model("sawyer with gravity", &model, &rebuilt);
}

/// A small arm with what the built-in ones lack: a continuous joint, a joint bounded on one
/// side only, a tilted axis, origins at and next to gimbal lock, a locked side branch, a
/// static link carrying mass (dropped by the builder), the tip being the last joint's own
/// child link, and a revolute joint named after a link that ends up on a fixed joint.
const ODD_ARM: &str = r#"
name = "odd"
base = "world"
tip = "hand"

[[link]]
name = "world"

[[link]]
name = "pedestal"
inertial = { mass = 20.0, inertia = [1.0, 0.0, 0.0, 1.0, 0.0, 1.0] }

[[link]]
name = "upper"
inertial = { mass = 2.0, xyz = [0.1, 0.02, 0.3], rpy = [0.3, -1.2, 0.5], inertia = [0.02, 0.001, 0.0, 0.03, 0.002, 0.01] }

[[link]]
name = "camera"
inertial = { mass = 0.3, xyz = [0.0, 0.05, 0.0], inertia = [1e-4, 0.0, 0.0, 1e-4, 0.0, 1e-4] }

[[link]]
name = "flap"
inertial = { mass = 0.2, xyz = [0.02, 0.0, 0.0], inertia = [1e-4, 0.0, 0.0, 2e-4, 0.0, 2e-4] }

[[link]]
name = "hand"
inertial = { mass = 1.0, xyz = [0.0, 0.0, 0.05], inertia = [2e-3, 0.0, 0.0, 2e-3, 0.0, 1e-3] }

[[joint]]
name = "mount"
type = "fixed"
parent = "world"
child = "pedestal"
xyz = [0.0, 0.0, 0.8]
rpy = [0.2, 1.5707963267948966, -0.4]

[[joint]]
name = "camera"
type = "continuous"
parent = "pedestal"
child = "upper"
xyz = [0.05, 0.0, 0.1]
rpy = [1.0, -1.5707963277948966, 2.0]
axis = [0.0, 0.0, 1.0]
limit = { velocity = 2.0, effort = 30.0 }

[[joint]]
name = "camera_mount"
type = "fixed"
parent = "upper"
child = "camera"
xyz = [0.0, 0.1, 0.2]
rpy = [0.0, 1.5707963257948966, 0.0]

[[joint]]
name = "flap"
type = "revolute"
parent = "upper"
child = "flap"
xyz = [0.1, 0.0, 0.0]
axis = [0.0, 1.0, 0.0]
limit = { lower = -1.0, upper = 1.0, velocity = 1.0, effort = 5.0 }

[[joint]]
name = "wrist"
type = "revolute"
parent = "upper"
child = "hand"
xyz = [0.0, 0.0, 0.4]
rpy = [0.1, 0.2, 0.3]
axis = [0.6, 0.0, 0.8]
limit = { lower = -inf, upper = 2.0, velocity = 3.0, effort = 10.0, acceleration = 20.0 }
"#;

#[test]
fn an_odd_arm_rebuilds_from_its_spec() {
    let model = Model::from_spec(&RobotSpec::from_toml_str(ODD_ARM, "odd").unwrap()).unwrap();
    let spec = model.spec();
    // `camera` is taken by the revolute joint, so the frame's fixed joint gets another name.
    let names: Vec<&str> = spec.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        ["pedestal", "camera", "camera_fixed", "flap", "wrist"]
    );
    let kinds: Vec<JointKind> = spec.joints.iter().map(|j| j.kind).collect();
    use JointKind::{Continuous, Fixed, Revolute};
    assert_eq!(kinds, [Fixed, Continuous, Fixed, Fixed, Revolute]);
    assert_eq!(spec.tip, "hand");
    assert_same_model("odd", &model, &Model::from_spec(&spec).unwrap());
    // A one-sided limit goes through TOML (JSON has no infinity).
    assert_eq!(model.limits()[1].lower, f64::NEG_INFINITY);
    let text = toml::to_string(&spec).unwrap();
    let read = RobotSpec::from_toml_str(&text, "odd again").unwrap();
    assert_same_model("odd via toml", &model, &Model::from_spec(&read).unwrap());
}
