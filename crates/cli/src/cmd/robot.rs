//! `foresight robot`: loads a built-in arm or a URDF chain and prints its joints and limits,
//! the pose of a frame and g(q) at a configuration, and when asked M(q) (`--mass-matrix`),
//! RNEA (with `--v`, `--a`) and ABA (with `--v`, `--tau`). `--json` prints one JSON object
//! instead of text. `foresight robot ik` solves inverse kinematics (module [`ik`]).
//! Warnings about the description (e.g. a vendor's placeholder inertia) go to stderr.
//! Units: rad, rad/s, rad/s², N m, m, kg m².

mod ik;

use clap::ValueEnum;
use robot::{aba, crba, fk, gravity, rnea, Data, Model, RobotError};
use serde_json::{json, Value};
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum BuiltIn {
    /// Baxter's left arm, base → left_gripper.
    Baxter,
    /// Sawyer's right arm, base → right_hand.
    Sawyer,
}

impl BuiltIn {
    /// The name of the built-in model in the robot crate.
    fn model_name(self) -> &'static str {
        match self {
            BuiltIn::Baxter => "baxter_left",
            BuiltIn::Sawyer => "sawyer_right",
        }
    }
}

/// Which robot: a built-in arm, or a chain of a URDF file.
#[derive(clap::Args, Debug)]
pub struct ModelArgs {
    /// Built-in model (ignored with --urdf).
    #[arg(value_enum, default_value = "baxter")]
    model: BuiltIn,
    /// Load the chain --base → --tip of this URDF file instead.
    #[arg(long, requires_all = ["base", "tip"])]
    urdf: Option<PathBuf>,
    /// Base link of the URDF chain.
    #[arg(long, requires = "urdf")]
    base: Option<String>,
    /// Tip link of the URDF chain (the end-effector frame).
    #[arg(long, requires = "urdf")]
    tip: Option<String>,
}

#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    action: Option<Action>,
    #[command(flatten)]
    show: ShowArgs,
}

#[derive(clap::Subcommand, Debug)]
enum Action {
    /// Inverse kinematics: joint angles that put the end effector at a Cartesian target.
    Ik(ik::Args),
}

#[derive(clap::Args, Debug)]
struct ShowArgs {
    #[command(flatten)]
    robot: ModelArgs,
    /// Joint positions, rad, comma-separated (default: all zero).
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// Joint velocities, rad/s, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    v: Option<String>,
    /// Joint accelerations, rad/s², comma-separated; prints RNEA torques (needs --v).
    #[arg(long, allow_hyphen_values = true, requires = "v")]
    a: Option<String>,
    /// Joint torques, N m, comma-separated; prints ABA accelerations (needs --v).
    #[arg(long, allow_hyphen_values = true, requires = "v")]
    tau: Option<String>,
    /// Frame whose pose is printed (default: the end-effector frame).
    #[arg(long)]
    frame: Option<String>,
    /// Also print the joint-space mass matrix M(q) (n × n; at most 1000 joints).
    #[arg(long)]
    mass_matrix: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// Most joints `--mass-matrix` accepts: M has n² entries (1000 joints: 10⁶ numbers, about
/// 20 MB of JSON), and printing is all it is for.
const MAX_MASS_MATRIX_JOINTS: usize = 1000;

#[derive(Debug, thiserror::Error)]
pub enum RobotCmdError {
    #[error(transparent)]
    Robot(#[from] RobotError),
    #[error("--{flag}: `{item}` is not a finite number")]
    Number { flag: &'static str, item: String },
    #[error("--{flag}: {value:e} is outside the range ±{max:e} {unit}")]
    Range {
        flag: &'static str,
        value: f64,
        max: f64,
        unit: &'static str,
    },
    #[error("--{flag} has {got} values, {expected} expected")]
    Count {
        flag: &'static str,
        got: usize,
        expected: usize,
    },
    #[error("no frame `{name}`; frames are: {known}")]
    Frame { name: String, known: String },
    #[error("--mass-matrix: the model has {nq} joints, more than the {max} it prints M for")]
    TooManyJoints { nq: usize, max: usize },
    #[error("{what} is not finite ({value}): the inputs are beyond what this model can compute")]
    NotFinite { what: String, value: f64 },
}

/// A vector flag: its name, its physical range and unit.
#[derive(Clone, Copy)]
struct Flag {
    name: &'static str,
    max: f64,
    unit: &'static str,
}

/// The ranges are far beyond any arm (joint angles of ±160 turns, 1000 rad/s, 10⁶ rad/s² and
/// N m), yet keep every product in the dynamics finite.
const Q: Flag = Flag {
    name: "q",
    max: 1e3,
    unit: "rad",
};
const V: Flag = Flag {
    name: "v",
    max: 1e3,
    unit: "rad/s",
};
const A: Flag = Flag {
    name: "a",
    max: 1e6,
    unit: "rad/s²",
};
const TAU: Flag = Flag {
    name: "tau",
    max: 1e6,
    unit: "N m",
};

/// Everything printed, computed once for both output forms.
struct Report {
    model: Model,
    q: Vec<f64>,
    frame: String,
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
    gravity: Vec<f64>,
    mass: Option<Vec<Vec<f64>>>,
    rnea: Option<Vec<f64>>,
    aba: Option<Vec<f64>>,
}

pub fn run(args: &Args) -> Result<(), RobotCmdError> {
    if let Some(Action::Ik(ik)) = &args.action {
        return ik::run(ik);
    }
    let report = compute(&args.show)?;
    if args.show.json {
        println!("{}", to_json(&report));
    } else {
        print!("{}", to_text(&report));
    }
    Ok(())
}

/// The model the arguments name; its load warnings are printed on stderr.
fn load(args: &ModelArgs) -> Result<Model, RobotError> {
    let model = match (&args.urdf, &args.base, &args.tip) {
        (Some(path), Some(base), Some(tip)) => Model::from_urdf_file(path, base, tip)?,
        _ => {
            Model::built_in(args.model.model_name()).expect("every BuiltIn names a built-in model")
        }
    };
    for warning in model.warnings() {
        eprintln!("warning: {warning}");
    }
    Ok(model)
}

/// A comma-separated vector of `n` finite values within `flag`'s range.
fn parse(flag: Flag, text: &Option<String>, n: usize) -> Result<Option<Vec<f64>>, RobotCmdError> {
    let Some(text) = text else { return Ok(None) };
    let values = text
        .split(',')
        .map(|item| {
            let value = item
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| RobotCmdError::Number {
                    flag: flag.name,
                    item: item.to_string(),
                })?;
            if value.abs() > flag.max {
                return Err(RobotCmdError::Range {
                    flag: flag.name,
                    value,
                    max: flag.max,
                    unit: flag.unit,
                });
            }
            Ok(value)
        })
        .collect::<Result<Vec<_>, _>>()?;
    if values.len() != n {
        return Err(RobotCmdError::Count {
            flag: flag.name,
            got: values.len(),
            expected: n,
        });
    }
    Ok(Some(values))
}

/// An error naming `what` if one of `values` is not finite.
fn finite<'a>(what: &str, values: impl IntoIterator<Item = &'a f64>) -> Result<(), RobotCmdError> {
    match values.into_iter().find(|x| !x.is_finite()) {
        Some(&value) => Err(RobotCmdError::NotFinite {
            what: what.to_string(),
            value,
        }),
        None => Ok(()),
    }
}

fn compute(args: &ShowArgs) -> Result<Report, RobotCmdError> {
    let model = load(&args.robot)?;
    let n = model.nq();
    if args.mass_matrix && n > MAX_MASS_MATRIX_JOINTS {
        return Err(RobotCmdError::TooManyJoints {
            nq: n,
            max: MAX_MASS_MATRIX_JOINTS,
        });
    }
    let q = parse(Q, &args.q, n)?.unwrap_or_else(|| vec![0.0; n]);
    let v = parse(V, &args.v, n)?;
    let a = parse(A, &args.a, n)?;
    let tau = parse(TAU, &args.tau, n)?;
    let frame_id = match &args.frame {
        Some(name) => model.frame_id(name).ok_or_else(|| RobotCmdError::Frame {
            name: name.clone(),
            known: frame_names(&model).join(", "),
        })?,
        None => model.ee_frame(),
    };
    let mut data = Data::new(&model);
    fk(&model, &mut data, &q)?;
    let pose = data.frame(frame_id).to_homogeneous();
    finite("the frame pose", pose.iter())?;
    let position = [0, 1, 2].map(|i| pose[(i, 3)]);
    let rotation = [0, 1, 2].map(|i| [0, 1, 2].map(|j| pose[(i, j)]));
    let gravity = gravity(&model, &mut data, &q)?.to_vec();
    finite("g(q)", &gravity)?;
    let mass = if args.mass_matrix {
        let m = crba(&model, &mut data, &q)?;
        finite("M(q)", m.iter())?;
        Some(
            (0..n)
                .map(|i| (0..n).map(|j| m[(i, j)]).collect())
                .collect(),
        )
    } else {
        None
    };
    let rnea = match (&v, &a) {
        (Some(v), Some(a)) => Some(rnea(&model, &mut data, &q, v, a)?.to_vec()),
        _ => None,
    };
    finite("the RNEA torque", rnea.iter().flatten())?;
    let aba = match (&v, &tau) {
        (Some(v), Some(tau)) => Some(aba(&model, &mut data, &q, v, tau)?.to_vec()),
        _ => None,
    };
    finite("the ABA acceleration", aba.iter().flatten())?;
    Ok(Report {
        frame: model.frame_name(frame_id).to_string(),
        position,
        rotation,
        model,
        q,
        gravity,
        mass,
        rnea,
        aba,
    })
}

fn frame_names(m: &Model) -> Vec<&str> {
    (0..m.frame_count()).map(|i| m.frame_name(i)).collect()
}

fn to_json(r: &Report) -> Value {
    let mut out = json!({
        "model": r.model.name(),
        "joints": r.model.joint_names(),
        "q": r.q,
        "fk": { "frame": r.frame, "position": r.position, "rotation": r.rotation },
        "gravity": r.gravity,
    });
    if let Some(mass) = &r.mass {
        out["mass_matrix"] = json!(mass);
    }
    if let Some(tau) = &r.rnea {
        out["rnea"] = json!(tau);
    }
    if let Some(ddq) = &r.aba {
        out["aba"] = json!(ddq);
    }
    out
}

/// Numbers in fixed columns.
fn row(values: &[f64]) -> String {
    values
        .iter()
        .map(|x| format!("{x:>11.5}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The model line and the joint table (limits, and `q` when given), as both commands print it.
fn describe(m: &Model, q: &[f64]) -> String {
    let g = m.gravity();
    let mut s = format!(
        "model {}: {} joints, gravity ({}, {}, {}) m/s², end effector `{}`\n\n",
        m.name(),
        m.nq(),
        g.x,
        g.y,
        g.z,
        m.frame_name(m.ee_frame())
    );
    s += &format!(
        "{:<16} {:>11} {:>11} {:>11} {:>11} {:>11}\n",
        "joint", "lower rad", "upper rad", "vel rad/s", "effort N m", "q rad"
    );
    for ((name, l), q) in m.joint_names().iter().zip(m.limits()).zip(q) {
        s += &format!(
            "{name:<16} {}\n",
            row(&[l.lower, l.upper, l.velocity, l.effort, *q])
        );
    }
    s
}

/// A frame's position and rotation rows.
fn pose_text(position: &[f64; 3], rotation: &[[f64; 3]; 3]) -> String {
    let mut s = format!("  position m  {}\n", row(position));
    for (i, rot) in rotation.iter().enumerate() {
        let label = if i == 0 {
            "  rotation  "
        } else {
            "            "
        };
        s += &format!("{label}{}\n", row(rot));
    }
    s
}

fn to_text(r: &Report) -> String {
    let mut s = describe(&r.model, &r.q);
    s += &format!("\nframe `{}` in base at q\n", r.frame);
    s += &pose_text(&r.position, &r.rotation);
    s += &format!("\ngravity g(q), N m\n  {}\n", row(&r.gravity));
    if let Some(mass) = &r.mass {
        s += "\nmass matrix M(q), kg m²\n";
        for line in mass {
            s += &format!("  {}\n", row(line));
        }
    }
    if let Some(tau) = &r.rnea {
        s += &format!("\nRNEA τ(q, v, a), N m\n  {}\n", row(tau));
    }
    if let Some(ddq) = &r.aba {
        s += &format!("\nABA q̈(q, v, τ), rad/s²\n  {}\n", row(ddq));
    }
    s
}
