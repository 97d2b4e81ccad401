//! Robot model: serial-chain kinematics and rigid-body dynamics in f64.
//!
//! A [`Model`] is an immutable fixed-base serial chain — fixed placements, revolute joints,
//! lumped body inertias, named frames, limits, gravity and an optional payload. It comes from a
//! built-in arm ([`Model::baxter_left`], [`Model::sawyer_right`], or by name with
//! [`Model::built_in`]), from any URDF ([`Model::from_urdf_file`]) or from Foresight's own TOML
//! format ([`RobotSpec`]); all of them go through one builder, and [`Model::spec`] writes a
//! model back as a [`RobotSpec`] that builds it again. A [`Data`] is the matching
//! scratch space: the algorithms ([`fk`], [`jacobian`], [`rnea`], [`gravity`], [`nle`],
//! [`crba`], [`aba`]) write into it and return views, so nothing allocates after [`Data::new`]
//! (the mass matrix after the first [`crba`]). [`ik`] solves inverse kinematics by damped least
//! squares in an [`IkWorkspace`]. Units: rad, rad/s, rad/s², N m, m, kg.
//!
//! The split and the conventions follow Pinocchio, and the tests check every algorithm against
//! Pinocchio 4.1.0 on Baxter and Sawyer (`tests/fixtures/pinocchio/*_vectors.json`).
//!
//! Why hand-written rather than a crate: the plant needs a true model and a deliberately
//! perturbed internal copy, gravity it can set, and a payload whose mass *and* inertia change
//! at run time. The best Rust candidate (dynibo) fixes g in a constant, loads models only from
//! URDF files, and cannot change a payload's inertia at run time; the others we measured give
//! wrong torques or turn joint limits into springs. About 500 lines of spatial algebra on
//! nalgebra avoid all of that.
//!
//! Chain extraction: the chain is the path base → tip. Fixed joints are folded away; links
//! hanging off a moving body (fixed children, or branches whose joints are locked at 0) move
//! with it and their inertia is merged into it; continuous joints are revolute joints with
//! infinite position limits; prismatic, planar, floating and spherical joints on the chain are
//! rejected with [`RobotError::UnsupportedJoint`]. A description must be a tree (a closed loop
//! is [`RobotError::Loop`]) whose numbers are finite and physically plausible in size. A
//! link's inertia that is positive semi-definite but physically implausible, as vendors'
//! placeholders are, is used as Pinocchio uses it and reported in [`Model::warnings`].

mod aba;
mod build;
mod checks;
mod data;
mod dynamics;
mod energy;
mod error;
mod export;
mod ik;
mod inertia;
mod kinematics;
mod model;
mod nesting;
mod spatial;
mod spec;
mod urdf;
mod warning;

pub use aba::aba;
pub use build::MAX_URDF_BYTES;
pub use data::Data;
pub use dynamics::{crba, gravity, nle, rnea};
pub use energy::{kinetic_energy, potential_energy};
pub use error::RobotError;
pub use ik::{ik, IkOptions, IkSolution, IkTarget, IkWorkspace};
pub use inertia::{Inertia, Payload};
pub use kinematics::{fk, jacobian};
pub use model::{FrameId, JointLimit, Model, DEFAULT_GRAVITY};
pub use spec::{InertialSpec, JointKind, JointSpec, LimitSpec, LinkSpec, RobotSpec};
pub use warning::LoadWarning;
