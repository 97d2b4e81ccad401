//! The repository carries every reference file its tests read (`tests/fixtures/`, see its
//! README.md), so a bare clone passes `cargo test`. Where the project's data folder sits beside
//! the repository, each fixture must still equal the file it was copied from.

mod common;

use common::{fixture, matches_upstream_if_present, read_fixture};

/// (fixture, the same file in the data folder beside the repository).
const FIXTURES: [(&str, &str); 10] = [
    (
        "pinocchio/baxter_vectors.json",
        "robots/baxter_pinocchio_vectors.json",
    ),
    (
        "pinocchio/sawyer_vectors.json",
        "robots/sawyer_pinocchio_vectors.json",
    ),
    ("robots/baxter.urdf", "robots/baxter.urdf"),
    (
        "robots/baxter_common_LICENSE",
        "robots/baxter_common_LICENSE",
    ),
    ("robots/sawyer.urdf", "robots/sawyer.urdf"),
    ("robots/sawyer_LICENSE", "robots/sawyer_LICENSE"),
    ("dynonet/dwh_vectors.json", "dynonet/dwh_vectors.json"),
    ("scipy/signal_vectors.json", "testdata/signal_vectors.json"),
    ("regenerate.py", ""),
    ("requirements.txt", ""),
];

#[test]
fn every_fixture_is_in_the_repository() {
    for (rel, _) in FIXTURES {
        assert!(fixture(rel).is_file(), "tests/fixtures/{rel} is missing");
    }
    for (rel, _) in FIXTURES.iter().filter(|(rel, _)| rel.ends_with(".json")) {
        serde_json::from_slice::<serde_json::Value>(&read_fixture(rel))
            .unwrap_or_else(|e| panic!("tests/fixtures/{rel}: {e}"));
    }
}

#[test]
fn fixtures_equal_the_data_folder_when_present() {
    for (rel, upstream) in FIXTURES.iter().filter(|(_, up)| !up.is_empty()) {
        matches_upstream_if_present(rel, upstream);
    }
}

#[test]
fn each_urdf_travels_with_its_licence() {
    let baxter = String::from_utf8(read_fixture("robots/baxter_common_LICENSE")).unwrap();
    assert!(baxter.contains("Rethink Robotics") && baxter.contains("Redistribution"));
    let sawyer = String::from_utf8(read_fixture("robots/sawyer_LICENSE")).unwrap();
    assert!(sawyer.contains("Apache License") && sawyer.contains("Version 2.0"));
    let urdf = String::from_utf8(read_fixture("robots/sawyer.urdf")).unwrap();
    assert!(
        urdf.contains("see sawyer_LICENSE"),
        "the URDF names its licence file"
    );
}

/// The Sawyer fixtures are for the Sawyer-against-Pinocchio tests: the vectors describe the
/// fixture URDF's arm.
#[test]
fn sawyer_vectors_describe_the_sawyer_urdf() {
    let v: serde_json::Value =
        serde_json::from_slice(&read_fixture("pinocchio/sawyer_vectors.json")).unwrap();
    assert_eq!(v["meta"]["urdf"], "sawyer.urdf");
    assert_eq!(v["samples"].as_array().unwrap().len(), 20);
    let urdf = String::from_utf8(read_fixture("robots/sawyer.urdf")).unwrap();
    for joint in v["meta"]["joint_order"].as_array().unwrap() {
        let name = joint.as_str().unwrap();
        assert!(
            urdf.contains(&format!("<joint name=\"{name}\" type=\"revolute\">")),
            "{name}"
        );
    }
}
