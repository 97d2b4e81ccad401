//! The goal blend's length: by default (Baxter's rule) 0.6 × (D − 0.3 s) for a final
//! deceleration of D seconds, within [0.1 s, 1.5 s]. Checked on minimum-jerk moves, whose speed
//! peaks exactly half-way (an analytic property of the quintic), so D is half the duration;
//! also a fixed rule (Sawyer's), a rule without the offset (files written before it), the rule
//! a model file carries into feed-forward, and out-of-range rules refused.

use deploy::{testing, Arch, DeployError, GoalBlend, ModelFile, Net};

fn goal_blend_samples(desired: &traj::Trajectory) -> usize {
    GoalBlend::default().samples(desired)
}

const DT: f64 = 0.05;

fn blend_s(duration: f64) -> f64 {
    let joints = vec!["a".to_string(), "b".to_string()];
    let m = traj::min_jerk_move(joints, &[0.0, 0.3], &[0.8, -0.2], duration, DT).unwrap();
    goal_blend_samples(&m) as f64 * DT
}

#[test]
fn the_blend_grows_with_the_deceleration_past_its_offset_within_its_bounds() {
    let d = GoalBlend::default();
    let rule = (d.decel_share, d.decel_offset_s, d.min_s, d.max_s);
    assert_eq!(rule, (0.6, 0.3, 0.1, 1.5));
    let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
    // 1.6 s: 0.8 s of deceleration, 0.6 × 0.5 = 0.3 s of blend.
    assert!(close(blend_s(1.6), 0.3), "{}", blend_s(1.6));
    // 2.6 s: 1.3 s of deceleration, 0.6 s.
    assert!(close(blend_s(2.6), 0.6), "{}", blend_s(2.6));
    // A short, abrupt move keeps the shortest blend (0.45 s or 0.3 s of deceleration earn
    // none); a long, slow one the longest.
    assert!(close(blend_s(0.9), d.min_s), "{}", blend_s(0.9));
    assert!(close(blend_s(0.6), d.min_s), "{}", blend_s(0.6));
    assert!(close(blend_s(6.0), d.max_s), "{}", blend_s(6.0));
}

#[test]
fn a_rule_without_the_offset_reads_as_before_and_is_written_without_it() {
    // Rules written before the offset existed (e.g. half the deceleration within 0.25–1 s).
    let old: GoalBlend =
        serde_json::from_str(r#"{"decel_share":0.5,"min_s":0.25,"max_s":1.0}"#).unwrap();
    assert_eq!(old.decel_offset_s, 0.0);
    assert_eq!(
        serde_json::to_string(&old).unwrap(),
        r#"{"decel_share":0.5,"min_s":0.25,"max_s":1.0}"#
    );
    let joints = vec!["a".to_string()];
    let m = traj::min_jerk_move(joints, &[0.0], &[1.0], 2.0, DT).unwrap();
    assert_eq!(old.samples(&m), 10, "half of 1 s");
    let with: serde_json::Value = serde_json::to_value(GoalBlend::default()).unwrap();
    assert_eq!(with["decel_offset_s"], 0.3);
}

#[test]
fn a_hold_at_the_end_counts_as_deceleration_and_tiny_inputs_get_one_sample() {
    let joints = vec!["a".to_string()];
    let m = traj::min_jerk_move(joints.clone(), &[0.0], &[1.0], 1.2, DT).unwrap();
    // The same move followed by 0.2 s standing at the goal.
    let mut held = traj::Trajectory::zeros(DT, joints.clone(), m.len() + 4);
    for t in 0..held.len() {
        held.pos[(t, 0)] = m.pos[(t.min(m.len() - 1), 0)];
        if t < m.len() {
            held.vel[(t, 0)] = m.vel[(t, 0)];
        }
    }
    assert_eq!(
        goal_blend_samples(&held),
        6,
        "0.6 × ((0.6 + 0.2) s − 0.3 s) = 0.3 s"
    );
    let one = traj::Trajectory::zeros(DT, joints.clone(), 1);
    assert_eq!(goal_blend_samples(&one), 1);
    let empty = traj::Trajectory::zeros(DT, joints, 0);
    assert_eq!(goal_blend_samples(&empty), 1);
}

#[test]
fn a_fixed_rule_ignores_the_deceleration() {
    let sawyer = GoalBlend::fixed(0.25);
    for duration in [0.6, 2.0, 6.0] {
        let joints = vec!["a".to_string()];
        let m = traj::min_jerk_move(joints, &[0.0], &[1.0], duration, DT).unwrap();
        assert_eq!(sawyer.samples(&m), 5, "{duration} s");
    }
}

#[test]
fn the_model_files_rule_ends_its_commands_and_bad_rules_are_refused() {
    let n = 2;
    let m = testing::model(Arch::Fc, n, 4);
    let joints = m.joints.clone();
    let desired = traj::min_jerk_move(joints, &[0.1, -0.2], &[0.9, 0.4], 2.6, DT).unwrap();
    let t_len = desired.len();
    let k = goal_blend_samples(&desired);
    assert_eq!(k, 12, "0.6 × (1.3 s of deceleration − 0.3 s) = 0.6 s");
    // One sample of blend: the commands before the final one are left as filtered.
    let mut short = m.clone();
    short.robot.goal_blend = GoalBlend::fixed(DT);
    let run = |m: &ModelFile| {
        let net = Net::new(m).unwrap();
        assert_eq!(net.goal_blend(), &m.robot.goal_blend);
        deploy::feedforward(&net, &desired, &m.robot.limits)
            .unwrap()
            .0
    };
    let (long, one) = (run(&m), run(&short));
    for t in 0..t_len {
        for j in 0..n {
            let (a, b) = (long.pos[(t, j)], one.pos[(t, j)]);
            if t < t_len - k {
                assert_eq!(a, b, "t {t} before both blends");
            } else if t < t_len - 1 {
                assert_ne!(a, b, "t {t} inside the default blend only");
            } else {
                assert_eq!((a, b), (desired.pos[(t, j)], desired.pos[(t, j)]));
            }
        }
    }
    // The rule travels with the file; the default is left out of it.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.safetensors");
    short.save(&path).unwrap();
    assert_eq!(ModelFile::load(&path).unwrap(), short);
    let text = |m: &ModelFile| String::from_utf8_lossy(&m.to_bytes().unwrap()).to_string();
    assert!(text(&short).contains("goal_blend"));
    assert!(!text(&m).contains("goal_blend"));
    // A command tail travels too, and a rule without one is written without it.
    assert!(!text(&short).contains("tail_s"));
    let mut tailed = short.clone();
    tailed.robot.goal_blend = tailed.robot.goal_blend.with_tail(0.5);
    assert!(text(&tailed).contains("tail_s"));
    tailed.save(&path).unwrap();
    assert_eq!(ModelFile::load(&path).unwrap(), tailed);
    for tail in [-0.05, 10.5, f64::NAN] {
        let mut bad = m.clone();
        bad.robot.goal_blend.tail_s = tail;
        match bad.check() {
            Err(DeployError::Param { what, .. }) => assert!(what.contains("tail_s"), "{what}"),
            other => panic!("tail {tail}: {other:?}"),
        }
    }
    let rules = [
        (f64::NAN, 0.0, 0.25, 1.0, "decel_share"),
        (0.5, 0.0, 1.0, 0.25, "min_s"),
        (0.5, 0.0, -0.1, 1.0, "min_s"),
        (0.5, -0.5, 0.25, 1.0, "decel_offset_s"),
        (0.5, f64::INFINITY, 0.25, 1.0, "decel_offset_s"),
    ];
    for (share, offset, lo, hi, field) in rules {
        let mut bad = m.clone();
        bad.robot.goal_blend = GoalBlend {
            decel_share: share,
            decel_offset_s: offset,
            min_s: lo,
            max_s: hi,
            tail_s: 0.0,
        };
        match bad.check() {
            Err(DeployError::Param { name, what }) => {
                assert_eq!(name, "robot.goal_blend");
                assert!(what.contains(field), "{what}");
            }
            other => panic!("{share} {offset} {lo} {hi}: {other:?}"),
        }
    }
}

#[test]
fn the_kept_share_falls_along_a_smoothstep_to_nothing_at_the_goal() {
    // 10 samples, a 4-sample blend: kept 1 before it, then 1 − smoothstep(i/4) for i = 1..4
    // (x²(3 − 2x) at 1/4, 1/2, 3/4, 1: 5/32, 1/2, 27/32, 1).
    let kept: Vec<f64> = (0..10).map(|t| GoalBlend::kept(t, 10, 4)).collect();
    assert_eq!(&kept[..6], &[1.0; 6]);
    for (got, want) in kept[6..].iter().zip([27.0 / 32.0, 0.5, 5.0 / 32.0, 0.0]) {
        assert!((got - want).abs() < 1e-15, "{kept:?}");
    }
    // One sample of blend moves only the last command; a blend longer than the trajectory
    // spans all of it and still ends on the goal.
    assert_eq!(GoalBlend::kept(8, 10, 1), 1.0);
    assert_eq!(GoalBlend::kept(9, 10, 1), 0.0);
    assert!(GoalBlend::kept(0, 3, 5) < 1.0);
    assert_eq!(GoalBlend::kept(2, 3, 5), 0.0);
    assert_eq!(GoalBlend::kept(0, 3, 5), GoalBlend::kept(0, 3, 3));
}

/// The final deceleration of a minimum-jerk move is half its duration (its speed peaks
/// half-way), by `decel_s` and by `decel_s_rows` from the velocities alone; a hold at the end
/// (exact zeros) counts as deceleration in both; and the two agree bit for bit on seeded
/// random velocities.
#[test]
fn the_final_deceleration_from_rows_is_the_trajectorys() {
    let joints = vec!["a".to_string(), "b".to_string(), "c".to_string()];
    let m = traj::min_jerk_move(joints, &[0.0, 0.3, -0.1], &[0.8, -0.2, 0.4], 2.0, DT).unwrap();
    let rows = |t: &traj::Trajectory| -> Vec<f64> {
        (0..t.len())
            .flat_map(|r| t.vel.row(r).iter().copied().collect::<Vec<f64>>())
            .collect()
    };
    assert!((GoalBlend::decel_s(&m) - 1.0).abs() < 1e-9);
    assert_eq!(
        GoalBlend::decel_s_rows(&rows(&m), 3, DT),
        GoalBlend::decel_s(&m)
    );
    let mut z = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        z ^= z << 13;
        z ^= z >> 7;
        z ^= z << 17;
        (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for case in 0..200 {
        let (t_len, n) = (2 + case % 40, 1 + case % 9);
        let mut t = traj::Trajectory {
            dt: DT,
            joints: (0..n).map(|j| format!("j{j}")).collect(),
            pos: nalgebra::DMatrix::zeros(t_len, n),
            vel: nalgebra::DMatrix::from_fn(t_len, n, |_, _| next()),
            acc: nalgebra::DMatrix::zeros(t_len, n),
        };
        if case % 3 == 0 {
            // A hold at the end: the last quarter at rest.
            for r in 3 * t_len / 4..t_len {
                t.vel.row_mut(r).fill(0.0);
            }
        }
        let (a, b) = (
            GoalBlend::decel_s(&t),
            GoalBlend::decel_s_rows(&rows(&t), n, DT),
        );
        assert_eq!(a.to_bits(), b.to_bits(), "case {case}");
    }
}
