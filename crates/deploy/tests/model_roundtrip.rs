//! A model file loads back with every statistic bit for bit, in a build of `deploy` alone
//! (the C and Python clients' build; the CLI's also links `learn`).

use deploy::{testing, Arch, ModelFile};

#[test]
fn statistics_load_back_bit_for_bit_without_the_trainer() {
    let mut m = testing::model(Arch::FinDwh, 7, 9);
    // Doubles whose shortest decimal form needs 17 digits, where a fast float parser rounds
    // the last digit wrongly.
    let mut z = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        z ^= z << 13;
        z ^= z >> 7;
        z ^= z << 17;
        (z >> 11) as f64 / (1u64 << 53) as f64
    };
    for v in m.norm.in_mean.iter_mut().chain(&mut m.norm.out_mean) {
        *v = (next() - 0.5) * 3.0;
    }
    for v in m.norm.in_std.iter_mut().chain(&mut m.norm.out_std) {
        *v = 0.05 + next();
    }
    m.dt = 0.1 + 0.2;
    m.fin.as_mut().expect("a FIN-DWH holds a FIN").dt = m.dt;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.safetensors");
    m.save(&path).unwrap();
    let back = ModelFile::load(&path).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (a, b) in [
        (&m.norm.in_mean, &back.norm.in_mean),
        (&m.norm.in_std, &back.norm.in_std),
        (&m.norm.out_mean, &back.norm.out_mean),
        (&m.norm.out_std, &back.norm.out_std),
    ] {
        assert_eq!(bits(a), bits(b));
    }
    assert_eq!(back.dt.to_bits(), m.dt.to_bits());
    assert!(back == m);
}
