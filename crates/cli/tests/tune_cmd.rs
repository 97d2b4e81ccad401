//! `foresight tune`: a given lead is written (to --out, the input left as it was); a lead or a
//! payload out of range, a missing dataset and a forward model are refused with their value
//! named and nothing written; one of `--data` or `--set` is required. (Tuning itself runs in
//! `reproduce --quick`'s end-to-end test and is checked against executions in eval's tests.)

mod common;

use common::{ok, refused, s};
use deploy::{testing, Arch, ModelFile};

#[test]
fn a_given_lead_is_written_and_bad_ones_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("m.safetensors");
    testing::model(Arch::FinDwh, 2, 4).save(&model).unwrap();
    let before = std::fs::read(&model).unwrap();
    let out = dir.path().join("led.safetensors");
    let text = ok(&[
        "tune",
        "--model",
        s(&model),
        "--set",
        "0.05",
        "--out",
        s(&out),
    ]);
    assert!(
        text.contains("lead 50.0 ms (was 0.0 ms), goal blend 0.6 × (D − 0.3 s), 0.1–1.5 s (was 0.6 × (D − 0.3 s), 0.1–1.5 s)"),
        "{text}"
    );
    assert_eq!(ModelFile::load(&out).unwrap().lead_s, 0.05);
    assert_eq!(
        std::fs::read(&model).unwrap(),
        before,
        "--out leaves the input alone"
    );

    let bad = dir.path().join("bad.safetensors");
    for value in ["-0.1", "2", "nan"] {
        let err = refused(&[
            "tune",
            "--model",
            s(&model),
            "--set",
            value,
            "--out",
            s(&bad),
        ]);
        assert!(
            err.contains("--set") && err.contains("lead_s"),
            "{value}: {err}"
        );
        assert!(!bad.exists(), "{value}: nothing written");
    }
    // The plant is checked before the dataset is read: a payload out of range is named.
    let missing = dir.path().join("none.fsd");
    let err = refused(&[
        "tune",
        "--model",
        s(&model),
        "--data",
        s(&missing),
        "--payload",
        "-1",
    ]);
    assert!(err.contains("payload") && err.contains("-1"), "{err}");
    let err = refused(&["tune", "--model", s(&model), "--data", s(&missing)]);
    assert!(err.contains("none.fsd"), "{err}");
    assert_eq!(
        std::fs::read(&model).unwrap(),
        before,
        "nothing written on a refusal"
    );
    let err = refused(&["tune", "--model", s(&model)]);
    assert!(err.contains("--data") && err.contains("--set"), "{err}");

    let fin = dir.path().join("fin.safetensors");
    testing::model(Arch::Fin, 2, 4).save(&fin).unwrap();
    let err = refused(&["tune", "--model", s(&fin), "--set", "0.05"]);
    assert!(err.contains("only inverse models"), "{err}");
    assert_eq!(ModelFile::load(&fin).unwrap().lead_s, 0.0);
}
