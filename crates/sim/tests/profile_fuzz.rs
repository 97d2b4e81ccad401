//! Mutation fuzzing of the plant profile parser (`sim::Profile::from_toml_str`) on the built-in
//! profiles' TOML text: a mutated profile is refused with a typed profile error naming its
//! origin, or accepted as a profile whose every number is finite and that writes back to TOML
//! and reads back equal; never a panic or a hang. The long run's counts are in BENCHMARKS.md ("Fuzzing").

#[path = "../../../tests/fuzz/mod.rs"]
mod fuzz;

use sim::{Profile, SimError, BAXTER_TOML, SAWYER_TOML};

/// Keys, tables and values of the profile format that mutations splice in.
const TOKENS: [&str; 24] = [
    "[rates]",
    "[settle]",
    "[controller]",
    "[sensor]",
    "physics_hz",
    "control_hz",
    "record_hz",
    "timeout_s",
    "dwell_s",
    "bits",
    "kp",
    "joint",
    "baxter_left",
    "sawyer_right",
    "position_w_id",
    "bezier",
    "linear",
    "4294967000",
    "1e12",
    "1e300",
    "[1.0, 2.0]",
    "[]",
    "\"s\"",
    "{ a = 1 }",
];

const ORIGIN: &str = "fuzz.toml";

/// Whether every float anywhere in `v` is finite.
fn all_finite(v: &toml::Value) -> bool {
    match v {
        toml::Value::Float(x) => x.is_finite(),
        toml::Value::Array(a) => a.iter().all(all_finite),
        toml::Value::Table(t) => t.values().all(all_finite),
        _ => true,
    }
}

#[test]
fn mutated_profiles_never_panic_and_accepted_ones_round_trip() {
    let seeds = [BAXTER_TOML, SAWYER_TOML];
    for s in seeds {
        Profile::from_toml_str(s, ORIGIN).expect("a built-in profile parses");
    }
    let s = fuzz::run(
        "plant profile",
        3000,
        seeds.as_slice(),
        |rng, seeds| {
            let seed = seeds[rng.below(seeds.len())];
            fuzz::mutate_text(rng, seed, &TOKENS, 64 * 1024)
        },
        |text: &String| match Profile::from_toml_str(text, ORIGIN) {
            Ok(p) => {
                let again = toml::to_string(&p).expect("an accepted profile writes as TOML");
                let value: toml::Value = toml::from_str(&again).expect("valid TOML");
                assert!(
                    all_finite(&value),
                    "a non-finite value was accepted:\n{again}"
                );
                let back = Profile::from_toml_str(&again, ORIGIN).expect("and reads back");
                assert_eq!(back, p);
                true
            }
            Err(
                e @ (SimError::ProfileParse { .. }
                | SimError::ProfileValue { .. }
                | SimError::ProfileJoints { .. }),
            ) => {
                assert!(e.to_string().starts_with("profile "), "{e}");
                false
            }
            Err(e) => panic!("not a profile error: {e:?}"),
        },
    );
    fuzz::assert_clean(&s);
}
