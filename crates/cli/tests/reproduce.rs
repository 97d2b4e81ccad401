//! End to end: `foresight reproduce --quick` on the built-in simulated Baxter writes a complete
//! report with finite numbers, and FIN-DWH beats the baseline on joint position error.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

/// Every number in a JSON tree (nulls, the documented "not applicable", are skipped).
fn numbers(v: &Value, path: &str, out: &mut Vec<(String, f64)>) {
    match v {
        Value::Number(n) => out.push((path.to_string(), n.as_f64().unwrap_or(f64::NAN))),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| numbers(x, &format!("{path}[{i}]"), out)),
        Value::Object(o) => o
            .iter()
            .for_each(|(k, x)| numbers(x, &format!("{path}.{k}"), out)),
        _ => {}
    }
}

fn mean(results: &Value, method: &str) -> f64 {
    results["methods"][method]["pos"]["mean"]
        .as_f64()
        .unwrap_or_else(|| panic!("results.json has no methods.{method}.pos.mean"))
}

fn is_png(path: &Path) -> bool {
    std::fs::read(path).is_ok_and(|b| b.len() > 1000 && b.starts_with(b"\x89PNG\r\n\x1a\n"))
}

#[test]
fn quick_reproduction_writes_every_table_and_figure_and_beats_the_baseline() {
    let dir = tempfile::tempdir().unwrap();
    let (out, work) = (dir.path().join("report"), dir.path().join("work"));
    let status = Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args(["reproduce", "--quick", "--out"])
        .arg(&out)
        .arg("--work")
        .arg(&work)
        .status()
        .unwrap();
    assert!(status.success(), "reproduce --quick failed: {status}");

    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    for heading in [
        "Table I",
        "Table II",
        "Table III",
        "Ablation",
        "Error against maximum joint speed",
        "Pre-grasp",
        "Discussion",
    ] {
        assert!(report.contains(heading), "REPORT.md lacks `{heading}`");
    }
    // Rust prints non-finite floats as these words; prose such as "inferior" is no match.
    let words: Vec<&str> = report
        .split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .collect();
    for bad in ["NaN", "inf"] {
        assert!(!words.contains(&bad), "REPORT.md contains `{bad}`");
    }
    let figures: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    assert!(figures.len() >= 4, "figures: {figures:?}");
    for f in &figures {
        assert!(is_png(f), "{} is not a PNG", f.display());
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        assert!(report.contains(&name), "REPORT.md does not show {name}");
    }

    let results: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    for m in ["baseline", "position", "fc", "rnn", "dwh", "fin_dwh"] {
        for key in ["pos", "vel", "eef_cm", "extra_s"] {
            assert!(
                results["methods"][m][key]["mean"].is_number(),
                "methods.{m}.{key}"
            );
        }
    }
    assert!(results["payload"].as_array().is_some_and(|a| !a.is_empty()));
    assert!(results["speed_sweep"]
        .as_array()
        .is_some_and(|a| !a.is_empty()));
    assert!(results["pregrasp"]["trials"]
        .as_u64()
        .is_some_and(|n| n > 0));
    let mut all = Vec::new();
    numbers(&results, "results", &mut all);
    assert!(all.len() > 100);
    for (path, v) in &all {
        assert!(v.is_finite(), "{path} = {v}");
    }

    // Every inverse model's lead and goal blend were tuned (quick: 2 seeds × FC, RNN, DWH,
    // FIN-DWH, and the ablation once): the lead within the 2-sample range, the blend one of
    // its curve's (the arm's rule first), and the model files carry what was kept.
    let rows = results["tuning"].as_array().expect("results.tuning");
    assert_eq!(rows.len(), 9, "{rows:?}");
    let arm = serde_json::to_value(record::GoalBlend::default()).unwrap();
    let plan = eval::BlendPlan::default().candidates.len();
    for row in rows {
        let lead = row["lead_s"].as_f64().unwrap();
        assert!((0.0..=0.1 + 1e-12).contains(&lead), "{row}");
        assert_eq!(row["lead_curve"].as_array().map(Vec::len), Some(9), "{row}");
        let blends = row["blend_curve"].as_array().unwrap();
        assert_eq!(blends[0]["rule"], arm, "{row}");
        assert_eq!(
            blends.len(),
            plan,
            "the arm's rule is one of the plan's: {row}"
        );
        assert!(
            blends.iter().any(|p| p["rule"] == row["goal_blend"]),
            "{row}"
        );
    }
    let primary = rows
        .iter()
        .find(|r| r["method"] == "fin_dwh" && r["seed"] == 1)
        .unwrap();
    let file = deploy::ModelFile::load(&work.join("fin_dwh.safetensors")).unwrap();
    assert_eq!(Some(file.lead_s), primary["lead_s"].as_f64());
    assert_eq!(
        serde_json::to_value(&file.robot.goal_blend).unwrap(),
        primary["goal_blend"]
    );

    let (base, fin_dwh) = (mean(&results, "baseline"), mean(&results, "fin_dwh"));
    assert!(
        fin_dwh < base,
        "FIN-DWH {fin_dwh:.4} rad does not beat the baseline {base:.4} rad"
    );
}
