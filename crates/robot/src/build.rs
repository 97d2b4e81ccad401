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

use crate::checks::{check_joint, inertia_of};
use crate::error::RobotError;
use crate::inertia::Inertia;
use crate::model::{body_owner, Frame, JointLimit, Model, DEFAULT_GRAVITY};
use crate::spatial::Pose;
use crate::spec::{JointKind, JointSpec, RobotSpec};
use crate::warning::LoadWarning;
use nalgebra::Vector3;
use std::collections::HashMap;
use std::io::Read;
use std::path::Path;
use std::sync::OnceLock;

/// Link/joint connectivity of a spec, checked: names unique, every link the child of at most
/// one joint, no closed loop.
struct Tree<'a> {
    spec: &'a RobotSpec,
    link_index: HashMap<&'a str, usize>,
    /// Joint whose child each link is.
    parent_joint: Vec<Option<usize>>,
    /// Joints whose parent each link is.
    child_joints: Vec<Vec<usize>>,
    /// Inertia of each link in its own frame, and why it is implausible if it is.
    link_inertia: Vec<(Inertia, Option<String>)>,
}

pub(crate) fn build(spec: &RobotSpec) -> Result<Model, RobotError> {
    let tree = Tree::new(spec)?;
    let path = tree.path()?;
    let mut on_path = vec![false; spec.joints.len()];
    for &j in &path {
        on_path[j] = true;
    }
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
        chain.attach(&tree, child, owner, pose, &on_path);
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
        warnings: chain.warnings,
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
    warnings: Vec<LoadWarning>,
}

impl Chain {
    fn add_joint(&mut self, joint: &JointSpec, placement: Pose) -> Result<(), RobotError> {
        // Scaled first, so that a huge but finite axis cannot overflow the norm.
        let axis = Vector3::from(joint.axis);
        let scale = axis.amax();
        if scale <= f64::EPSILON {
            return Err(RobotError::ZeroAxis {
                joint: joint.name.clone(),
            });
        }
        let l = joint.limit.unwrap_or_default();
        let (lower, upper) = match joint.kind {
            JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
            _ => (l.lower, l.upper),
        };
        if lower > upper {
            return Err(RobotError::Limit {
                joint: joint.name.clone(),
                lower,
                upper,
            });
        }
        self.joint_names.push(joint.name.clone());
        self.limits.push(JointLimit {
            lower,
            upper,
            velocity: l.velocity,
            effort: l.effort,
            acceleration: l.acceleration.filter(|a| a.is_finite()),
        });
        self.placements.push(placement);
        self.axes.push((axis / scale).normalize());
        self.bodies.push(Inertia::zero());
        Ok(())
    }

    /// Adds `link` (at `pose` in its owner body) and everything hanging off it through joints
    /// not on the path (`on_path[j]`), depth first with an explicit stack, so that a long
    /// hanging chain cannot overflow the call stack. Static links (no owner) keep only their
    /// own frame. A hanging link with an implausible inertia adds a warning.
    fn attach(
        &mut self,
        tree: &Tree,
        link: usize,
        owner: Option<usize>,
        pose: Pose,
        on_path: &[bool],
    ) {
        let mut stack = vec![(link, pose)];
        while let Some((link, pose)) = stack.pop() {
            self.frames.push(Frame {
                name: tree.spec.links[link].name.clone(),
                body: owner,
                placement: pose,
            });
            let Some(body) = owner else { return };
            let (inertia, implausible) = &tree.link_inertia[link];
            self.bodies[body] = self.bodies[body].combined(&inertia.transformed(&pose));
            if let Some(reason) = implausible {
                self.warnings.push(LoadWarning::ImplausibleInertia {
                    link: tree.spec.links[link].name.clone(),
                    joint: self.joint_names[body].clone(),
                    reason: reason.clone(),
                });
            }
            // Reversed, so that children come off the stack in the description's order.
            for &j in tree.child_joints[link].iter().rev() {
                if on_path[j] {
                    continue;
                }
                let joint = &tree.spec.joints[j];
                let child = tree.link_index[joint.child.as_str()];
                stack.push((
                    child,
                    pose.compose(&Pose::from_xyz_rpy(joint.xyz, joint.rpy)),
                ));
            }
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
                None => (Inertia::zero(), None),
            });
        }
        let mut parent_joint = vec![None; spec.links.len()];
        let mut child_joints = vec![Vec::new(); spec.links.len()];
        let mut joint_names = HashMap::new();
        for (j, joint) in spec.joints.iter().enumerate() {
            if joint_names.insert(joint.name.as_str(), j).is_some() {
                return Err(RobotError::DuplicateJoint(joint.name.clone()));
            }
            check_joint(joint)?;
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
        let tree = Tree {
            spec,
            link_index,
            parent_joint,
            child_joints,
            link_inertia,
        };
        tree.refuse_loops()?;
        Ok(tree)
    }

    /// The parent link of `link`, if it has one.
    fn parent(&self, link: usize) -> Option<usize> {
        self.parent_joint[link].map(|j| self.link_index[self.spec.joints[j].parent.as_str()])
    }

    /// Every link has at most one parent joint, so the description is a tree unless walking up
    /// from some link comes back to a link of the same walk. Each link is walked once: O(n).
    fn refuse_loops(&self) -> Result<(), RobotError> {
        const UNSEEN: usize = usize::MAX;
        // The walk that first reached each link.
        let mut walk = vec![UNSEEN; self.spec.links.len()];
        for start in 0..walk.len() {
            let mut link = start;
            while walk[link] == UNSEEN {
                walk[link] = start;
                match self.parent(link) {
                    Some(parent) => link = parent,
                    None => break,
                }
            }
            if walk[link] == start && self.parent(link).is_some() {
                return Err(RobotError::Loop {
                    link: self.spec.links[link].name.clone(),
                });
            }
        }
        Ok(())
    }

    /// Joints from base to tip. The tree has no loop, so the walk up from the tip ends.
    fn path(&self) -> Result<Vec<usize>, RobotError> {
        let base = self.link_index[self.spec.base.as_str()];
        let mut link = self.link_index[self.spec.tip.as_str()];
        let mut path = Vec::new();
        while link != base {
            let j = self.parent_joint[link].ok_or_else(|| RobotError::BrokenChain {
                base: self.spec.base.clone(),
                tip: self.spec.tip.clone(),
                root: self.spec.links[link].name.clone(),
            })?;
            path.push(j);
            link = self.link_index[self.spec.joints[j].parent.as_str()];
        }
        path.reverse();
        Ok(path)
    }
}

/// Largest URDF file [`Model::from_urdf_file`] reads, bytes (64 MiB; Baxter's is 52 kB, a
/// 10,000-joint chain about 3 MB).
pub const MAX_URDF_BYTES: u64 = 64 << 20;

/// The built-in arms: name, description file (path for errors), its text.
const BUILT_IN: [(&str, &str, &str); 2] = [
    (
        "baxter_left",
        "models/baxter_left.toml",
        include_str!("../models/baxter_left.toml"),
    ),
    (
        "sawyer_right",
        "models/sawyer_right.toml",
        include_str!("../models/sawyer_right.toml"),
    ),
];

/// Built-in arm `index` of [`BUILT_IN`], parsed once per process, then cloned.
fn built_in(index: usize) -> Model {
    static BUILT: [OnceLock<Model>; BUILT_IN.len()] = [const { OnceLock::new() }; BUILT_IN.len()];
    BUILT[index]
        .get_or_init(|| {
            let (_, origin, text) = BUILT_IN[index];
            let spec = RobotSpec::from_toml_str(text, origin)
                .expect("built-in description parses (checked by tests)");
            build(&spec).expect("built-in description is valid (checked by tests)")
        })
        .clone()
}

impl Model {
    /// The names [`Model::built_in`] knows: `baxter_left`, `sawyer_right`.
    pub const BUILT_IN: [&'static str; BUILT_IN.len()] = [BUILT_IN[0].0, BUILT_IN[1].0];

    /// A built-in arm by name (one of [`Model::BUILT_IN`]), or `None`.
    pub fn built_in(name: &str) -> Option<Model> {
        BUILT_IN
            .iter()
            .position(|(known, _, _)| *known == name)
            .map(built_in)
    }

    /// The built-in Baxter left arm, `base` → `left_gripper` (7 joints, s0 … w2), with the
    /// numbers of `baxter.urdf` 1.2.0 (`models/baxter_left.toml`). No acceleration limits:
    /// shared/robots/BAXTER.md found no source for them.
    pub fn baxter_left() -> Model {
        built_in(0)
    }

    /// The built-in Sawyer right arm, `base` → `right_hand` (7 joints, right_j0 … right_j6),
    /// with the numbers of the official `sawyer.urdf` (sawyer_robot @ d1ef3d0) and the
    /// acceleration limits of shared/robots/SAWYER.md (`models/sawyer_right.toml`, made by
    /// `models/generate_sawyer.py`). The URDF's four placeholder inertials are kept, so that
    /// the model is Pinocchio's; [`Model::warnings`] names them.
    pub fn sawyer_right() -> Model {
        built_in(1)
    }

    /// A model from a description in Foresight's own format.
    pub fn from_spec(spec: &RobotSpec) -> Result<Model, RobotError> {
        build(spec)
    }

    /// The chain `base` → `tip` of a URDF file (at most [`crate::MAX_URDF_BYTES`], read no
    /// further than that, so a huge file or an endless pipe is refused without filling memory).
    /// Errors in the description come wrapped in [`RobotError::InFile`].
    pub fn from_urdf_file(path: &Path, base: &str, tip: &str) -> Result<Model, RobotError> {
        let io = |source| RobotError::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut xml = String::new();
        std::fs::File::open(path)
            .map_err(io)?
            .take(MAX_URDF_BYTES + 1)
            .read_to_string(&mut xml)
            .map_err(io)?;
        if xml.len() as u64 > MAX_URDF_BYTES {
            return Err(RobotError::TooLarge {
                path: path.to_path_buf(),
                limit: MAX_URDF_BYTES,
            });
        }
        let spec = crate::urdf::spec_from_urdf(&xml, &path.display().to_string(), base, tip)?;
        build(&spec).map_err(|source| RobotError::InFile {
            path: path.to_path_buf(),
            source: Box::new(source),
        })
    }

    /// The chain `base` → `tip` of a URDF document.
    pub fn from_urdf_str(xml: &str, base: &str, tip: &str) -> Result<Model, RobotError> {
        build(&crate::urdf::spec_from_urdf(xml, "<string>", base, tip)?)
    }
}
