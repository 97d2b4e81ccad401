//! The motion kinds: each kind's bounds checked from the outside (joint limits with the margin,
//! speed caps, acceleration bound, workspace by forward kinematics, rest at both ends), finite
//! differences of the positions against the velocities, the straight line by forward
//! kinematics, zero velocity during holds, determinism, disjoint streams, and the mix parser.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot::{Data, Model};
use traj::kinds::{FAST_SPEED, SLOW_SPEED};
use traj::{
    kind_eval_set, mixed_training_set, training_set, Domain, GenConfig, Kind, Mix, MixError,
    Sample, Workspace,
};

fn ee(model: &Model, data: &mut Data, q: &[f64]) -> nalgebra::Vector3<f64> {
    robot::fk(model, data, q).unwrap();
    data.frame(model.ee_frame()).translation.vector
}

/// Every bound of the kinds' contract, from the samples alone.
fn check_bounds(model: &Model, s: &Sample, margin: f64, tag: &str) {
    let cfg = GenConfig::default();
    let mut data = Data::new(model);
    let t = &s.traj;
    t.validate().unwrap();
    assert_eq!(t.joints, model.joint_names());
    assert!((t.dt - 0.05).abs() < 1e-15);
    let last = t.len() - 1;
    for r in [0, last] {
        assert!(t.vel.row(r).amax() < 1e-9, "{tag}: not at rest at row {r}");
        assert!(t.acc.row(r).amax() < 1e-9, "{tag}: accelerating at row {r}");
    }
    for i in 0..t.len() {
        let q: Vec<f64> = t.pos.row(i).iter().copied().collect();
        for (j, l) in model.limits().iter().enumerate() {
            let m = margin * (l.upper - l.lower);
            assert!(
                q[j] >= l.lower + m - 1e-12 && q[j] <= l.upper - m + 1e-12,
                "{tag}: joint {j} at {} outside the limits with margin",
                q[j]
            );
            let cap = s.speed.min(l.velocity);
            assert!(t.vel[(i, j)].abs() <= cap * (1.0 + 1e-9), "{tag}: speed");
            assert!(
                t.acc[(i, j)].abs() <= cfg.timing.acc_max * (1.0 + 1e-6),
                "{tag}: acceleration {}",
                t.acc[(i, j)]
            );
        }
        let p = ee(model, &mut data, &q);
        assert!(
            Workspace::default().contains([p.x, p.y, p.z]),
            "{tag}: sample {i} at {p:?} outside the workspace"
        );
    }
    // Central differences of the positions against the mean of the neighbouring velocities,
    // and of the velocities against the accelerations: second-order accurate in dt where the
    // jerk is continuous, first-order where two quintic segments meet.
    let peak_acc = t.acc.amax().max(1e-3);
    for i in 1..last {
        for j in 0..t.dof() {
            let fd = (t.pos[(i + 1, j)] - t.pos[(i - 1, j)]) / (2.0 * t.dt);
            assert!(
                (fd - t.vel[(i, j)]).abs() < 0.02 * s.speed.max(peak_acc),
                "{tag}: finite difference {fd} vs velocity {} at {i}, joint {j}",
                t.vel[(i, j)]
            );
            let fa = (t.vel[(i + 1, j)] - t.vel[(i - 1, j)]) / (2.0 * t.dt);
            assert!(
                (fa - t.acc[(i, j)]).abs() < 0.25 * peak_acc.max(0.1),
                "{tag}: finite difference {fa} vs acceleration {} at {i}, joint {j}",
                t.acc[(i, j)]
            );
        }
    }
}

fn set(kind: Kind, n: usize, speed: f64, seed: u64) -> Vec<Sample> {
    kind_eval_set(
        &Model::baxter_left(),
        &GenConfig::default(),
        kind,
        n,
        speed,
        seed,
    )
    .unwrap()
}

#[test]
fn every_new_kind_meets_the_bounds() {
    let model = Model::baxter_left();
    for kind in [Kind::Sines, Kind::Long, Kind::Holds, Kind::Line] {
        for speed in [0.6, 1.0] {
            let motions = set(kind, 8, speed, 3);
            let mut reached = 0;
            for (i, s) in motions.iter().enumerate() {
                assert_eq!(s.speed, speed);
                check_bounds(&model, s, 0.1, &format!("{kind:?} {speed} #{i}"));
                reached += usize::from(s.traj.vel.amax() > 0.5 * speed);
            }
            // The speed is used, not only respected (sines near a limit are scaled down).
            assert!(
                reached >= 4,
                "{kind:?} at {speed}: {reached} of 8 reach half the speed"
            );
        }
    }
}

#[test]
fn slow_and_fast_are_functional_motions_at_their_speeds() {
    let model = Model::baxter_left();
    for (kind, speed) in [(Kind::Slow, SLOW_SPEED), (Kind::Fast, FAST_SPEED)] {
        let motions = set(kind, 6, 1.0, 4);
        for s in &motions {
            assert_eq!(s.speed, speed);
            // The functional generator checks the full joint limits, not the margin.
            check_bounds(&model, s, 0.0, &format!("{kind:?}"));
        }
        let peaks: Vec<f64> = motions.iter().map(|s| s.traj.vel.amax()).collect();
        // At least half reach their speed (at 1.3 rad/s the 2 rad/s² bound stops about half of
        // them earlier: peaks 0.81–1.29 rad/s for this seed).
        let reached = peaks.iter().filter(|&&p| p > 0.9 * speed).count();
        assert!(reached >= 3, "{kind:?} peaks {peaks:?}");
    }
    // Functional evaluation motions are the existing evaluation set.
    let cfg = GenConfig::default();
    assert_eq!(
        set(Kind::Functional, 3, 1.0, 9),
        traj::eval_set(&model, &cfg, 3, 1.0, 9).unwrap()
    );
}

#[test]
fn long_moves_travel_most_of_each_range() {
    let model = Model::baxter_left();
    for s in set(Kind::Long, 6, 1.0, 5) {
        let t = &s.traj;
        for (j, l) in model.limits().iter().enumerate() {
            let travel = (t.pos[(t.len() - 1, j)] - t.pos[(0, j)]).abs();
            let shrunk = 0.8 * (l.upper - l.lower);
            assert!(
                travel >= 0.5 * shrunk - 1e-9 && travel <= 0.9 * shrunk + 1e-9,
                "joint {j}: travel {travel} of {shrunk}"
            );
        }
    }
}

#[test]
fn lines_keep_the_end_effector_on_the_segment() {
    let model = Model::baxter_left();
    let mut data = Data::new(&model);
    for s in set(Kind::Line, 8, 1.0, 6) {
        let t = &s.traj;
        let row = |i: usize| t.pos.row(i).iter().copied().collect::<Vec<f64>>();
        let (a, b) = (
            ee(&model, &mut data, &row(0)),
            ee(&model, &mut data, &row(t.len() - 1)),
        );
        let len = (b - a).norm();
        assert!((0.15 - 1e-6..=0.4 + 1e-6).contains(&len), "length {len} m");
        let u = (b - a) / len;
        let mut along_prev = -1e-9;
        for i in 0..t.len() {
            let p = ee(&model, &mut data, &row(i)) - a;
            let along = p.dot(&u);
            let off = (p - along * u).norm();
            assert!(off < 5e-4, "sample {i}: {off} m off the line");
            assert!(
                along >= along_prev - 5e-4 && along <= len + 5e-4,
                "sample {i}: {along}"
            );
            along_prev = along;
        }
    }
}

#[test]
fn holds_stand_still_between_moves() {
    for s in set(Kind::Holds, 8, 1.0, 7) {
        assert!((1..=2).contains(&s.via));
        let t = &s.traj;
        // Interior runs of samples at rest (zero velocity, unchanged position), ≥ 0.5 s long.
        let still: Vec<bool> = (0..t.len())
            .map(|i| t.vel.row(i).amax() == 0.0 && (i == 0 || t.pos.row(i) == t.pos.row(i - 1)))
            .collect();
        let (mut runs, mut len) = (0, 0);
        for (i, &st) in still.iter().enumerate() {
            if st {
                len += 1;
            } else {
                if len >= 10 && i > len {
                    runs += 1;
                }
                len = 0;
            }
        }
        assert_eq!(runs, s.via, "holds found");
    }
}

#[test]
fn sines_are_smooth_rest_to_rest_oscillations() {
    for s in set(Kind::Sines, 6, 0.8, 8) {
        let t = &s.traj;
        let mid = t.len() / 2;
        assert!(t.vel.row(mid).amax() > 0.0);
        // The envelope's zero derivatives: the first steps barely move (≈ t³ growth).
        let (p0, p2) = (t.pos.row(0), t.pos.row(2));
        assert!(
            (p2 - p0).amax() < 0.01,
            "start moves by {}",
            (p2 - p0).amax()
        );
        // Sign changes: the oscillation reverses at least once on some joint.
        let reversals = (0..t.dof())
            .map(|j| {
                (1..t.len())
                    .filter(|&i| t.vel[(i, j)] * t.vel[(i - 1, j)] < 0.0)
                    .count()
            })
            .max()
            .unwrap();
        assert!(reversals >= 1);
    }
}

#[test]
fn kinds_are_deterministic_and_their_streams_disjoint() {
    // Same seed, same motions; every kind's motions differ from every other's.
    let mut all: Vec<(Kind, Sample)> = Vec::new();
    for kind in Kind::ALL {
        let a = set(kind, 2, 1.0, 11);
        assert_eq!(a, set(kind, 2, 1.0, 11), "{kind:?} not deterministic");
        assert_ne!(a, set(kind, 2, 1.0, 12), "{kind:?} ignores the seed");
        all.extend(a.into_iter().map(|s| (kind, s)));
    }
    for (i, (ka, a)) in all.iter().enumerate() {
        for (kb, b) in &all[i + 1..] {
            assert_ne!(a.traj.pos.row(0), b.traj.pos.row(0), "{ka:?} vs {kb:?}");
        }
    }
    // Every domain id distinct, the functional ones unchanged.
    let mut ids: Vec<u64> = Kind::ALL
        .iter()
        .flat_map(|&k| [Domain::of(k, false).id(), Domain::of(k, true).id()])
        .collect();
    assert_eq!((Domain::Train.id(), Domain::Eval.id()), (1, 2));
    assert_eq!(Domain::of(Kind::Functional, false), Domain::Train);
    for (i, k) in Kind::ALL.iter().enumerate() {
        assert_eq!(k.index(), i as u64);
        assert_eq!(Kind::from_name(k.name()), Some(*k));
    }
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), 2 * Kind::ALL.len());
}

#[test]
fn the_default_mix_is_the_training_set_and_mixes_share_the_time() {
    let model = Model::baxter_left();
    let cfg = GenConfig::default();
    let plain = training_set(&model, &cfg, 1.0, 3).unwrap();
    assert_eq!(
        mixed_training_set(&model, &cfg, &Mix::default(), 1.0, 3).unwrap(),
        plain
    );
    let mix: Mix = "functional=0.5,holds=0.25,line=0.25".parse().unwrap();
    let mixed = mixed_training_set(&model, &cfg, &mix, 2.0, 3).unwrap();
    // Functional motions first: the training set's own motions.
    // Half of 2 minutes is functional: exactly the 1-minute training set, first.
    assert_eq!(mixed[..plain.len()], plain[..]);
    // Then holds (1 or 2 holds each), then lines (none), each at least its 30 s, in multiples
    // of three motions.
    let rest = &mixed[plain.len()..];
    let holds = rest.iter().take_while(|s| s.via > 0).count();
    for (what, part) in [("holds", &rest[..holds]), ("line", &rest[holds..])] {
        let secs: f64 = part.iter().map(|s| s.traj.duration()).sum();
        assert!(
            part.len() % 3 == 0 && secs >= 30.0,
            "{what}: {} motions, {secs} s",
            part.len()
        );
        // The set stops at the first multiple of three that has the time.
        let last3: f64 = part[part.len() - 3..]
            .iter()
            .map(|s| s.traj.duration())
            .sum();
        assert!(secs - last3 < 30.0, "{what}: more motions than needed");
    }
    assert_eq!(
        mixed,
        mixed_training_set(&model, &cfg, &mix, 2.0, 3).unwrap()
    );
}

#[test]
fn mix_parser_names_the_bad_entry() {
    let err = |s: &str| s.parse::<Mix>().unwrap_err();
    assert_eq!(err(""), MixError::Empty);
    assert_eq!(
        err("functional"),
        MixError::Malformed {
            entry: "functional".into()
        }
    );
    assert_eq!(
        err("functional=0.5,wiggles=0.5"),
        MixError::UnknownKind {
            entry: "wiggles=0.5".into()
        }
    );
    for bad in ["sines=0", "sines=-0.2", "sines=1.5", "sines=nan", "sines=x"] {
        assert_eq!(
            err(&format!("functional=0.5,{bad}")),
            MixError::BadShare { entry: bad.into() }
        );
    }
    assert_eq!(
        err("sines=0.5,sines=0.5"),
        MixError::Duplicate {
            entry: "sines=0.5".into()
        }
    );
    assert!(
        matches!(err("sines=0.5,line=0.4"), MixError::Sum { sum } if (sum - 0.9).abs() < 1e-12)
    );
    let m: Mix = " line = 0.25 ,functional=0.75".parse().unwrap();
    assert_eq!(m.shares(), [(Kind::Functional, 0.75), (Kind::Line, 0.25)]);
    assert!(!m.is_functional());
    assert!("functional=1".parse::<Mix>().unwrap().is_functional());
}

#[test]
fn mix_parser_property_round_trip_and_no_panics() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..2000 {
        // A random valid mix: random kinds, random positive weights normalised to 1.
        let mut kinds: Vec<Kind> = Kind::ALL
            .into_iter()
            .filter(|_| rng.random_bool(0.5))
            .collect();
        if kinds.is_empty() {
            kinds.push(Kind::Sines);
        }
        let w: Vec<f64> = kinds.iter().map(|_| rng.random_range(0.05..1.0)).collect();
        let sum: f64 = w.iter().sum();
        let text = (kinds.iter().zip(&w).rev())
            .map(|(k, w)| format!("{}={}", k.name(), w / sum))
            .collect::<Vec<_>>()
            .join(",");
        let m: Mix = text.parse().unwrap_or_else(|e| panic!("{text}: {e}"));
        assert_eq!(m.shares().len(), kinds.len());
        assert!(m.shares().windows(2).all(|p| p[0].0 < p[1].0));
        assert_eq!(m.to_string().parse::<Mix>().unwrap(), m, "{text}");
        // Mutations: never a panic; accepted only with shares that sum to 1.
        let mut bytes = text.into_bytes();
        let at = rng.random_range(0..bytes.len());
        bytes[at] = b",=.0x1 "[rng.random_range(0..7)];
        if let Ok(s) = String::from_utf8(bytes) {
            if let Ok(m) = s.parse::<Mix>() {
                let total: f64 = m.shares().iter().map(|(_, w)| w).sum();
                assert!((total - 1.0).abs() <= 1e-6 + 1e-12, "{s}: {m:?}");
            }
        }
    }
}
