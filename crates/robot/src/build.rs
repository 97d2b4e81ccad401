//! Turns a [`RobotSpec`] (a tree of links and joints) into a [`Model`] (a serial chain).
//!
//! The chain is the unique path from the base link to the tip link. Fixed joints on it are
//! folded into the placement of the next moving joint. Links hanging off a moving body —
//! through fixed joints, or through joints off the chain, which are locked at 0 as in
//! Pinocchio's reduced model — move rigidly with it: their inertia is merged into the body and
//! their frames are kept. Links hanging off the static part before the first joint cannot
//! affect the dynamics of a fixed-base arm and are dropped.
//!
//! The public constructors of [`Model`] (built-in arms, specs, URDF) live here, next to the
//! builder they call.

use crate::error::RobotError;
use crate::inertia::Inertia;
use crate::model::{body_owner, Frame, JointLimit, Model, DEFAULT_GRAVITY};
use crate::spatial::Pose;
use crate::spec::{InertialSpec, JointKind, JointSpec, RobotSpec};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use std::path::Path;
use std::sync::OnceLock;

/// Link/joint connectivity of a spec, checked.
struct Tree<'a> {
    spec: &'a RobotSpec,
    link_index: HashMap<&'a str, usize>,
    /// Joint whose child each link is.
    parent_joint: Vec<Option<usize>>,
    /// Joints whose parent each link is.
    child_joints: Vec<Vec<usize>>,
    /// Inertia of each link in its own frame.
    link_inertia: Vec<Inertia>,
}

pub(crate) fn build(spec: &RobotSpec) -> Result<Model, RobotError> {
    let tree = Tree::new(spec)?;
    let path = tree.path()?;
    let mut chain = Chain::default();
    let mut owner: Option<usize> = None;
    let mut pose = Pose::IDENTITY; // current link in the owner's frame (or the base)
    chain.frames.push(Frame {
        name: spec.base.clone(),
        body: None,
        placement: Pose::IDENTITY,
    });
    for &j in &path {
        let joint = &spec.joints[j];
        let origin = Pose::from_xyz_rpy(joint.xyz, joint.rpy);
        let child = tree.link_index[joint.child.as_str()];
        match joint.kind {
            JointKind::Fixed => pose = pose.compose(&origin),
            JointKind::Revolute | JointKind::Continuous => {
                chain.add_joint(joint, pose.compose(&origin))?;
                owner = Some(chain.bodies.len() - 1);
                pose = Pose::IDENTITY;
            }
            other => {
                return Err(RobotError::UnsupportedJoint {
                    joint: joint.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                })
            }
        }
        chain.attach(&tree, child, owner, pose, &path);
    }
    if chain.bodies.is_empty() {
        return Err(RobotError::NoJoints {
            base: spec.base.clone(),
            tip: spec.tip.clone(),
        });
    }
    for ((body, name), axis) in chain.bodies.iter().zip(&chain.joint_names).zip(&chain.axes) {
        body.validate_body(&body_owner(name), axis)?;
    }
    let ee = chain
        .frames
        .iter()
        .position(|f| f.name == spec.tip)
        .expect("the tip link ends the path");
    Ok(Model {
        name: spec.name.clone(),
        inertias: chain.bodies.clone(),
        joint_names: chain.joint_names,
        limits: chain.limits,
        placements: chain.placements,
        axes: chain.axes,
        bodies: chain.bodies,
        frames: chain.frames,
        ee,
        gravity: DEFAULT_GRAVITY,
        payload: None,
    })
}

/// The chain as it is assembled, base to tip.
#[derive(Default)]
struct Chain {
    joint_names: Vec<String>,
    limits: Vec<JointLimit>,
    placements: Vec<Pose>,
    axes: Vec<Vector3<f64>>,
    bodies: Vec<Inertia>,
    frames: Vec<Frame>,
}

impl Chain {
    fn add_joint(&mut self, joint: &JointSpec, placement: Pose) -> Result<(), RobotError> {
        let axis = Vector3::from(joint.axis);
        let norm = axis.norm();
        if norm <= f64::EPSILON {
            return Err(RobotError::ZeroAxis {
                joint: joint.name.clone(),
            });
        }
        let l = joint.limit.unwrap_or_default();
        let limit = match joint.kind {
            JointKind::Continuous => JointLimit {
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
                velocity: l.velocity,
                effort: l.effort,
                acceleration: None,
            },
            _ => JointLimit {
                lower: l.lower,
                upper: l.upper,
                velocity: l.velocity,
                effort: l.effort,
                acceleration: None,
            },
        };
        if limit.lower > limit.upper {
            return Err(RobotError::Limit {
                joint: joint.name.clone(),
                lower: limit.lower,
                upper: limit.upper,
            });
        }
        self.joint_names.push(joint.name.clone());
        self.limits.push(limit);
        self.placements.push(placement);
        self.axes.push(axis / norm);
        self.bodies.push(Inertia::zero());
        Ok(())
    }

    /// Adds `link` (at `pose` in its owner body) and, recursively, everything hanging off it
    /// that is not on `path`. Static links (no owner) keep only their own frame.
    fn attach(
        &mut self,
        tree: &Tree,
        link: usize,
        owner: Option<usize>,
        pose: Pose,
        path: &[usize],
    ) {
        self.frames.push(Frame {
            name: tree.spec.links[link].name.clone(),
            body: owner,
            placement: pose,
        });
        let Some(body) = owner else { return };
        self.bodies[body] = self.bodies[body].combined(&tree.link_inertia[link].transformed(&pose));
        for &j in &tree.child_joints[link] {
            if path.contains(&j) {
                continue;
            }
            let joint = &tree.spec.joints[j];
            let child = tree.link_index[joint.child.as_str()];
            let at = pose.compose(&Pose::from_xyz_rpy(joint.xyz, joint.rpy));
            self.attach(tree, child, owner, at, path);
        }
    }
}

impl<'a> Tree<'a> {
    fn new(spec: &'a RobotSpec) -> Result<Tree<'a>, RobotError> {
        let mut link_index = HashMap::new();
        let mut link_inertia = Vec::with_capacity(spec.links.len());
        for (i, link) in spec.links.iter().enumerate() {
            if link_index.insert(link.name.as_str(), i).is_some() {
                return Err(RobotError::DuplicateLink(link.name.clone()));
            }
            link_inertia.push(match &link.inertial {
                Some(inertial) => inertia_of(inertial, &format!("link `{}`", link.name))?,
                None => Inertia::zero(),
            });
        }
        let mut parent_joint = vec![None; spec.links.len()];
        let mut child_joints = vec![Vec::new(); spec.links.len()];
        let mut joint_names = HashMap::new();
        for (j, joint) in spec.joints.iter().enumerate() {
            if joint_names.insert(joint.name.as_str(), j).is_some() {
                return Err(RobotError::DuplicateJoint(joint.name.clone()));
            }
            check_joint_numbers(joint)?;
            let find = |link: &str, role| {
                link_index
                    .get(link)
                    .copied()
                    .ok_or_else(|| RobotError::UnknownLink {
                        joint: joint.name.clone(),
                        link: link.to_string(),
                        role,
                    })
            };
            let parent = find(&joint.parent, "parent")?;
            let child = find(&joint.child, "child")?;
            if let Some(first) = parent_joint[child].replace(j) {
                return Err(RobotError::Branching {
                    link: joint.child.clone(),
                    first: spec.joints[first].name.clone(),
                    second: joint.name.clone(),
                });
            }
            child_joints[parent].push(j);
        }
        for (role, link) in [("base", &spec.base), ("tip", &spec.tip)] {
            if !link_index.contains_key(link.as_str()) {
                return Err(RobotError::MissingLink {
                    role,
                    link: link.clone(),
                });
            }
        }
        Ok(Tree {
            spec,
            link_index,
            parent_joint,
            child_joints,
            link_inertia,
        })
    }

    /// Joints from base to tip.
    fn path(&self) -> Result<Vec<usize>, RobotError> {
        let base = self.link_index[self.spec.base.as_str()];
        let mut link = self.link_index[self.spec.tip.as_str()];
        let mut path = Vec::new();
        while link != base {
            let broken = || RobotError::BrokenChain {
                base: self.spec.base.clone(),
                tip: self.spec.tip.clone(),
                root: self.spec.links[link].name.clone(),
            };
            // A walk longer than the joint count has entered a cycle.
            let j = self.parent_joint[link].filter(|_| path.len() < self.spec.joints.len());
            let j = j.ok_or_else(broken)?;
            path.push(j);
            link = self.link_index[self.spec.joints[j].parent.as_str()];
        }
        path.reverse();
        Ok(path)
    }
}

fn check_joint_numbers(joint: &JointSpec) -> Result<(), RobotError> {
    let owner = || format!("joint `{}`", joint.name);
    let limit = joint.limit.unwrap_or_default();
    let fields: [(&'static str, &[f64]); 5] = [
        ("origin xyz", &joint.xyz),
        ("origin rpy", &joint.rpy),
        ("axis", &joint.axis),
        ("limit lower/upper", &[limit.lower, limit.upper]),
        ("limit velocity/effort", &[limit.velocity, limit.effort]),
    ];
    for (field, values) in fields {
        if let Some(&value) = values.iter().find(|v| v.is_nan()) {
            return Err(RobotError::NonFinite {
                owner: owner(),
                field,
                value,
            });
        }
        let infinite_ok = field == "limit lower/upper" || field == "limit velocity/effort";
        if let Some(&value) = values.iter().find(|v| v.is_infinite() && !infinite_ok) {
            return Err(RobotError::NonFinite {
                owner: owner(),
                field,
                value,
            });
        }
    }
    Ok(())
}

/// URDF inertial → inertia in the link frame, checked.
fn inertia_of(spec: &InertialSpec, owner: &str) -> Result<Inertia, RobotError> {
    for (field, values) in [
        ("inertial origin xyz", &spec.xyz),
        ("inertial origin rpy", &spec.rpy),
    ] {
        if let Some(&value) = values.iter().find(|v| !v.is_finite()) {
            return Err(RobotError::NonFinite {
                owner: owner.to_string(),
                field,
                value,
            });
        }
    }
    let [ixx, ixy, ixz, iyy, iyz, izz] = spec.inertia;
    let tensor = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    let local = Inertia {
        mass: spec.mass,
        com: Vector3::zeros(),
        inertia: tensor,
    };
    local.validate(owner)?;
    Ok(local.transformed(&Pose::from_xyz_rpy(spec.xyz, spec.rpy)))
}

const BAXTER_LEFT: &str = include_str!("../models/baxter_left.toml");

impl Model {
    /// The built-in Baxter left arm, `base` → `left_gripper` (7 joints, s0 … w2), with the
    /// numbers of `baxter.urdf` 1.2.0 (`models/baxter_left.toml`).
    /// Parsed once per process, then cloned.
    pub fn baxter_left() -> Model {
        static BUILT: OnceLock<Model> = OnceLock::new();
        BUILT
            .get_or_init(|| {
                let spec = RobotSpec::from_toml_str(BAXTER_LEFT, "models/baxter_left.toml")
                    .expect("built-in Baxter description parses (checked by tests)");
                build(&spec).expect("built-in Baxter description is valid (checked by tests)")
            })
            .clone()
    }

    /// A model from a description in Foresight's own format.
    pub fn from_spec(spec: &RobotSpec) -> Result<Model, RobotError> {
        build(spec)
    }

    /// The chain `base` → `tip` of a URDF file.
    pub fn from_urdf_file(path: &Path, base: &str, tip: &str) -> Result<Model, RobotError> {
        let xml = std::fs::read_to_string(path).map_err(|source| RobotError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let spec = crate::urdf::spec_from_urdf(&xml, &path.display().to_string(), base, tip)?;
        build(&spec)
    }

    /// The chain `base` → `tip` of a URDF document.
    pub fn from_urdf_str(xml: &str, base: &str, tip: &str) -> Result<Model, RobotError> {
        build(&crate::urdf::spec_from_urdf(xml, "<string>", base, tip)?)
    }
}
