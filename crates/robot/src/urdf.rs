//! URDF → [`RobotSpec`]. Only what the dynamics needs is kept: link inertials, joint types,
//! origins, axes and limits (acceleration too, from URDF 1.2). Visuals, collisions, Gazebo tags
//! (`<gravity>`, damping) and transmissions are ignored, as Pinocchio ignores them. The text
//! is checked for its nesting depth first (see [`crate::nesting`]), then parsed by urdf-rs.

use crate::error::RobotError;
use crate::nesting::{too_deep, MAX_DEPTH};
use crate::spec::{InertialSpec, JointKind, JointSpec, LimitSpec, LinkSpec, RobotSpec};

/// Parses URDF text; `origin` names the source (a path or `<string>`) in errors.
pub(crate) fn spec_from_urdf(
    xml: &str,
    origin: &str,
    base: &str,
    tip: &str,
) -> Result<RobotSpec, RobotError> {
    if let Some(line) = too_deep(xml, MAX_DEPTH) {
        return Err(RobotError::TooDeep {
            origin: origin.to_string(),
            limit: MAX_DEPTH,
            line,
        });
    }
    let robot = urdf_rs::read_from_string(xml).map_err(|e| RobotError::Urdf {
        origin: origin.to_string(),
        message: e.to_string(),
    })?;
    let links = robot
        .links
        .iter()
        .map(|l| {
            let i = &l.inertial;
            let t = &i.inertia;
            LinkSpec {
                name: l.name.clone(),
                inertial: Some(InertialSpec {
                    mass: i.mass.value,
                    xyz: i.origin.xyz.0,
                    rpy: i.origin.rpy.0,
                    inertia: [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz],
                }),
            }
        })
        .collect();
    let joints = robot
        .joints
        .iter()
        .map(|j| JointSpec {
            name: j.name.clone(),
            kind: match j.joint_type {
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                urdf_rs::JointType::Fixed => JointKind::Fixed,
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                urdf_rs::JointType::Floating => JointKind::Floating,
                urdf_rs::JointType::Planar => JointKind::Planar,
                urdf_rs::JointType::Spherical => JointKind::Spherical,
            },
            parent: j.parent.link.clone(),
            child: j.child.link.clone(),
            xyz: j.origin.xyz.0,
            rpy: j.origin.rpy.0,
            axis: j.axis.xyz.0,
            limit: Some(LimitSpec {
                lower: j.limit.lower,
                upper: j.limit.upper,
                velocity: j.limit.velocity,
                effort: j.limit.effort,
                // urdf-rs gives +∞ where the file has none (always before URDF 1.2).
                acceleration: Some(j.limit.acceleration).filter(|a| a.is_finite()),
            }),
        })
        .collect();
    Ok(RobotSpec {
        name: robot.name,
        base: base.to_string(),
        tip: tip.to_string(),
        links,
        joints,
    })
}
