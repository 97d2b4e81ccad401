//! [`Model`] → [`RobotSpec`]: the inverse of the builder (`build.rs`), so that a model can be
//! written out in Foresight's own format and loaded again.

use crate::inertia::Inertia;
use crate::model::Model;
use crate::spatial::Pose;
use crate::spec::{InertialSpec, JointKind, JointSpec, LimitSpec, LinkSpec, RobotSpec};
use std::collections::HashSet;

impl Model {
    /// A description in Foresight's own format from which [`Model::from_spec`] builds this
    /// model again: the same name, joint names, limits (position, velocity, effort,
    /// acceleration), joint placements and axes, bodies (mass, centre of mass, inertia about
    /// it), end-effector frame and every other named frame (same name, same placement in the
    /// same body), to rounding (about 1e-16 relative). It is serde-serialisable, to TOML as
    /// the built-in arms are, or to JSON.
    ///
    /// Why: a model file can carry the arm it was fitted for, so that a deployed correction
    /// that needs the arm's kinematics (a payload's torque by RNEA) works without the URDF at
    /// hand.
    ///
    /// The description is the chain already reduced: the base link; the links of the static
    /// part before the first joint, on fixed joints; one link per body, named after the child
    /// link of its joint and carrying the body's lumped inertial (`xyz` = centre of mass,
    /// `rpy` = 0, tensor about the centre of mass in the joint frame's axes); a revolute joint
    /// per joint (continuous where both position limits are infinite), its origin the joint's
    /// placement; every other frame as a massless link on a fixed joint from its body's link,
    /// the end-effector frame among them as the `tip`. What the model no longer holds does not
    /// come back: each link's own inertial (only the body's sum is kept), the joints of side
    /// branches (locked at 0, their links are frames on fixed joints here), links the builder
    /// dropped, and the names of fixed joints (named here after their child link).
    ///
    /// Not carried, because [`RobotSpec`] has no place for them:
    /// - the payload: [`Model::from_spec`] gives a model without one; attach it with
    ///   [`Model::set_payload`];
    /// - gravity: [`Model::from_spec`] gives [`crate::DEFAULT_GRAVITY`]; a caller whose model
    ///   has another (see [`Model::set_gravity`]) stores [`Model::gravity`] beside the spec and
    ///   sets it again;
    /// - [`Model::warnings`]: the rebuilt model warns about its lumped bodies, not the
    ///   original links.
    ///
    /// Frame ids may differ in the rebuilt model (the end-effector frame comes last); look
    /// frames up by name with [`Model::frame_id`]. Bodies replaced with [`Model::set_body`]
    /// are written as they are; [`Model::from_spec`] refuses one beyond the ranges it accepts
    /// for a link (a centre of mass beyond 1 km, a tensor entry beyond 1e12 kg m²). JSON has
    /// no infinity, so a spec with one infinite position limit (a revolute joint bounded on
    /// one side) or an infinite velocity or effort limit goes to TOML only.
    pub fn spec(&self) -> RobotSpec {
        let mut links = Vec::with_capacity(self.frames.len());
        let mut joints = Vec::with_capacity(self.frames.len());
        let mut names = JointNames(self.joint_names.iter().cloned().collect());
        let fixed = |names: &mut JointNames, parent: &str, child: &str, origin: &Pose| {
            let (xyz, rpy) = origin.to_xyz_rpy();
            JointSpec {
                name: names.fresh(child),
                kind: JointKind::Fixed,
                parent: parent.to_string(),
                child: child.to_string(),
                xyz,
                rpy,
                axis: [1.0, 0.0, 0.0],
                limit: None,
            }
        };
        // The builder lists the frames base first, then the static frames of the chain in
        // order, each placed in the base frame; then, body by body, the child link of the
        // body's joint (at the joint frame) before every other frame of that body.
        let base = &self.frames[0];
        let mut last_static = base;
        // Link of each body so far: the name of its first frame.
        let mut body_links: Vec<&str> = Vec::with_capacity(self.nq());
        for (k, frame) in self.frames.iter().enumerate() {
            let mut inertial = None;
            match frame.body {
                None if k == 0 => {}
                None => {
                    let origin = last_static.placement.inverse().compose(&frame.placement);
                    joints.push(fixed(&mut names, &last_static.name, &frame.name, &origin));
                    last_static = frame;
                }
                Some(i) if i == body_links.len() => {
                    debug_assert_eq!(frame.placement, Pose::IDENTITY);
                    let (parent, origin) = match i {
                        0 => (
                            last_static.name.as_str(),
                            last_static.placement.inverse().compose(&self.placements[0]),
                        ),
                        _ => (body_links[i - 1], self.placements[i]),
                    };
                    joints.push(self.joint_spec(i, parent, &frame.name, &origin));
                    inertial = Some(inertial_spec(&self.bodies[i]));
                    body_links.push(&frame.name);
                }
                Some(i) => {
                    joints.push(fixed(
                        &mut names,
                        body_links[i],
                        &frame.name,
                        &frame.placement,
                    ));
                }
            }
            links.push(LinkSpec {
                name: frame.name.clone(),
                inertial,
            });
        }
        RobotSpec {
            name: self.name.clone(),
            base: base.name.clone(),
            tip: self.frames[self.ee].name.clone(),
            links,
            joints,
        }
    }

    /// Joint `i` as a revolute joint (continuous when unbounded both ways) from `parent` to
    /// `child`, at `origin` in the parent link's frame.
    fn joint_spec(&self, i: usize, parent: &str, child: &str, origin: &Pose) -> JointSpec {
        let l = &self.limits[i];
        let continuous = l.lower == f64::NEG_INFINITY && l.upper == f64::INFINITY;
        // A continuous joint's bounds are ignored on loading; 0 keeps the spec writable as JSON.
        let (kind, lower, upper) = if continuous {
            (JointKind::Continuous, 0.0, 0.0)
        } else {
            (JointKind::Revolute, l.lower, l.upper)
        };
        let (xyz, rpy) = origin.to_xyz_rpy();
        JointSpec {
            name: self.joint_names[i].clone(),
            kind,
            parent: parent.to_string(),
            child: child.to_string(),
            xyz,
            rpy,
            axis: self.axes[i].into(),
            limit: Some(LimitSpec {
                lower,
                upper,
                velocity: l.velocity,
                effort: l.effort,
                acceleration: l.acceleration,
            }),
        }
    }
}

/// A body's inertia as a link's `<inertial>`: frame at the centre of mass, axes of the body
/// frame, so that the tensor (about the centre of mass) is written as it is. The tensor is
/// symmetrised (rotations leave it asymmetric by rounding) and its upper triangle written.
fn inertial_spec(b: &Inertia) -> InertialSpec {
    let i = &b.inertia;
    let sym = |r: usize, c: usize| 0.5 * (i[(r, c)] + i[(c, r)]);
    InertialSpec {
        mass: b.mass,
        xyz: b.com.into(),
        rpy: [0.0; 3],
        inertia: [
            i[(0, 0)],
            sym(0, 1),
            sym(0, 2),
            i[(1, 1)],
            sym(1, 2),
            i[(2, 2)],
        ],
    }
}

/// Joint names in use, so that each fixed joint gets one no other joint has.
struct JointNames(HashSet<String>);

impl JointNames {
    /// `child` (URDF names joints and links apart, so a link's name is free as a joint name
    /// unless a joint already has it), else `child` with `_fixed` appended until it is free.
    fn fresh(&mut self, child: &str) -> String {
        let mut name = child.to_string();
        while self.0.contains(&name) {
            name.push_str("_fixed");
        }
        self.0.insert(name.clone());
        name
    }
}
