//! `foresight import`: a real arm's log into a dataset file (`.fsd`, `profile = "real"`) for
//! a profile's robot, or with `--list`, what the log holds. Logs: a ROS 1 `.bag`, a ROS 2
//! rosbag2 `.mcap`/`.db3` file or folder, or a `.csv` sample table (README, "Your own arm").

use record::import::{self, Arm, ImportError, ImportOptions, Source};
use record::ros::{Executed, LogTopics};
use record::settle::SettleCriterion;
use record::{Dataset, RecordError};
use sim::{Profile, SimError};
use std::path::{Path, PathBuf};
use std::time::Instant;
use traj::Trajectory;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The log: a .bag, .mcap or .db3 file, a rosbag2 folder, or a .csv sample table.
    log: PathBuf,
    /// Robot profile: a built-in name (baxter, sawyer) or a profile TOML file. It gives the joints,
    /// their limits, the recording rate and the settle criterion.
    #[arg(long, required_unless_present = "list")]
    profile: Option<String>,
    /// Output dataset file.
    #[arg(long, required_unless_present = "list")]
    out: Option<PathBuf>,
    /// JointState topic (default: /joint_states, else the log's only JointState topic).
    #[arg(long)]
    joint_states: Option<String>,
    /// Command topic: JointTrajectory, or a ROS 1 FollowJointTrajectoryActionGoal goal topic
    /// (default: the log's only one).
    #[arg(long)]
    commands: Option<String>,
    /// JointTrajectoryControllerState topic: reference and feedback (with --commands, the
    /// feedback only).
    #[arg(long)]
    controller_state: Option<String>,
    /// Payload at the gripper during the log (kg).
    #[arg(long, default_value_t = 0.0)]
    payload: f64,
    /// Use the log (receive) time of every message instead of header.stamp.
    #[arg(long)]
    log_time: bool,
    /// Longest allowed gap between feedback messages inside a recording (s).
    #[arg(long, default_value_t = 0.1)]
    max_gap: f64,
    /// Inner controller mode the log was recorded in: position, position_w_id or torque.
    #[arg(long, default_value = "position_w_id")]
    mode: String,
    /// Print every topic with its type, count, rate and joint names, and stop.
    #[arg(long)]
    list: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum ImportCmdError {
    #[error(transparent)]
    Import(#[from] ImportError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Mode(#[from] super::collect::UnknownMode),
    #[error("{0} is required (unless --list)")]
    Missing(&'static str),
}

/// Why `collect --bag` cannot write its log.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    #[error(transparent)]
    Ros(#[from] record::ros::RosError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(
        "--bag-hz {hz} must divide the control rate {control} Hz and be a multiple of the \
             record rate {record} Hz"
    )]
    Hz { hz: u32, control: u32, record: u32 },
}

/// For `collect --bag`: checks the log's path, and returns by how much the control-rate
/// sensor trace is thinned to log JointState at `hz`.
pub fn log_every(bag: &Path, profile: &Profile, hz: u32) -> Result<usize, LogError> {
    record::check_target(bag)?;
    record::ros::is_ros1_path(bag)?;
    let r = &profile.rates;
    if hz == 0 || !r.control_hz.is_multiple_of(hz) || !hz.is_multiple_of(r.record_hz) {
        let (control, record) = (r.control_hz, r.record_hz);
        return Err(LogError::Hz {
            hz,
            control,
            record,
        });
    }
    Ok((r.control_hz / hz) as usize)
}

/// For `collect --bag`: writes `data`'s recordings, with their sensor traces `sensed`, as the
/// log a real arm's recorder would hold, on the robot's usual topics (returned).
pub fn write_log(bag: &Path, data: &Dataset, sensed: &[Trajectory]) -> Result<LogTopics, LogError> {
    let topics = LogTopics::for_robot(&data.meta.robot, record::ros::is_ros1_path(bag)?);
    let runs: Vec<Executed> = (data.records.iter().zip(sensed))
        .map(|(r, s)| Executed {
            command: &r.command,
            desired: &r.desired,
            sensed: s,
        })
        .collect();
    record::ros::write_execution_log(bag, &topics, &runs, record::ros::DEFAULT_START_NS)?;
    Ok(topics)
}

/// The arm and the settle rule of a profile.
pub fn arm_of(profile: &Profile) -> Result<(Arm, SettleCriterion), SimError> {
    let model = profile.model()?;
    let arm = Arm {
        robot: model.name().to_string(),
        joints: model.joint_names().to_vec(),
        limits: model.limits().to_vec(),
        record_hz: f64::from(profile.rates.record_hz),
    };
    Ok((arm, profile.settle.clone()))
}

pub fn run(args: &Args) -> Result<(), ImportCmdError> {
    if args.list {
        return list(args);
    }
    let profile = args
        .profile
        .as_ref()
        .ok_or(ImportCmdError::Missing("--profile"))?;
    let out = args.out.as_ref().ok_or(ImportCmdError::Missing("--out"))?;
    let mode = super::collect::parse_mode(&args.mode)?;
    let profile = Profile::resolve(profile)?;
    let (arm, settle) = arm_of(&profile)?;
    record::check_target(out)?;
    let options = ImportOptions {
        joint_states: args.joint_states.clone(),
        commands: args.commands.clone(),
        controller_state: args.controller_state.clone(),
        payload_kg: args.payload,
        log_time: args.log_time,
        max_gap_s: args.max_gap,
        settle,
        mode: mode.name().to_string(),
        goal_blend: profile.goal_blend.clone(),
    };
    let start = Instant::now();
    let (data, report) = import::import(&args.log, &arm, &options)?;
    data.save(out)?;
    let minutes: f64 = data
        .records
        .iter()
        .map(|r| r.desired.duration())
        .sum::<f64>()
        / 60.0;
    let from = match &report.source {
        Source::Commands { commands, feedback } => {
            format!("commands {commands}, feedback {feedback}")
        }
        Source::ControllerState { topic } => format!("controller state {topic}"),
        Source::Csv => "CSV samples".to_string(),
    };
    println!(
        "imported {} recordings ({minutes:.1} min of desired motion) of {} from {} ({from}) to {} in {:.1} s",
        data.records.len(),
        arm.robot,
        args.log.display(),
        out.display(),
        start.elapsed().as_secs_f64()
    );
    if report.duplicates > 0 {
        println!(
            "dropped {} feedback messages that repeat a stamp",
            report.duplicates
        );
    }
    for s in &report.skipped {
        println!(
            "skipped trajectory {} (t = {} ns): {}",
            s.index, s.time_ns, s.reason
        );
    }
    Ok(())
}

fn list(args: &Args) -> Result<(), ImportCmdError> {
    let topics = import::list(&args.log)?;
    println!("{}:", args.log.display());
    for t in &topics {
        let i = &t.info;
        let rate = i
            .rate_hz
            .map_or_else(|| "-".to_string(), |r| format!("{r:.1} Hz"));
        println!("  {}  {}  {} msgs  {rate}", i.topic, i.msg_type, i.count);
        if !t.joints.is_empty() {
            println!("    joints: {}", t.joints.join(", "));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use record::Recording;
    use sim::Mode;

    fn args(log: &Path, out: &Path) -> Args {
        Args {
            log: log.to_path_buf(),
            profile: Some("baxter".into()),
            out: Some(out.to_path_buf()),
            joint_states: None,
            commands: None,
            controller_state: None,
            payload: 0.0,
            log_time: false,
            max_gap: 0.1,
            mode: "position_w_id".into(),
            list: false,
        }
    }

    /// Largest difference between two recordings' trajectories (rad, rad/s, rad/s²), or
    /// infinity when their shapes differ.
    fn max_diff(a: &Recording, b: &Recording) -> f64 {
        let mut max = 0.0f64;
        for (x, y) in [
            (&a.desired, &b.desired),
            (&a.command, &b.command),
            (&a.achieved, &b.achieved),
        ] {
            if x.len() != y.len() || x.joints != y.joints || x.dt != y.dt {
                return f64::INFINITY;
            }
            for (m, n) in [(&x.pos, &y.pos), (&x.vel, &y.vel), (&x.acc, &y.acc)] {
                max = m
                    .iter()
                    .zip(n.iter())
                    .fold(max, |e, (p, q)| e.max((p - q).abs()));
            }
        }
        max
    }

    /// `collect --bag` → `import` gives collect's own dataset, through every source a log
    /// offers (commands + JointState, the controller state alone, commands + controller
    /// state) in both formats.
    ///
    /// The error bound is rounding only, 1e-12: the log's JointState and state messages (100
    /// Hz, every 10th sensor reading) include every 20 Hz grid time, and their stamps are
    /// integer nanoseconds on that grid, so each grid sample's interpolation weight is exactly
    /// 1 and the achieved sample is the sensor reading itself; the desired samples are the
    /// command points themselves (every interpolation passes through its points); the
    /// accelerations are the same spline derivative of the same numbers; the settle rule is
    /// the profile's, so each recording ends where the simulator stopped it. Off the grid the
    /// error is the interpolation's, h²/8 · max|θ̈| (`crates/record/tests/ros_import.rs`).
    /// What differs by design: `profile` (`real`), `seed` (0) and `speed`, which a log does not
    /// hold (the import stores the largest desired joint speed, at most the planned one).
    #[test]
    fn collect_bag_round_trip_gives_the_collected_dataset() {
        let dir = tempfile::tempdir().unwrap();
        let profile = Profile::baxter();
        // The functional motions, and a mix with mid-motion holds and Cartesian lines
        // (`collect --kinds … --bag`).
        let mixed: traj::Mix = "functional=0.4,holds=0.3,line=0.3".parse().unwrap();
        for (k, (mix, ext)) in [
            (traj::Mix::default(), "mcap"),
            (traj::Mix::default(), "bag"),
            (mixed.clone(), "mcap"),
            (mixed, "bag"),
        ]
        .into_iter()
        .enumerate()
        {
            let (data, sensed) = sim::dataset_with_sensor(
                &profile,
                &mix,
                0.5,
                3,
                Mode::PositionWId,
                0.0,
                10,
                |_, _| {},
            )
            .unwrap();
            let bag = dir.path().join(format!("log{k}.{ext}"));
            let topics = write_log(&bag, &data, &sensed).unwrap();
            for (i, (commands, state)) in [
                (None, None),
                (None, Some(&topics.controller_state)),
                (Some(&topics.commands), Some(&topics.controller_state)),
            ]
            .into_iter()
            .enumerate()
            {
                let out = dir.path().join(format!("{k}_{i}.fsd"));
                let mut a = args(&bag, &out);
                a.commands = commands.cloned();
                a.controller_state = state.cloned();
                run(&a).unwrap();
                let back = Dataset::load(&out).unwrap();
                assert_eq!(back.meta.profile, "real");
                let mut meta = back.meta.clone();
                meta.profile.clone_from(&data.meta.profile);
                meta.seed = data.meta.seed;
                assert_eq!(meta, data.meta);
                if k >= 2 && i == 1 {
                    // Without the command messages a motion is where the reference moves, so
                    // a mid-motion hold ends one and the rest of the move is another.
                    assert!(back.records.len() > data.records.len(), "{ext} {i}");
                    continue;
                }
                assert_eq!(back.records.len(), data.records.len(), "{ext} {i}");
                for (r, want) in back.records.iter().zip(&data.records) {
                    let e = max_diff(r, want);
                    assert!(e <= 1e-12, "{ext} source {i}: {e}");
                    assert_eq!((r.payload_kg, r.extra_s), (want.payload_kg, want.extra_s));
                    // The log holds the desired motion's peak joint speed, at most the
                    // planned cap; functional motions reach most of it, a Cartesian line or a
                    // move between holds may stay well below.
                    let floor = if k < 2 { 0.8 * want.speed } else { 0.0 };
                    assert!(
                        r.speed <= want.speed + 1e-9 && r.speed > floor,
                        "{ext} {i}: {} of {}",
                        r.speed,
                        want.speed
                    );
                }
            }
        }
    }

    /// A log that fails to import leaves no dataset behind.
    #[test]
    fn a_failed_import_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let profile = Profile::baxter();
        let (data, sensed) = sim::dataset_with_sensor(
            &profile,
            &traj::Mix::default(),
            0.2,
            4,
            Mode::PositionWId,
            0.0,
            10,
            |_, _| {},
        )
        .unwrap();
        let bag = dir.path().join("log.bag");
        write_log(&bag, &data, &sensed).unwrap();
        let bytes = std::fs::read(&bag).unwrap();
        std::fs::write(&bag, &bytes[..bytes.len() / 2]).unwrap();
        let out = dir.path().join("out.fsd");
        let err = run(&args(&bag, &out)).unwrap_err();
        assert!(err.to_string().contains("log.bag"), "{err}");
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(left.len(), 1, "only the log: {left:?}");
    }

    /// FIN-DWH trained on the imported dataset is within 5 % of the `.fsd` route's joint
    /// position error (10 minutes of data, the quick training preset, 20 held-out motions at
    /// 1 rad/s). Slow (minutes): `cargo test --release -p foresight -- --ignored fin_dwh`.
    #[test]
    #[ignore]
    fn fin_dwh_from_the_imported_log_matches_the_fsd_route() {
        let dir = tempfile::tempdir().unwrap();
        let profile = Profile::baxter();
        let (data, sensed) = sim::dataset_with_sensor(
            &profile,
            &traj::Mix::default(),
            10.0,
            1,
            Mode::PositionWId,
            0.0,
            10,
            |_, _| {},
        )
        .unwrap();
        let bag = dir.path().join("log.mcap");
        write_log(&bag, &data, &sensed).unwrap();
        let out = dir.path().join("imported.fsd");
        run(&args(&bag, &out)).unwrap();
        let imported = Dataset::load(&out).unwrap();
        let motions = eval::calibrate::eval_motions(&profile, 20, 1.0, 1).unwrap();
        let setup = eval::Setup {
            profile: &profile,
            seed: 1,
            progress: &|_, _, _| {},
        };
        let mut pos = Vec::new();
        for (name, d) in [("fsd", &data), ("imported", &imported)] {
            let cfg = learn::TrainConfig {
                seed: 1,
                ..learn::TrainConfig::quick(deploy::Arch::FinDwh)
            };
            let model_out = dir.path().join(format!("{name}.safetensors"));
            let opts = learn::RunOptions::default();
            let m = learn::train(deploy::Arch::FinDwh, d, &cfg, None, &model_out, &opts).unwrap();
            let methods = eval::Methods {
                fin_dwh: Some(&m),
                ..eval::Methods::default()
            };
            let table = eval::main_table(&setup, &[(1, methods)], &motions).unwrap();
            let p = table["fin_dwh"].pos.mean;
            println!(
                "{name}: FIN-DWH position error {p:.6} rad (baseline {:.6})",
                table["baseline"].pos.mean
            );
            pos.push(p);
        }
        let rel = (pos[1] - pos[0]).abs() / pos[0];
        println!("relative difference {:.3} %", 100.0 * rel);
        assert!(rel <= 0.05, "{pos:?}");
    }
}
