//! Foresight's own TOML robot format: the built-in files round-trip, and bad files are
//! rejected with the source named.

use robot::{Model, RobotError, RobotSpec};

const BAXTER: &str = include_str!("../models/baxter_left.toml");
const SAWYER: &str = include_str!("../models/sawyer_right.toml");

#[test]
fn built_in_files_round_trip_through_toml() {
    for (text, built_in) in [
        (BAXTER, Model::baxter_left()),
        (SAWYER, Model::sawyer_right()),
    ] {
        let spec = RobotSpec::from_toml_str(text, "built-in").unwrap();
        let again = toml::to_string(&spec).unwrap();
        let model = Model::from_spec(&RobotSpec::from_toml_str(&again, "again").unwrap()).unwrap();
        assert_eq!(model.joint_names(), built_in.joint_names());
        assert_eq!(model.limits(), built_in.limits());
        for i in 0..model.nq() {
            assert_eq!(model.body(i), built_in.body(i));
        }
    }
}

#[test]
fn malformed_or_unknown_fields_name_the_source() {
    let e = RobotSpec::from_toml_str("name = \"x\"\nbase = ", "arm.toml").unwrap_err();
    assert!(
        matches!(&e, RobotError::Spec { origin, .. } if origin == "arm.toml"),
        "{e}"
    );
    let typo = BAXTER.replacen("inertial = {", "inertia_l = {", 1);
    let e = RobotSpec::from_toml_str(&typo, "typo.toml").unwrap_err();
    assert!(e.to_string().contains("inertia_l"), "{e}");
    let typo = SAWYER.replacen("acceleration = 10.0", "accel = 10.0", 1);
    let e = RobotSpec::from_toml_str(&typo, "typo.toml").unwrap_err();
    assert!(e.to_string().contains("accel"), "{e}");
}
