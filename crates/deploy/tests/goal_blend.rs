//! The goal blend's length: half the final deceleration of the desired trajectory, within
//! [0.25 s, 1 s]. Checked on minimum-jerk moves, whose speed peaks exactly half-way (an
//! analytic property of the quintic), so the deceleration is half the duration.

use deploy::{goal_blend_samples, GOAL_BLEND_DECEL_SHARE, GOAL_BLEND_MAX_S, GOAL_BLEND_MIN_S};

const DT: f64 = 0.05;

fn blend_s(duration: f64) -> f64 {
    let joints = vec!["a".to_string(), "b".to_string()];
    let m = traj::min_jerk_move(joints, &[0.0, 0.3], &[0.8, -0.2], duration, DT).unwrap();
    goal_blend_samples(&m) as f64 * DT
}

#[test]
fn the_blend_is_half_the_deceleration_within_its_bounds() {
    assert_eq!((GOAL_BLEND_MIN_S, GOAL_BLEND_MAX_S), (0.25, 1.0));
    assert_eq!(GOAL_BLEND_DECEL_SHARE, 0.5);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
    // 2 s: 1 s of deceleration, a 0.5 s blend.
    assert!(close(blend_s(2.0), 0.5), "{}", blend_s(2.0));
    // 1.2 s: 0.6 s of deceleration, 0.3 s.
    assert!(close(blend_s(1.2), 0.3), "{}", blend_s(1.2));
    // A short, abrupt move keeps the shortest blend; a long, slow one the longest.
    assert!(close(blend_s(0.6), GOAL_BLEND_MIN_S), "{}", blend_s(0.6));
    assert!(close(blend_s(6.0), GOAL_BLEND_MAX_S), "{}", blend_s(6.0));
}

#[test]
fn a_hold_at_the_end_counts_as_deceleration_and_tiny_inputs_get_one_sample() {
    let joints = vec!["a".to_string()];
    let m = traj::min_jerk_move(joints.clone(), &[0.0], &[1.0], 1.2, DT).unwrap();
    // The same move followed by 0.4 s standing at the goal.
    let mut held = traj::Trajectory::zeros(DT, joints.clone(), m.len() + 8);
    for t in 0..held.len() {
        held.pos[(t, 0)] = m.pos[(t.min(m.len() - 1), 0)];
        if t < m.len() {
            held.vel[(t, 0)] = m.vel[(t, 0)];
        }
    }
    assert_eq!(goal_blend_samples(&held), 10, "(0.6 + 0.4) s / 2");
    let one = traj::Trajectory::zeros(DT, joints.clone(), 1);
    assert_eq!(goal_blend_samples(&one), 1);
    let empty = traj::Trajectory::zeros(DT, joints, 0);
    assert_eq!(goal_blend_samples(&empty), 1);
}
