//! Initial weights: dynoNet's and PyTorch's defaults, drawn from a seeded ChaCha8 stream, so the
//! same seed gives the same model on every machine and thread count.

use deploy::{Init, Param, Params, Spec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Fresh parameters for `specs`, drawn from a ChaCha8 stream seeded with `seed`: LTI
/// coefficients uniform in (−0.01, 0.01), Linear weights and biases in ±1/√fan_in.
pub fn init(specs: &[Spec], seed: u64) -> Params {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let list = specs
        .iter()
        .map(|s| {
            let bound = match s.init {
                Init::Lti => 0.01,
                Init::Linear { fan_in } => 1.0 / (fan_in as f64).sqrt(),
            };
            let n: usize = s.shape.iter().product();
            let data = (0..n)
                .map(|_| rng.random_range(-bound..bound) as f32)
                .collect();
            Param {
                name: s.name.clone(),
                shape: s.shape.clone(),
                data,
            }
        })
        .collect();
    Params { list }
}
