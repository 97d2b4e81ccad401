//! Collecting a mix of motion kinds: the default mix gives byte for byte the functional
//! dataset, and a mix gives the same bytes for any number of threads, with its recordings'
//! desired trajectories the mixed training set's motions.

use sim::{Mode, Profile};
use traj::Mix;

#[test]
fn default_mix_is_the_functional_dataset_and_mixes_are_thread_independent() {
    let profile = Profile::baxter();
    let quiet = |_: usize, _: usize| {};
    let plain = sim::dataset(&profile, 0.3, 5, Mode::PositionWId, 0.0, quiet).unwrap();
    let default = sim::mixed_dataset(
        &profile,
        &Mix::default(),
        0.3,
        5,
        Mode::PositionWId,
        0.0,
        quiet,
    )
    .unwrap();
    assert_eq!(plain.to_bytes().unwrap(), default.to_bytes().unwrap());

    let mix: Mix = "functional=0.4,sines=0.2,line=0.2,holds=0.2"
        .parse()
        .unwrap();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                sim::mixed_dataset(&profile, &mix, 0.5, 5, Mode::PositionWId, 0.0, quiet).unwrap()
            })
    };
    let (one, three) = (run(1), run(3));
    assert_eq!(one.to_bytes().unwrap(), three.to_bytes().unwrap());
    let model = profile.model().unwrap();
    let motions = traj::mixed_training_set(&model, &profile.gen_config(), &mix, 0.5, 5).unwrap();
    assert_eq!(one.records.len(), motions.len());
    for (r, m) in one.records.iter().zip(&motions) {
        assert_eq!(r.desired, m.traj);
        assert_eq!(r.speed, m.speed);
    }
    assert_ne!(one.to_bytes().unwrap(), plain.to_bytes().unwrap());
}

#[test]
fn a_dataset_carries_its_profiles_goal_blend() {
    let sawyer = Profile::sawyer();
    assert_eq!(
        sawyer.goal_blend,
        record::GoalBlend::fixed(0.25).with_tail(0.5)
    );
    let data = sim::dataset(&sawyer, 0.1, 3, Mode::PositionWId, 0.0, |_, _| {}).unwrap();
    assert_eq!(data.meta.goal_blend, sawyer.goal_blend);
    let baxter = Profile::baxter();
    assert!(baxter.goal_blend.is_default());
    // Baxter's rule is the default and is left out of the file, so its datasets read and
    // write as before; Sawyer's is written.
    let text = |d: &record::Dataset| String::from_utf8_lossy(&d.to_bytes().unwrap()).to_string();
    let plain = sim::dataset(&baxter, 0.1, 3, Mode::PositionWId, 0.0, |_, _| {}).unwrap();
    assert!(!text(&plain).contains("goal_blend"));
    assert!(text(&data).contains("goal_blend") && text(&data).contains("tail_s"));
    // A profile whose blend is out of range is refused, naming the field.
    let text = format!(
        "{}\n[goal_blend]\ndecel_share = 0.5\nmin_s = 2.0\nmax_s = 1.0\n",
        include_str!("../profiles/baxter.toml")
    );
    let err = Profile::from_toml_str(&text, "test.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("goal_blend.min_s"), "{err}");
}
