//! `foresight tune`: a given lead is written (to --out, the input left as it was); a lead or a
//! payload out of range, a missing dataset and a forward model are refused with their value
//! named and nothing written; one of `--data` or `--set` is required; tuning on the plant
//! writes the lead and goal blend it prints, and nothing else. (Each tuning point is checked
//! against independent executions in eval's tests.)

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

#[test]
fn tuning_on_the_plant_writes_the_lead_and_blend_it_prints_and_leaves_the_input_alone() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (data, model, out) = (
        d.join("train.fsd"),
        d.join("fc.safetensors"),
        d.join("tuned.safetensors"),
    );
    let collect = [
        "collect",
        "--minutes",
        "0.3",
        "--seed",
        "5",
        "--out",
        s(&data),
    ];
    ok(&collect);
    let train = [
        "train",
        "--model",
        "fc",
        "--data",
        s(&data),
        "--epochs",
        "2",
    ];
    ok(&[&train[..], &["--quick", "--quiet", "--out", s(&model)]].concat());
    let before = std::fs::read(&model).unwrap();
    let text = ok(&[
        "tune",
        "--model",
        s(&model),
        "--data",
        s(&data),
        "--out",
        s(&out),
    ]);

    let kept: Vec<&str> = text.lines().filter(|l| l.ends_with("(kept)")).collect();
    assert_eq!(kept.len(), 2, "one lead and one blend kept: {text}");
    let tuned = ModelFile::load(&out).unwrap();
    let ms = format!("{:6.1} ms", tuned.lead_s * 1e3);
    assert!(
        kept[0].trim_start().starts_with(ms.trim_start()),
        "{ms}: {text}"
    );
    let blend = tuned.robot.goal_blend.to_string();
    assert!(kept[1].trim_start().starts_with(&blend), "{blend}: {text}");
    let arm = ModelFile::load(&model).unwrap().robot.goal_blend;
    assert!(
        text.contains(&format!(
            "lead {:.1} ms (was 0.0 ms), goal blend {blend} (was {arm})",
            tuned.lead_s * 1e3
        )),
        "{text}"
    );
    assert!((0.0..=0.1 + 1e-12).contains(&tuned.lead_s));
    assert_eq!(
        std::fs::read(&model).unwrap(),
        before,
        "--out leaves the input alone"
    );
    // Only the deployment settings change: same weights, same normalisation.
    let untuned = ModelFile::load(&model).unwrap();
    assert_eq!((tuned.params, tuned.norm), (untuned.params, untuned.norm));
}
