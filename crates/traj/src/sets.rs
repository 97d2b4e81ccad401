//! Training and evaluation sets of generated motions, reproducible and provably disjoint.
//!
//! Motion `i` of a set is drawn from its own ChaCha8 stream: key = the user's seed, stream =
//! `(domain << 48) | i`, where the domain is 1 for functional training and 2 for functional
//! evaluation motions, and `16 + 2 k` (training) and `17 + 2 k` (evaluation) for the other
//! motion kinds, `k` = [`Kind::index`]. So
//! - a motion depends only on (domain, seed, index, speed, config), never on the order in
//!   which motions are generated: callers may generate them in parallel with [`motion`] and get
//!   the same set for any thread count;
//! - training and evaluation motions, and motions of different kinds, come from different
//!   random streams for every seed and index, so no evaluation motion repeats a training one,
//!   even with equal user seeds.
//!
//! Training motions cycle through [`SPEEDS`] (motion `i` at [`training_speed`]`(i)`), so the three
//! speeds have equal shares.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot::Model;

use crate::error::{check_positive, TrajError};
use crate::generator::{GenConfig, Generator, Sample};
use crate::kinds::{Kind, KindGen, Mix};

/// The maximum joint speeds of the training set (rad/s), in equal shares.
pub const SPEEDS: [f64; 3] = [0.6, 0.8, 1.0];

/// Which set a motion belongs to; each has its own family of random streams.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Domain {
    /// Functional training motions.
    Train,
    /// Functional evaluation motions.
    Eval,
    /// Training motions of another kind ([`Domain::of`] gives [`Domain::Train`] for functional).
    KindTrain(Kind),
    /// Evaluation motions of another kind.
    KindEval(Kind),
}

impl Domain {
    /// The stream family id (the bits above the motion index).
    pub fn id(self) -> u64 {
        match self {
            Domain::Train => 1,
            Domain::Eval => 2,
            Domain::KindTrain(k) => 16 + 2 * k.index(),
            Domain::KindEval(k) => 17 + 2 * k.index(),
        }
    }

    /// The training (`eval` false) or evaluation domain of `kind`: functional motions keep the
    /// streams of [`Domain::Train`] and [`Domain::Eval`].
    pub fn of(kind: Kind, eval: bool) -> Domain {
        match (kind, eval) {
            (Kind::Functional, false) => Domain::Train,
            (Kind::Functional, true) => Domain::Eval,
            (k, false) => Domain::KindTrain(k),
            (k, true) => Domain::KindEval(k),
        }
    }
}

/// Largest index a set may use (48 bits; the domain takes the bits above).
pub const MAX_INDEX: u64 = (1 << 48) - 1;

/// The random stream of motion `index` of `domain` for `seed`.
pub fn stream(domain: Domain, seed: u64, index: u64) -> Result<ChaCha8Rng, TrajError> {
    if index > MAX_INDEX {
        return Err(TrajError::OutOfRange {
            what: "motion index",
            value: index as f64,
            lower: 0.0,
            upper: MAX_INDEX as f64,
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream((domain.id() << 48) | index);
    Ok(rng)
}

/// Motion `index` of `domain` for `seed` at maximum joint speed `speed` (rad/s).
pub fn motion(
    gen: &mut Generator<'_>,
    domain: Domain,
    seed: u64,
    index: u64,
    speed: f64,
) -> Result<Sample, TrajError> {
    gen.sample(&mut stream(domain, seed, index)?, speed)
}

/// Maximum joint speed (rad/s) of training motion `index`: [`SPEEDS`] in turn.
pub fn training_speed(index: u64) -> f64 {
    SPEEDS[(index % SPEEDS.len() as u64) as usize]
}

/// Training motions at [`SPEEDS`] in equal shares, with a total duration of at least
/// `minutes` of robot time (a multiple of three motions; the paper uses 45 minutes).
pub fn training_set(
    model: &Model,
    cfg: &GenConfig,
    minutes: f64,
    seed: u64,
) -> Result<Vec<Sample>, TrajError> {
    check_positive("minutes", minutes)?;
    let mut gen = Generator::new(model, cfg.clone())?;
    let (mut out, mut total) = (Vec::new(), 0.0);
    while total < minutes * 60.0 || out.len() % SPEEDS.len() != 0 {
        let i = out.len();
        let s = motion(
            &mut gen,
            Domain::Train,
            seed,
            i as u64,
            training_speed(i as u64),
        )?;
        total += s.traj.duration();
        out.push(s);
    }
    Ok(out)
}

/// Motion `index` of `kind` from its training (`eval` false) or evaluation streams for `seed`,
/// made for maximum joint speed `speed` (rad/s; see [`Kind::speed`]).
pub fn kind_motion(
    gen: &mut KindGen<'_>,
    kind: Kind,
    eval: bool,
    seed: u64,
    index: u64,
    speed: f64,
) -> Result<Sample, TrajError> {
    gen.sample(
        kind,
        &mut stream(Domain::of(kind, eval), seed, index)?,
        speed,
    )
}

/// Training motions of the kinds of `mix`, each kind taking its share of at least `minutes` of
/// robot time (a multiple of three motions per kind, the speed-driven kinds at [`SPEEDS`] in
/// turn as in [`training_set`]), kinds one after another in [`Kind::ALL`] order. Functional
/// motions only (the default mix) give exactly [`training_set`].
pub fn mixed_training_set(
    model: &Model,
    cfg: &GenConfig,
    mix: &Mix,
    minutes: f64,
    seed: u64,
) -> Result<Vec<Sample>, TrajError> {
    if mix.is_functional() {
        return training_set(model, cfg, minutes, seed);
    }
    check_positive("minutes", minutes)?;
    let mut gen = KindGen::new(model, cfg.clone())?;
    let mut out = Vec::new();
    for &(kind, share) in mix.shares() {
        let (mut n, mut total) = (0u64, 0.0);
        while total < share * minutes * 60.0 || n % SPEEDS.len() as u64 != 0 {
            let s = kind_motion(&mut gen, kind, false, seed, n, training_speed(n))?;
            total += s.traj.duration();
            out.push(s);
            n += 1;
        }
    }
    Ok(out)
}

/// `n` evaluation motions of `kind` for maximum joint speed `speed` (rad/s; see
/// [`Kind::speed`]). Functional ones are those of [`eval_set`] with the settings of
/// [`crate::kinds::speed_config`].
pub fn kind_eval_set(
    model: &Model,
    cfg: &GenConfig,
    kind: Kind,
    n: usize,
    speed: f64,
    seed: u64,
) -> Result<Vec<Sample>, TrajError> {
    let mut gen = KindGen::new(model, cfg.clone())?;
    (0..n as u64)
        .map(|i| kind_motion(&mut gen, kind, true, seed, i, speed))
        .collect()
}

/// `n` evaluation motions at maximum joint speed `speed` (rad/s).
pub fn eval_set(
    model: &Model,
    cfg: &GenConfig,
    n: usize,
    speed: f64,
    seed: u64,
) -> Result<Vec<Sample>, TrajError> {
    let mut gen = Generator::new(model, cfg.clone())?;
    (0..n as u64)
        .map(|i| motion(&mut gen, Domain::Eval, seed, i, speed))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn training_set_has_equal_speed_shares_and_enough_time() {
        let model = Model::baxter_left();
        let set = training_set(&model, &GenConfig::default(), 45.0, 11).unwrap();
        let total: f64 = set.iter().map(|s| s.traj.duration()).sum();
        assert!(
            (2700.0..2700.0 + 3.0 * 4.5).contains(&total),
            "total {total} s"
        );
        assert_eq!(set.len() % 3, 0);
        for (k, &v) in SPEEDS.iter().enumerate() {
            assert_eq!(
                set.iter().filter(|s| s.speed == v).count(),
                set.len() / 3,
                "speed {k}"
            );
        }
        // Order independence: motion 7 alone equals motion 7 of the set.
        let mut gen = Generator::new(&model, GenConfig::default()).unwrap();
        assert_eq!(
            motion(&mut gen, Domain::Train, 11, 7, training_speed(7)).unwrap(),
            set[7]
        );
    }

    #[test]
    fn train_and_eval_are_disjoint_for_the_same_seed() {
        let model = Model::baxter_left();
        let cfg = GenConfig::default();
        let train = training_set(&model, &cfg, 3.0, 5).unwrap();
        let eval = eval_set(&model, &cfg, 30, 1.0, 5).unwrap();
        assert_eq!(eval.len(), 30);
        assert!(eval.iter().all(|s| s.speed == 1.0));
        let first = |s: &Sample| s.traj.pos.row(0).iter().copied().collect::<Vec<f64>>();
        for e in &eval {
            assert!(train
                .iter()
                .all(|t| first(t) != first(e) && t.traj.pos != e.traj.pos));
        }
        // Same inputs, same sets; another seed, other motions.
        assert_eq!(
            eval_set(&model, &cfg, 3, 1.0, 5).unwrap(),
            eval[..3].to_vec()
        );
        assert_ne!(
            eval_set(&model, &cfg, 3, 1.0, 6).unwrap(),
            eval[..3].to_vec()
        );
    }

    #[test]
    fn rejects_bad_input() {
        let model = Model::baxter_left();
        let cfg = GenConfig::default();
        assert!(matches!(
            training_set(&model, &cfg, 0.0, 1),
            Err(TrajError::NonPositive { .. })
        ));
        assert!(matches!(
            eval_set(&model, &cfg, 2, -1.0, 1),
            Err(TrajError::NonPositive { .. })
        ));
        assert!(matches!(
            stream(Domain::Eval, 1, MAX_INDEX + 1),
            Err(TrajError::OutOfRange { .. })
        ));
    }
}
