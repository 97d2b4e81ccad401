//! The numeric checks of a description, before anything is built from it: every number finite
//! (limits may be infinite), no negative speed, torque or acceleration limit, and lengths,
//! masses and inertias inside a physical range. The ranges are far beyond any arm, yet small
//! enough that products of lengths, masses and the rates the CLI accepts stay finite, so that no
//! algorithm turns a model that loaded into ∞ or NaN.

use crate::error::RobotError;
use crate::inertia::Inertia;
use crate::spatial::Pose;
use crate::spec::{InertialSpec, JointSpec};
use nalgebra::{Matrix3, Vector3};

/// Largest length a description may give (joint origins, centres of mass), m.
const MAX_LENGTH: f64 = 1e3;
/// Largest mass of one link, kg.
const MAX_MASS: f64 = 1e6;
/// Largest entry of one link's inertia tensor, kg m² (the largest mass at the largest length).
const MAX_INERTIA: f64 = MAX_MASS * MAX_LENGTH * MAX_LENGTH;

/// The first value of `values` that is NaN (or infinite unless `infinite_ok`), as an error.
fn finite(
    owner: &dyn Fn() -> String,
    field: &'static str,
    values: &[f64],
    infinite_ok: bool,
) -> Result<(), RobotError> {
    match values
        .iter()
        .find(|v| v.is_nan() || (v.is_infinite() && !infinite_ok))
    {
        Some(&value) => Err(RobotError::NonFinite {
            owner: owner(),
            field,
            value,
        }),
        None => Ok(()),
    }
}

/// The first value of `values` beyond ±`max` (in `unit`), as an error.
fn within(
    owner: &dyn Fn() -> String,
    field: &'static str,
    values: &[f64],
    max: f64,
    unit: &'static str,
) -> Result<(), RobotError> {
    match values.iter().find(|v| v.abs() > max) {
        Some(&value) => Err(RobotError::OutOfRange {
            owner: owner(),
            field,
            value,
            max,
            unit,
        }),
        None => Ok(()),
    }
}

/// A joint's origin, axis and limits.
pub(crate) fn check_joint(joint: &JointSpec) -> Result<(), RobotError> {
    let owner = || format!("joint `{}`", joint.name);
    finite(&owner, "origin xyz", &joint.xyz, false)?;
    within(&owner, "origin xyz", &joint.xyz, MAX_LENGTH, "m")?;
    finite(&owner, "origin rpy", &joint.rpy, false)?;
    finite(&owner, "axis", &joint.axis, false)?;
    let Some(limit) = joint.limit else {
        return Ok(());
    };
    finite(
        &owner,
        "limit lower/upper",
        &[limit.lower, limit.upper],
        true,
    )?;
    let rates = [
        ("velocity", "limit velocity", Some(limit.velocity)),
        ("effort", "limit effort", Some(limit.effort)),
        ("acceleration", "limit acceleration", limit.acceleration),
    ];
    for (field, label, value) in rates {
        let Some(value) = value else { continue };
        finite(&owner, label, &[value], true)?;
        if value < 0.0 {
            return Err(RobotError::NegativeLimit {
                joint: joint.name.clone(),
                field,
                value,
            });
        }
    }
    Ok(())
}

/// A link's `<inertial>` → its inertia in the link frame, and why it is implausible if it is
/// (see [`Inertia::plausibility`]).
pub(crate) fn inertia_of(
    spec: &InertialSpec,
    owner: &str,
) -> Result<(Inertia, Option<String>), RobotError> {
    let name = || owner.to_string();
    finite(&name, "inertial origin xyz", &spec.xyz, false)?;
    within(&name, "inertial origin xyz", &spec.xyz, MAX_LENGTH, "m")?;
    finite(&name, "inertial origin rpy", &spec.rpy, false)?;
    finite(&name, "mass", &[spec.mass], false)?;
    within(&name, "mass", &[spec.mass], MAX_MASS, "kg")?;
    finite(&name, "inertia", &spec.inertia, false)?;
    within(&name, "inertia", &spec.inertia, MAX_INERTIA, "kg m²")?;
    let [ixx, ixy, ixz, iyy, iyz, izz] = spec.inertia;
    let local = Inertia {
        mass: spec.mass,
        com: Vector3::zeros(),
        inertia: Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
    };
    let implausible = local.plausibility(owner)?;
    Ok((
        local.transformed(&Pose::from_xyz_rpy(spec.xyz, spec.rpy)),
        implausible,
    ))
}
