//! Running trajectories: input validation, divergence reporting, determinism across thread
//! counts, and agreement of the recording with the shared settle definition.

use sim::{collect, execute, ExecuteOptions, Mode, Profile, SimError, Simulator};
use traj::{GenConfig, Trajectory};

fn motions(n: usize) -> Vec<traj::Sample> {
    let model = robot::Model::baxter_left();
    traj::eval_set(&model, &GenConfig::default(), n, 1.0, 11).unwrap()
}

fn one() -> Trajectory {
    motions(1).remove(0).traj
}

/// The paper's joint-position error (rad, summed over joints, mean over desired points),
/// written out here so this crate's tests need no evaluation crate.
fn pos_error(d: &Trajectory, a: &Trajectory) -> f64 {
    let t = d.len();
    (0..t)
        .map(|r| {
            (0..d.dof())
                .map(|j| (d.pos[(r, j)] - a.pos[(r, j)]).abs())
                .sum::<f64>()
        })
        .sum::<f64>()
        / t as f64
}

fn run(tr: &Trajectory) -> Result<record::Recording, SimError> {
    execute(&Profile::baxter(), Mode::PositionWId, 0.0, tr, tr, 1.0, 5)
}

#[test]
fn rejects_commands_beyond_the_position_limit() {
    let mut tr = one();
    tr.pos[(10, 3)] = 2.7; // e1's upper limit is 2.618 rad
    match run(&tr) {
        Err(SimError::PositionLimit {
            sample,
            joint,
            value,
            ..
        }) => {
            assert_eq!((sample, joint.as_str(), value), (10, "left_e1", 2.7));
        }
        other => panic!("expected PositionLimit, got {other:?}"),
    }
}

#[test]
fn rejects_commands_beyond_the_velocity_limit() {
    let mut tr = one();
    tr.vel[(5, 0)] = -1.6; // s0's limit is 1.5 rad/s
    assert!(matches!(
        run(&tr),
        Err(SimError::VelocityLimit { sample: 5, .. })
    ));
}

#[test]
fn rejects_wrong_joint_count_nan_empty_and_bad_period() {
    let tr = one();
    let mut six = Trajectory::zeros(tr.dt, tr.joints[..6].to_vec(), tr.len());
    six.pos.copy_from(&tr.pos.columns(0, 6));
    assert!(matches!(
        run(&six),
        Err(SimError::Dimension {
            expected: 7,
            got: 6,
            ..
        })
    ));

    let mut nan = tr.clone();
    nan.acc[(3, 2)] = f64::NAN;
    assert!(matches!(
        run(&nan),
        Err(SimError::Traj(traj::TrajError::NonFiniteSample {
            sample: 3,
            ..
        }))
    ));
    assert!(run(&nan)
        .unwrap_err()
        .to_string()
        .contains("joint `left_e0`"));

    let empty = Trajectory::zeros(tr.dt, tr.joints.clone(), 0);
    assert!(matches!(
        run(&empty),
        Err(SimError::Traj(traj::TrajError::TooShort { .. }))
    ));

    let mut slow = tr.clone();
    slow.dt = 0.1;
    let e = run(&slow).unwrap_err();
    assert!(matches!(e, SimError::Period { .. }), "{e}");
    assert!(e.to_string().contains("record_hz"), "{e}");

    let mut renamed = tr.clone();
    renamed.joints[4] = "right_w0".into();
    assert!(matches!(
        run(&renamed),
        Err(SimError::JointName { index: 4, .. })
    ));

    // A command shorter than the desired trajectory is refused (a longer one is a tail).
    let short = Trajectory {
        pos: tr.pos.rows(0, 10).into_owned(),
        vel: tr.vel.rows(0, 10).into_owned(),
        acc: tr.acc.rows(0, 10).into_owned(),
        ..tr.clone()
    };
    assert!(matches!(
        execute(
            &Profile::baxter(),
            Mode::PositionWId,
            0.0,
            &tr,
            &short,
            1.0,
            5
        ),
        Err(SimError::Dimension { .. })
    ));
    assert!(matches!(
        execute(&Profile::baxter(), Mode::PositionWId, 3.0, &tr, &tr, 1.0, 5),
        Err(SimError::OutOfRange { .. })
    ));
}

#[test]
fn an_unstable_integrator_is_reported_not_written_as_nan() {
    let mut p = Profile::baxter();
    // 1 kHz physics with 100x stiffer springs: far beyond the explicit scheme's stability limit.
    p.rates.physics_hz = 1000;
    p.actuator.stiffness = vec![1e5; 7];
    let tr = one();
    match execute(&p, Mode::PositionWId, 0.0, &tr, &tr, 1.0, 5) {
        Err(SimError::Diverged { time, .. }) => assert!(time > 0.0 && time < 1.0, "{time}"),
        other => panic!("expected Diverged, got {other:?}"),
    }
}

#[test]
fn recording_is_consistent_with_the_shared_definitions() {
    let p = Profile::baxter();
    let tr = one();
    let sim = Simulator::new(&p, 0.0).unwrap();
    let e = sim
        .run(
            Mode::PositionWId,
            &tr,
            &tr,
            1.0,
            5,
            ExecuteOptions { full_rate: true },
        )
        .unwrap();
    let r = &e.recording;
    assert!(r.achieved.len() >= tr.len());
    assert_eq!(r.achieved.joints, tr.joints);
    // The extra time stored is the one the settle function computes from the recording.
    let again = sim::settle::extra_time(&p.settle, &r.desired, &r.achieved).unwrap();
    assert!(
        (again - r.extra_s).abs() < 1e-12,
        "{again} vs {}",
        r.extra_s
    );
    // The arm tracks: errors are positive but far below the motion's size.
    let pe = pos_error(&r.desired, &r.achieved);
    assert!(pe > 1e-3 && pe < 0.5, "{pe}");
    // Full rate is the control rate, and its samples at 20 Hz multiples are the recording's.
    let full = e.full_rate.unwrap();
    assert!((full.dt - p.control_dt()).abs() < 1e-15);
    let per = (tr.dt / full.dt).round() as usize;
    assert_eq!(full.len(), (r.achieved.len() - 1) * per + 1);
    for k in [0, 17, r.achieved.len() - 1] {
        for j in 0..7 {
            assert_eq!(full.pos[(k * per, j)], r.achieved.pos[(k, j)]);
        }
    }
    // Positions are 14-bit quantised.
    let count = std::f64::consts::TAU / 16384.0;
    let x = r.achieved.pos[(20, 1)] / count;
    assert!((x - x.round()).abs() < 1e-6);
}

/// A command tail: the command runs on past the desired end. The run records until its last
/// point even when the arm has long settled, and the extra time stays counted from the
/// desired end (what `sim::settle::extra_time` says of the recording).
#[test]
fn a_command_longer_than_the_desired_runs_to_its_end_and_settles_from_the_desired_end() {
    let p = Profile::baxter();
    let tr = one();
    let sim = Simulator::new(&p, 0.0).unwrap();
    let go = |cmd: &Trajectory| {
        sim.run(
            Mode::PositionWId,
            &tr,
            cmd,
            1.0,
            5,
            ExecuteOptions::default(),
        )
        .unwrap()
        .recording
    };
    let plain = go(&tr);
    // Far past the plain run's verdict: 6 s of the goal held.
    let long = tr.held(120);
    let tailed = go(&long);
    assert!(
        plain.achieved.len() < long.len(),
        "the plain run stops sooner"
    );
    assert!(tailed.achieved.len() >= long.len());
    assert_eq!(tailed.command, long);
    let again = sim::settle::extra_time(&p.settle, &tr, &tailed.achieved).unwrap();
    assert_eq!(again, tailed.extra_s);
    // Holding the goal is what the server does after the end anyway: the same verdict.
    assert!(
        (tailed.extra_s - plain.extra_s).abs() <= tr.dt + 1e-12,
        "{} vs {}",
        tailed.extra_s,
        plain.extra_s
    );
}

#[test]
fn payload_and_position_mode_make_tracking_worse() {
    let p = Profile::baxter();
    let tr = one();
    let err = |mode, kg| {
        let r = execute(&p, mode, kg, &tr, &tr, 1.0, 5).unwrap();
        pos_error(&r.desired, &r.achieved)
    };
    let base = err(Mode::PositionWId, 0.0);
    assert!(err(Mode::PositionWId, 2.0) > base);
    assert!(err(Mode::Position, 0.0) > base);
}

#[test]
fn collect_is_identical_for_any_thread_count() {
    let jobs = motions(6);
    let p = Profile::baxter();
    let with = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| collect(&p, &jobs, Mode::PositionWId, 0.0, 42, |_| {}).unwrap())
    };
    let one_thread = with(1);
    assert_eq!(one_thread, with(3));
    assert_eq!(one_thread.len(), 6);
    // Different seeds give different sensor noise.
    let other = collect(&p, &jobs, Mode::PositionWId, 0.0, 43, |_| {}).unwrap();
    assert_ne!(one_thread[0].achieved.pos, other[0].achieved.pos);
}
