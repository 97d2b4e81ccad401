//! `foresight train --init`: fine-tuning a trained model writes a file that names its initial
//! model, and an initial model of another architecture or robot, or one that would be
//! overwritten, is refused with the file named and nothing written.

mod common;

use common::{ok, refused, s};
use deploy::ModelFile;
use std::path::Path;

#[test]
fn train_init_fine_tunes_a_model_and_refuses_one_that_does_not_fit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (baxter, sawyer) = (d.join("baxter.fsd"), d.join("sawyer.fsd"));
    for (profile, out) in [("baxter", &baxter), ("sawyer", &sawyer)] {
        ok(&[
            "collect",
            "--profile",
            profile,
            "--minutes",
            "0.3",
            "--payload",
            "0.5",
            "--out",
            s(out),
        ]);
    }
    let init = d.join("dwh.safetensors");
    let train = |data: &Path, model: &str, out: &Path, extra: &[&str]| {
        let mut args = vec![
            "train",
            "--model",
            model,
            "--data",
            s(data),
            "--epochs",
            "2",
        ];
        args.extend_from_slice(&["--quiet", "--out", s(out)]);
        args.extend_from_slice(extra);
        args.into_iter().map(String::from).collect::<Vec<_>>()
    };
    ok(&train(&baxter, "dwh", &init, &["--quick"]));

    let tuned = d.join("tuned.safetensors");
    let with_init = ["--init", s(&init)];
    let text = ok(&train(&baxter, "dwh", &tuned, &with_init));
    assert!(
        text.contains(&format!("fine-tuned from {}", init.display())),
        "{text}"
    );
    let m = ModelFile::load(&tuned).unwrap();
    let sha = &m.train.as_ref().unwrap().config["init_sha256"];
    assert_eq!(sha.as_str().map(str::len), Some(64), "{sha}");
    assert_eq!(m.norm, ModelFile::load(&init).unwrap().norm);

    let other = d.join("other.safetensors");
    let e = refused(&train(&baxter, "fc", &other, &with_init));
    assert!(
        e.contains(&format!(
            "--init {}: initial model: architecture is dwh, but the requested model is fc",
            init.display()
        )),
        "{e}"
    );
    let e = refused(&train(&sawyer, "dwh", &other, &with_init));
    assert!(e.contains("initial model: robot is baxter"), "{e}");
    assert!(e.contains("the data's is sawyer"), "{e}");
    let e = refused(&train(&baxter, "dwh", &init, &with_init));
    assert!(e.contains("is the model given with --init"), "{e}");
    let e = refused(&train(
        &baxter,
        "fin-dwh",
        &other,
        &["--init", s(&init), "--fin", s(&init)],
    ));
    assert!(e.contains("--fin") && e.contains("--init"), "{e}");
    assert!(!other.exists(), "nothing written");
}
