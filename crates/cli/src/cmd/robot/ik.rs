//! `foresight robot ik`: joint angles (rad) that put the end effector of a built-in arm or a
//! URDF chain at a Cartesian position (m, base frame) and optionally an orientation (URDF
//! roll-pitch-yaw, rad), by damped least squares within the joint limits ([`robot::ik`]).
//! Prints q, the pose it reaches and the residual errors; `--json` prints one JSON object.

use super::{describe, finite, load, parse, pose_text, row, Flag, ModelArgs, RobotCmdError, Q};
use nalgebra::{UnitQuaternion, Vector3};
use robot::{fk, Data, IkOptions, IkTarget, IkWorkspace};
use serde_json::json;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    robot: ModelArgs,
    /// Target position of the end-effector frame in the base frame, m: x,y,z.
    #[arg(long, allow_hyphen_values = true)]
    xyz: String,
    /// Target orientation, URDF fixed-axis roll,pitch,yaw in rad (default: any orientation).
    #[arg(long, allow_hyphen_values = true)]
    rpy: Option<String>,
    /// Start configuration, rad, comma-separated (default: the middle of each joint's limits,
    /// 0 for a joint without limits).
    #[arg(long, allow_hyphen_values = true)]
    q0: Option<String>,
    /// Position tolerance, m.
    #[arg(long, default_value_t = 1e-6)]
    tolerance: f64,
    /// Orientation tolerance, rad.
    #[arg(long, default_value_t = 1e-6)]
    angle_tolerance: f64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// Positions within ±1 km, angles within ±1000 rad.
const XYZ: Flag = Flag {
    name: "xyz",
    max: 1e3,
    unit: "m",
};
const RPY: Flag = Flag {
    name: "rpy",
    max: 1e3,
    unit: "rad",
};
const Q0: Flag = Flag { name: "q0", ..Q };

pub fn run(args: &Args) -> Result<(), RobotCmdError> {
    let model = load(&args.robot)?;
    let xyz = parse(XYZ, &Some(args.xyz.clone()), 3)?.expect("given");
    let rpy = parse(RPY, &args.rpy, 3)?;
    let q0 = parse(Q0, &args.q0, model.nq())?.unwrap_or_else(|| {
        model
            .limits()
            .iter()
            .map(|l| match (l.lower.is_finite(), l.upper.is_finite()) {
                (true, true) => 0.5 * (l.lower + l.upper),
                _ => 0.0_f64.clamp(l.lower, l.upper),
            })
            .collect()
    });
    let target = IkTarget {
        position: Vector3::new(xyz[0], xyz[1], xyz[2]),
        orientation: rpy
            .as_ref()
            .map(|r| UnitQuaternion::from_euler_angles(r[0], r[1], r[2])),
    };
    let options = IkOptions {
        position_tolerance: args.tolerance,
        orientation_tolerance: args.angle_tolerance,
        ..IkOptions::default()
    };
    let mut ws = IkWorkspace::new(&model);
    let solution = robot::ik(&model, &mut ws, &target, &q0, &options)?;
    finite("the IK solution", solution.q)?;
    let q = solution.q.to_vec();
    let mut data = Data::new(&model);
    fk(&model, &mut data, &q)?;
    let pose = data.frame(model.ee_frame()).to_homogeneous();
    let position = [0, 1, 2].map(|i| pose[(i, 3)]);
    let rotation = [0, 1, 2].map(|i| [0, 1, 2].map(|j| pose[(i, j)]));
    if args.json {
        let out = json!({
            "model": model.name(),
            "joints": model.joint_names(),
            "target": { "position": xyz, "rpy": rpy },
            "q": q,
            "fk": { "frame": model.frame_name(model.ee_frame()), "position": position, "rotation": rotation },
            "position_error": solution.position_error,
            "orientation_error": solution.orientation_error,
            "iterations": solution.iterations,
            "attempts": solution.attempts,
        });
        println!("{out}");
    } else {
        let mut s = describe(&model, &q);
        s += &format!("\nq rad\n  {}\n", row(&q));
        s += &format!(
            "\nframe `{}` in base at q\n",
            model.frame_name(model.ee_frame())
        );
        s += &pose_text(&position, &rotation);
        let angle = match rpy {
            Some(_) => format!(" and {:.2e} rad", solution.orientation_error),
            None => " (orientation free)".to_string(),
        };
        s += &format!(
            "\nreached the target to {:.2e} m{angle} in {} steps ({} start{})\n",
            solution.position_error,
            solution.iterations,
            solution.attempts,
            if solution.attempts == 1 { "" } else { "s" }
        );
        print!("{s}");
    }
    Ok(())
}
