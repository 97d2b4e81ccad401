//! The report writer on a small synthetic results struct: every table and figure is produced,
//! the PNGs decode, the JSON round-trips, the paper's numbers sit beside ours, improvements carry
//! one sign convention (positive = better than the baseline), runtimes are in microseconds,
//! a mean and its CI have the same decimals, and a NaN anywhere stops the writer before it
//! writes anything.

use eval::{
    write_report, AdaptationRow, AdaptationSummary, EefPaths, EvalError, ExampleData, Improvement,
    JointSeries, MethodSummary, PayloadRow, PregraspSummary, PregraspTrace, PregraspTrial, Results,
    RunInfo, SeedSpread, SpeedRow, Stat,
};
use std::collections::BTreeMap;
use std::path::Path;

fn st(mean: f64, ci95: f64) -> Stat {
    Stat { mean, ci95 }
}

/// A method whose four metrics are the paper's baseline scaled by `f` (runtime if learned).
fn method(f: f64, runtime: Option<f64>) -> MethodSummary {
    MethodSummary {
        n: 100,
        pos: st(0.069 * f, 0.006 * f),
        vel: st(0.325 * f, 0.028 * f),
        eef_cm: st(2.981 * f, 0.355 * f),
        extra_s: st(0.75 * f, 0.091 * f),
        vel_true: Some(st(0.2 * f, 0.02 * f)),
        vel_sensor: Some(st(0.15, 0.01)),
        runtime_s: runtime.map(|r| st(r, r / 10.0)),
        clamped_points: runtime.map(|_| 0),
        improvement_pct: None,
        // Learned rows: two training seeds, 2 % either side of the mean.
        seeds: runtime.map(|_| {
            let m = [0.069 * f, 0.325 * f, 2.981 * f, 0.75 * f];
            SeedSpread::of(vec![7, 8], vec![m.map(|v| 0.98 * v), m.map(|v| 1.02 * v)])
        }),
    }
}

fn synthetic() -> Results {
    let base = method(1.0, None);
    let mut methods = BTreeMap::new();
    for (key, f, rt) in [
        ("position", 2.2, None),
        ("fc", 0.7, Some(0.01)),
        ("rnn", 0.65, Some(0.02)),
        ("dwh", 0.6, Some(0.02)),
        ("fin_dwh", 0.4, Some(0.03)),
        ("fin_dwh_unfrozen", 0.5, Some(0.03)),
    ] {
        let mut m = method(f, rt);
        m.improvement_pct = Some(Improvement::over(base.metrics(), m.metrics()));
        methods.insert(key.to_string(), m);
    }
    methods.insert("baseline".to_string(), base);
    let mut payload = Vec::new();
    for kg in [0.25, 0.5, 1.1] {
        let b = st(0.07 + 0.03 * kg, 0.01);
        let o = st(0.04 + 0.02 * kg, 0.008);
        let row = |method: &str, pos: Stat, imp: Option<Improvement>| PayloadRow {
            kg,
            method: method.to_string(),
            n: 20,
            pos,
            vel: st(4.0 * pos.mean, 0.05),
            eef_cm: st(40.0 * pos.mean, 0.2),
            extra_s: st(0.5, 0.1),
            improvement_pct: imp,
        };
        let imp = Improvement::over(
            [
                b,
                st(4.0 * b.mean, 0.05),
                st(40.0 * b.mean, 0.2),
                st(0.5, 0.1),
            ],
            [
                o,
                st(4.0 * o.mean, 0.05),
                st(40.0 * o.mean, 0.2),
                st(0.5, 0.1),
            ],
        );
        payload.push(row("baseline", b, None));
        payload.push(row("fin_dwh", o, Some(imp)));
    }
    let mut speed_sweep = Vec::new();
    for k in 1..=7 {
        let speed = 0.2 * k as f64;
        for (method, f) in [("baseline", 1.0), ("fin_dwh", 0.5)] {
            speed_sweep.push(SpeedRow {
                speed,
                method: method.to_string(),
                n: 10,
                pos: st(0.06 * speed * f, 0.005),
                vel: st(0.3 * speed * f, 0.02),
                eef_cm: st(3.0 * speed * f, 0.3),
            });
        }
    }
    let trial = PregraspTrial {
        goal_m: [0.7, 0.3, 0.1],
        approach: [1.0, 0.0, 0.0],
        box_centre_m: [0.78, 0.3, 0.1],
        desired_clearance_m: 0.01,
        baseline_clearance_m: -0.02,
        fin_dwh_clearance_m: 0.004,
    };
    Results {
        run: RunInfo {
            profile: "baxter".into(),
            seed: 7,
            speed: 1.0,
            quick: true,
            joints: 7,
            training_seeds: vec![7, 8],
        },
        methods,
        payload,
        speed_sweep,
        pregrasp: Some(PregraspSummary {
            trials: 2,
            sphere_radius_m: 0.04,
            margin_m: 0.01,
            box_half_extents_m: [0.03, 0.05, 0.1],
            desired_collisions: 0,
            baseline_collisions: 1,
            fin_dwh_collisions: 0,
            baseline_clearance_cm: st(-1.0, 2.0),
            fin_dwh_clearance_cm: st(0.5, 0.3),
            per_trial: vec![trial.clone(), trial],
        }),
        kinds: None,
        lookahead: None,
        mixes: None,
        adaptation: None,
        tuning: None,
    }
}

fn examples() -> ExampleData {
    let (t, extra) = (70, 15);
    let sig = |n: usize, a: f64, phase: f64| -> Vec<f64> {
        (0..n).map(|i| a * (0.1 * i as f64 + phase).sin()).collect()
    };
    let path = |n: usize, off: f64| -> Vec<[f64; 3]> {
        (0..n)
            .map(|i| {
                [
                    0.6 + 0.003 * i as f64,
                    0.2 + off * (0.2 * i as f64).sin(),
                    0.1 + 0.001 * i as f64,
                ]
            })
            .collect()
    };
    ExampleData {
        index: 0,
        joint_name: "left_s0".into(),
        dt: 0.05,
        joint: JointSeries {
            pos_desired: sig(t, 0.8, 0.0),
            pos_baseline: sig(t + extra, 0.75, 0.2),
            pos_fin_dwh: sig(t + extra, 0.79, 0.05),
            pos_command: sig(t, 0.85, -0.05),
            vel_desired: sig(t, 0.08, 1.5),
            vel_baseline: sig(t + extra, 0.07, 1.7),
            vel_fin_dwh: sig(t + extra, 0.079, 1.55),
            vel_command: sig(t, 0.085, 1.45),
        },
        eef: EefPaths {
            desired_m: path(t, 0.0),
            baseline_m: path(t + extra, 0.03),
            fin_dwh_m: path(t + extra, 0.01),
        },
        pregrasp: Some(PregraspTrace {
            desired_m: (0..80)
                .map(|i| (0.05 * i as f64, 0.4 - 0.005 * i as f64 + 0.01))
                .collect(),
            baseline_m: (0..400)
                .map(|i| (0.01 * i as f64, 0.4 - 0.00105 * i as f64))
                .collect(),
            fin_dwh_m: (0..400)
                .map(|i| (0.01 * i as f64, 0.4 - 0.00098 * i as f64))
                .collect(),
        }),
    }
}

/// Decode a PNG and return (width, height, count of non-white pixels).
fn decode(path: &Path) -> (u32, u32, usize) {
    let bytes = std::fs::read(path).unwrap();
    assert!(
        bytes.len() > 1000,
        "{} is only {} bytes",
        path.display(),
        bytes.len()
    );
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} has no PNG signature",
        path.display()
    );
    let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8();
    let inked = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    (img.width(), img.height(), inked)
}

#[test]
fn writes_every_table_and_figure_with_finite_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let results = synthetic();
    write_report(dir.path(), &results, Some(&examples())).unwrap();

    for (name, w, h) in [
        ("fig_joint_s0.png", 1600, 900),
        ("fig_eef_path.png", 1100, 1200),
        ("fig_error_vs_speed.png", 1600, 560),
        ("fig_pregrasp.png", 1600, 520),
    ] {
        let (width, height, inked) = decode(&dir.path().join(name));
        assert_eq!((width, height), (w, h), "{name}");
        // Axes, labels and curves cover well over 1% of the canvas; a blank figure would not.
        assert!(
            inked > (w * h / 100) as usize,
            "{name}: only {inked} non-white pixels"
        );
    }

    let md = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
    for heading in [
        "Table I",
        "Table II",
        "Table III",
        "runtime",
        "Ablation",
        "maximum joint speed",
        "Pre-grasp",
        "Discussion",
    ] {
        assert!(md.contains(heading), "REPORT.md lacks {heading}");
    }
    for fig in [
        "fig_joint_s0.png",
        "fig_eef_path.png",
        "fig_error_vs_speed.png",
        "fig_pregrasp.png",
    ] {
        assert!(
            md.contains(&format!("]({fig})")),
            "REPORT.md does not link {fig}"
        );
    }
    // Ours and the paper's side by side, in the paper's `mean±ci (impr%)` layout.
    // Learned rows carry the spread of their seed means: 0.0276·0.04/√2 = 0.0008 rad.
    assert!(
        md.contains("| FIN-DWH | 0.0276±0.0024 (+60%); σ 0.0008 over 2 seeds |"),
        "{md}"
    );
    assert!(
        md.contains("Learned methods: 2 training seeds (7, 8)"),
        "{md}"
    );
    assert!(
        md.contains("FIN-DWH has the lower joint position error in 2 of 2: FIN-DWH is better than DWH in every seed"),
        "{md}"
    );
    // The simulator-only velocity diagnostic: FIN-DWH's true error 0.08 against 0.2.
    assert!(
        md.contains("| FIN-DWH | 0.130±0.011 (+60%) | 0.080±0.008 (+60%) | 0.150±0.010 |"),
        "{md}"
    );
    assert!(
        md.contains("0.0360±0.0033 (+48%)"),
        "paper's FIN-DWH cell missing"
    );
    assert!(md.contains("0.0690±0.0062 (—)"));
    assert!(md.contains("1 / 2"), "pre-grasp collision count missing");
    let words: Vec<&str> = md.split(|c: char| !c.is_alphanumeric()).collect();
    assert!(
        !words.iter().any(|w| *w == "NaN" || *w == "inf"),
        "non-finite text in the report"
    );
    // A generated, checkable sentence: 60% against the paper's 48% beats it by > 5 pp.
    assert!(
        md.contains("beats on joint position (+60% vs +48%)"),
        "{md}"
    );

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("results.json")).unwrap())
            .unwrap();
    assert_eq!(
        json["methods"]["fin_dwh"]["pos"]["mean"].as_f64().unwrap(),
        0.4 * 0.069
    );
    assert!(json["methods"]["fin_dwh"]["vel"]["ci95"].is_f64());
    assert_eq!(json["payload"].as_array().unwrap().len(), 6);
    assert_eq!(json["speed_sweep"].as_array().unwrap().len(), 14);
    assert_eq!(json["pregrasp"]["baseline_collisions"], 1);
    assert_eq!(json["pregrasp"]["trials"], 2);
    let back: Results = serde_json::from_value(json).unwrap();
    assert_eq!(back.methods.len(), results.methods.len());
    assert!((back.methods["rnn"].eef_cm.ci95 - results.methods["rnn"].eef_cm.ci95).abs() < 1e-15);
}

/// Every `mean±ci` in `text`: the decimals of the mean and of the CI.
fn pm_decimals(text: &str) -> Vec<(String, usize, usize)> {
    let decimals = |num: &str| num.split('.').nth(1).map_or(0, str::len);
    let mut out = Vec::new();
    for (i, _) in text.match_indices('±') {
        let before: String = text[..i]
            .chars()
            .rev()
            .take_while(|c| c.is_ascii_digit() || *c == '.')
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect();
        let after: String = text[i + '±'.len_utf8()..]
            .chars()
            .take_while(|c| c.is_ascii_digit() || *c == '.')
            .collect();
        if !before.is_empty() && !after.is_empty() {
            out.push((
                format!("{before}±{after}"),
                decimals(&before),
                decimals(&after),
            ));
        }
    }
    out
}

#[test]
fn one_sign_convention_microseconds_and_one_precision_per_number() {
    let dir = tempfile::tempdir().unwrap();
    let mut r = synthetic();
    // A 0 kg payload row: the payload effect is then measured on the same motions.
    let mut unloaded = r.payload[0].clone();
    unloaded.kg = 0.0;
    unloaded.pos = st(0.07, 0.01);
    r.payload.insert(0, unloaded);
    write_report(dir.path(), &r, None).unwrap();
    let md = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
    // The convention is stated, and both directions carry their sign: position mode (2.2×
    // the baseline's error) is worse, FIN-DWH (0.4×) better.
    assert!(md.contains("positive = better than the baseline"), "{md}");
    assert!(
        md.contains("| Position mode | 0.1518±0.0132 (-120%) |"),
        "{md}"
    );
    assert!(md.contains("| FIN-DWH | 0.0276±0.0024 (+60%); σ"), "{md}");
    // FIN-DWH (0.4) over DWH (0.6): an improvement of +33%, the paper's 0.036 over 0.040 +10%.
    assert!(
        md.contains("improves the joint position error over DWH alone by +33% (paper: +10%)"),
        "{md}"
    );
    // Relative differences that are not improvements are words, not signs.
    assert!(
        md.contains("extra time 0.75 vs 0.75 (level with the paper, inside the ±30% band)"),
        "{md}"
    );
    // 1.1 kg: 0.07 + 0.033 = 0.103 rad over the same motions' 0.07 rad, +47%.
    assert!(
        md.contains(
            "A 1.1 kg payload raises the baseline's joint position error by 47% over the same 20 \
             motions without payload (paper: 57%, its Table III over its Table I)."
        ),
        "{md}"
    );
    // Runtimes in whole microseconds (FC: 0.01 ± 0.001 s), in the table and the discussion.
    assert!(
        md.contains("| Method | Runtime, µs (this machine) | Paper, µs"),
        "{md}"
    );
    assert!(md.contains("| FC | 10000±1000 | 31000 | 0 |"), "{md}");
    assert!(md.contains("FC 10000±1000 µs (paper 31000 µs)"), "{md}");
    // The same decimals on both sides of every ±.
    let pairs = pm_decimals(&md);
    assert!(pairs.len() > 50, "{pairs:?}");
    for (text, mean_dp, ci_dp) in pairs {
        assert_eq!(mean_dp, ci_dp, "`{text}` mixes precisions");
    }

    // Without a 0 kg row the reference is Table I's baseline (0.069 rad): +49%.
    let dir = tempfile::tempdir().unwrap();
    write_report(dir.path(), &synthetic(), None).unwrap();
    let md = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
    assert!(
        md.contains("by 49% over Table I's baseline (100 motions without payload)"),
        "{md}"
    );
}

#[test]
fn nan_in_results_is_a_typed_error_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let mut results = synthetic();
    results.methods.get_mut("rnn").unwrap().vel.ci95 = f64::NAN;
    match write_report(dir.path(), &results, Some(&examples())) {
        Err(EvalError::NonFinite { field, .. }) => assert_eq!(field, "methods.rnn.vel.ci95"),
        other => panic!("expected NonFinite, got {other:?}"),
    }
    let mut results = synthetic();
    results.pregrasp.as_mut().unwrap().per_trial[1].fin_dwh_clearance_m = f64::INFINITY;
    match write_report(dir.path(), &results, None) {
        Err(EvalError::NonFinite { field, .. }) => {
            assert_eq!(field, "pregrasp.per_trial[1].fin_dwh_clearance_m")
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    let mut results = synthetic();
    results.tuning = Some(vec![tune_row()]);
    results.tuning.as_mut().unwrap()[0].lead_curve[1][1] = f64::NAN;
    match write_report(dir.path(), &results, None) {
        Err(EvalError::NonFinite { field, .. }) => {
            assert_eq!(field, "tuning[0].lead_curve[1][1]")
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    let mut results = synthetic();
    results.tuning = Some(vec![tune_row()]);
    results.tuning.as_mut().unwrap()[0].blend_curve[1].extra_s = f64::INFINITY;
    match write_report(dir.path(), &results, None) {
        Err(EvalError::NonFinite { field, .. }) => {
            assert_eq!(field, "tuning[0].blend_curve[1].extra_s")
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    let mut ex = examples();
    ex.eef.baseline_m[3][1] = f64::NAN;
    match write_report(dir.path(), &synthetic(), Some(&ex)) {
        Err(EvalError::NonFinite { field, .. }) => assert_eq!(field, "examples.eef.baseline_m"),
        other => panic!("expected NonFinite, got {other:?}"),
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "files were written despite the error"
    );
}

#[test]
fn report_without_optional_parts_still_renders() {
    let dir = tempfile::tempdir().unwrap();
    let mut results = synthetic();
    results.payload.clear();
    results.speed_sweep.clear();
    results.pregrasp = None;
    results
        .methods
        .retain(|k, _| k == "baseline" || k == "fin_dwh");
    write_report(dir.path(), &results, None).unwrap();
    let md = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
    assert!(md.contains("Table I") && !md.contains("Table III") && !md.contains("Ablation"));
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn discussion_explains_a_swapped_ranking_and_judges_extra_time_by_its_own_band() {
    let mut r = synthetic();
    // DWH a little ahead of FIN-DWH (0.0276 rad), within both intervals: the paper's order of
    // the two is swapped, and the data cannot tell them apart.
    r.methods.get_mut("dwh").unwrap().pos = st(0.0268, 0.0024);
    // +28% extra time: outside a ±25% band, inside the extra time's ±30%.
    r.methods.get_mut("baseline").unwrap().extra_s = st(0.96, 0.09);
    let dir = tempfile::tempdir().unwrap();
    write_report(dir.path(), &r, None).unwrap();
    let md = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
    assert!(md.contains("(different order)"), "{md}");
    assert!(
        md.contains(
            "Swapped against the paper: FIN-DWH 0.0276 vs DWH 0.0268 rad, intervals overlap: \
             100 trajectories do not resolve this order."
        ),
        "{md}"
    );
    assert!(
        md.contains("extra time 0.96 vs 0.75 (28% above the paper, inside the ±30% band)"),
        "{md}"
    );
    assert!(
        md.contains("(level with the paper, inside the ±25% band)"),
        "{md}"
    );
}

#[test]
fn calibration_table_brackets_the_papers_values_without_padding_inside() {
    use eval::calibrate::{CalibrationReport, Figures, Targets};
    let f = |k: f64| Figures {
        pos: st(0.0811 * k, 0.0045),
        vel: st(0.301 * k, 0.016),
        eef_cm: st(2.70 * k, 0.26),
        extra_s: st(0.81 * k, 0.14),
    };
    let report = CalibrationReport {
        targets: Targets::Paper,
        baseline: f(1.0),
        position_mode: f(2.5),
        speed_sweep: Vec::new(),
        payload: Vec::new(),
    };
    let table = report.table();
    let baseline = table
        .lines()
        .find(|l| l.starts_with("position_w_id"))
        .unwrap();
    for cell in ["(0.069)", "(0.325)", "(2.981)", "(0.75)"] {
        assert!(baseline.contains(cell), "{baseline}");
    }
    let position = table.lines().find(|l| l.starts_with("position ")).unwrap();
    assert!(
        position.contains("(0.157)") && position.contains("(-)"),
        "{position}"
    );
    assert!(!table.contains(" )"), "padding inside brackets:\n{table}");
}

#[test]
fn the_lookahead_table_renders_its_rows_and_old_results_load_without_it() {
    let dir = tempfile::tempdir().unwrap();
    let mut results = synthetic();
    let row = |k: usize, method: &str, s: usize, f: f64| eval::LookaheadRow {
        lookahead: k,
        method: method.into(),
        fin_steps: s,
        params: 1000 + k,
        summary: method_summary_with_improvement(f),
    };
    results.lookahead = Some(vec![
        row(1, "dwh", 1, 0.8),
        row(1, "fin_dwh", 1, 0.6),
        row(5, "fin_dwh", 1, 0.5),
        row(5, "fin_dwh", 5, 0.5),
    ]);
    // An ILC with no error at all: the gap is the baseline's error, half of it closed at 0.5.
    results.methods.insert("ilc".into(), method(0.0, None));
    write_report(dir.path(), &results, None).unwrap();
    let md = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
    assert!(md.contains("### Lookahead windows"), "{md}");
    // The gap table lists k > 1 beside the paper's rows (k = 1 is those rows).
    assert!(
        md.contains("| FIN-DWH, lookahead k = 5 (training seeds 7, 8) | 50% | 50% | 50% | 50% |"),
        "{md}"
    );
    assert!(
        md.contains(
            "| FIN-DWH, 5 FIN steps, lookahead k = 5 (training seeds 7, 8) | 50% | 50% | 50% | 50% |"
        ),
        "{md}"
    );
    assert!(!md.contains("lookahead k = 1 "), "{md}");
    // k, name, parameters, then the position cell with its improvement over the baseline and
    // the spread of the two seeds' means (±2 % of 0.0552: sd 0.0552·0.02·√2 = 0.0016).
    for cells in [
        "| 1 | DWH | 1001 | 0.0552±0.0048 (+20%); σ 0.0016 over 2 seeds |",
        "| 5 | FIN-DWH | 1005 | 0.0345±0.0030 (+50%); σ 0.0010 over 2 seeds |",
        "| 5 | FIN-DWH, 5 FIN steps | 1005 | 0.0345±0.0030 (+50%); σ 0.0010 over 2 seeds |",
        "Training seeds 7, 8: each row is over the per-trajectory mean across seeds",
        // Both seeds of FIN-DWH (0.6) lie below DWH's (0.8) at k = 1; k = 5 has no DWH row.
        "FIN-DWH against DWH on joint position, per k:\n\n- k = 1: Per training seed, FIN-DWH has the lower joint position error in 2 of 2: FIN-DWH is better than DWH in every seed: the order holds over seeds.",
    ] {
        assert!(md.contains(cells), "lacks {cells}:\n{md}");
    }
    assert!(!md.contains("- k = 5:"), "{md}");
    // Rows written before the study had seeds: the run's seed names them, and no σ or order.
    let mut unseeded = results.clone();
    for row in unseeded.lookahead.as_mut().unwrap() {
        row.summary.seeds = None;
    }
    write_report(&dir.path().join("unseeded"), &unseeded, None).unwrap();
    let md = std::fs::read_to_string(dir.path().join("unseeded/REPORT.md")).unwrap();
    assert!(
        md.contains("| FIN-DWH, lookahead k = 5 (training seed 7) | 50% |"),
        "{md}"
    );
    assert!(
        md.contains("| 1 | DWH | 1001 | 0.0552±0.0048 (+20%) |"),
        "{md}"
    );
    assert!(
        !md.contains("per k:") && !md.contains("Training seeds 7"),
        "{md}"
    );
    let json = std::fs::read_to_string(dir.path().join("results.json")).unwrap();
    let back: Results = serde_json::from_str(&json).unwrap();
    assert_eq!(back, results);
    // A row written before FIN steps existed reads as the paper's one step.
    let mut old = serde_json::to_value(&results.lookahead.as_ref().unwrap()[3]).unwrap();
    old.as_object_mut().unwrap().remove("fin_steps");
    let old: eval::LookaheadRow = serde_json::from_value(old).unwrap();
    assert_eq!(old.fin_steps, 1);
    // A NaN in the study is named by its path.
    results.lookahead.as_mut().unwrap()[1].summary.vel.mean = f64::NAN;
    match results.check_finite() {
        Err(EvalError::NonFinite { field, .. }) => {
            assert_eq!(field, "lookahead[1].summary.vel.mean")
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    // Without the study: no key in results.json, no section, and a file without it loads.
    let results = synthetic();
    let json = serde_json::to_string(&results).unwrap();
    assert!(!json.contains("lookahead"));
    assert_eq!(serde_json::from_str::<Results>(&json).unwrap(), results);
    write_report(dir.path(), &results, None).unwrap();
    let md = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
    assert!(!md.contains("Lookahead"));
}

/// [`method`] at `f` times the baseline, with its improvement over the baseline (f = 1).
fn method_summary_with_improvement(f: f64) -> MethodSummary {
    let [pos, vel, eef_cm, extra_s] =
        [0.069, 0.325, 2.981, 0.75].map(|b: f64| Some(eval::improvement_pct(b, b * f).unwrap()));
    MethodSummary {
        improvement_pct: Some(Improvement {
            pos,
            vel,
            eef_cm,
            extra_s,
        }),
        ..method(f, Some(2e-4))
    }
}

/// An adaptation study whose no-payload reference is 0.030 rad: 1 minute of logs leaves the
/// payload error 50 % above it, 5 minutes 18 % above (inside the 20 %). With the
/// payload the baseline → ILC gap is 0.09 − 0.02 = 0.07 rad, so the unadapted model closes
/// 43 % of it, 1 minute 64 % and 5 minutes 78 %; without it the gap is 0.08 − 0.01 and the
/// unadapted model closes 71 %. The 5-minute payload head (0.033 rad) is 10 % above the
/// reference and closes 81 % of the payload gap; without the payload (0.07) it is 133 % above.
/// The refined head (0.031) is 3 % above and closes 84 %; without the payload (0.05) 67 % above.
fn adaptation() -> AdaptationSummary {
    let row = |minutes: f64, trajectories, payload: f64, no_payload: f64| AdaptationRow {
        minutes,
        trajectories,
        epochs: 40,
        best_epoch: 31,
        payload: st(payload, 0.002),
        no_payload: st(no_payload, 0.001),
        head: None,
        refined: None,
    };
    let mut five = row(5.0, 90, 0.0354, 0.0306);
    five.head = Some(eval::HeadStats {
        payload: st(0.033, 0.002),
        no_payload: st(0.07, 0.003),
    });
    five.refined = Some(eval::HeadStats {
        payload: st(0.031, 0.002),
        no_payload: st(0.05, 0.003),
    });
    AdaptationSummary {
        payload_kg: 1.1,
        n: 20,
        data_seed: 8,
        baseline_payload: st(0.09, 0.01),
        unadapted_payload: st(0.06, 0.004),
        unadapted_no_payload: st(0.03, 0.001),
        rows: vec![row(1.0, 18, 0.045, 0.0297), five],
        limits: Some(eval::AdaptationLimits {
            ilc_payload: st(0.02, 0.001),
            ilc_no_payload: st(0.01, 0.001),
            baseline_no_payload: st(0.08, 0.005),
        }),
    }
}

#[test]
fn adaptation_is_reported_against_the_no_payload_error_and_old_results_still_load() {
    let dir = tempfile::tempdir().unwrap();
    let mut results = synthetic();
    let old_json = serde_json::to_string(&results).unwrap();
    assert!(!old_json.contains("adaptation"), "absent when not run");
    let old: Results = serde_json::from_str(&old_json).unwrap();
    assert_eq!(old.adaptation, None);

    results.adaptation = Some(adaptation());
    write_report(dir.path(), &results, None).unwrap();
    let md = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
    assert!(md.contains("### Payload adaptation: FIN-DWH adapted to 1.1 kg logs"));
    for row in [
        "| 0 (unadapted) | — | — | 0.0600±0.0040 | 43% | 100% above | 0.0300±0.0010 | — |",
        "| 1 | 18 | fine-tune, 40 epochs (kept 31) | 0.0450±0.0020 | 64% | 50% above | 0.0297±0.0010 | 1% below |",
        "| 5 | 90 | fine-tune, 40 epochs (kept 31) | 0.0354±0.0020 | 78% | 18% above | 0.0306±0.0010 | 2% above |",
        "| 5 | 90 | payload head | 0.0330±0.0020 | 81% | 10% above | 0.0700±0.0030 | 133% above |",
        "| 5 | — | payload head, refined from its own runs | 0.0310±0.0020 | 84% | 3% above | 0.0500±0.0030 | 67% above |",
        "| ILC (oracle, not deployable) | — | — | 0.0200±0.0010 | 100% | 33% below | 0.0100±0.0010 | 67% below |",
        "the unadapted FIN-DWH closes 71% of the no-payload baseline → ILC gap (0.0800 → 0.0100 rad)",
        "each model's share of the gap with the payload (0.0900 → 0.0200 rad)",
    ] {
        assert!(md.contains(row), "REPORT.md lacks {row}:\n{md}");
    }
    assert!(
        md.contains(
            "after 5 minutes: fine-tune **met** (18% above it); payload head **met** (10% above it); refined payload head **met** (3% above it)."
        ),
        "{md}"
    );
    let json = std::fs::read_to_string(dir.path().join("results.json")).unwrap();
    let back: Results = serde_json::from_str(&json).unwrap();
    assert_eq!(back, results);

    let mut a = adaptation();
    a.rows[1].payload.mean = 0.0361; // 20.3 % above
    a.limits = None; // a study from before the limits were measured
    results.adaptation = Some(a);
    write_report(dir.path(), &results, None).unwrap();
    let md = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
    assert!(md.contains("fine-tune **not met** (20% above it)"), "{md}");
    assert!(
        md.contains("| 5 | 90 | fine-tune, 40 epochs (kept 31) | 0.0361±0.0020 | — | 20% above |"),
        "{md}"
    );
    assert!(!md.contains("ILC (oracle, not deployable) | — | —"), "{md}");
    let json = serde_json::to_string(&results).unwrap();
    assert!(!json.contains("limits"), "left out when not measured");
    assert_eq!(serde_json::from_str::<Results>(&json).unwrap(), results);

    let mut nan = adaptation();
    nan.rows[1].no_payload.ci95 = f64::NAN;
    results.adaptation = Some(nan);
    let e = write_report(&dir.path().join("nan"), &results, None).unwrap_err();
    assert!(
        matches!(&e, EvalError::NonFinite { field, .. } if field == "adaptation.rows[1].no_payload.ci95"),
        "{e}"
    );
    let mut nan = adaptation();
    nan.rows[1].head.as_mut().unwrap().payload.mean = f64::NAN;
    results.adaptation = Some(nan);
    let e = write_report(&dir.path().join("nan_head"), &results, None).unwrap_err();
    assert!(
        matches!(&e, EvalError::NonFinite { field, .. } if field == "adaptation.rows[1].head.payload.mean"),
        "{e}"
    );
    let mut nan = adaptation();
    nan.rows[1].refined.as_mut().unwrap().no_payload.ci95 = f64::NAN;
    results.adaptation = Some(nan);
    let e = write_report(&dir.path().join("nan_refined"), &results, None).unwrap_err();
    assert!(
        matches!(&e, EvalError::NonFinite { field, .. } if field == "adaptation.rows[1].refined.no_payload.ci95"),
        "{e}"
    );
    let mut nan = adaptation();
    nan.limits.as_mut().unwrap().ilc_payload.mean = f64::INFINITY;
    results.adaptation = Some(nan);
    let e = write_report(&dir.path().join("inf"), &results, None).unwrap_err();
    assert!(
        matches!(&e, EvalError::NonFinite { field, .. } if field == "adaptation.limits.ilc_payload.mean"),
        "{e}"
    );
}

#[test]
fn the_mix_table_names_the_mix_whose_worst_kind_is_best() {
    let kind = |name: &str, f: f64| eval::KindRow {
        kind: name.into(),
        speed: 1.0,
        methods: BTreeMap::from([("fin_dwh".to_string(), method_summary_with_improvement(f))]),
        no_later: BTreeMap::new(),
    };
    let row = |mix: &str, a: f64, b: f64| eval::MixRow {
        mix: mix.into(),
        trajectories: 9,
        suite: eval::KindsSummary {
            n: 30,
            speed: 1.0,
            kinds: vec![kind("functional", a), kind("line", b)],
        },
    };
    let mut results = synthetic();
    // Improvements 100 (1 − f): the first mix is better on functional motions (+70 % against
    // +60 %) but worse on lines (+20 % against +50 %), so the second generalises better.
    results.mixes = Some(vec![
        row("functional=1", 0.3, 0.8),
        row("functional=0.5,line=0.5", 0.4, 0.5),
    ]);
    let dir = tempfile::tempdir().unwrap();
    write_report(dir.path(), &results, None).unwrap();
    let md = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
    assert!(
        md.contains("| Training mix | trajectories | functional | line | worst kind |"),
        "{md}"
    );
    assert!(
        md.contains("| `functional=1` | 9 | +70% | +20% | +20% |"),
        "{md}"
    );
    assert!(
        md.contains("Best: `functional=0.5,line=0.5` (worst kind +50%)."),
        "{md}"
    );
}

/// FIN-DWH of seed 7: its lead kept at 50 ms of the curve 0, 25, 50, 75 ms, then its goal
/// blend 0.8 × (D − 0.5 s) kept over the arm's rule.
fn tune_row() -> eval::TuneRow {
    let arm = record::GoalBlend::default();
    let later = record::GoalBlend {
        decel_share: 0.8,
        decel_offset_s: 0.5,
        ..arm.clone()
    };
    eval::TuneRow {
        method: "fin_dwh".into(),
        seed: 7,
        lead_s: 0.05,
        lead_curve: vec![
            [0.0, 0.0231],
            [0.025, 0.0207],
            [0.05, 0.0195],
            [0.075, 0.0199],
        ],
        goal_blend: later.clone(),
        blend_curve: vec![
            eval::BlendPoint {
                rule: arm,
                pos: 0.0195,
                extra_s: 0.104,
            },
            eval::BlendPoint {
                rule: later,
                pos: 0.0196,
                extra_s: 0.057,
            },
        ],
    }
}

#[test]
fn the_tuning_table_shows_each_models_lead_and_blend_with_what_they_bought() {
    let dir = tempfile::tempdir().unwrap();
    let mut r = synthetic();
    let md = |r: &Results| {
        write_report(dir.path(), r, None).unwrap();
        std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap()
    };
    assert!(
        !md(&r).contains("Deployment tuning"),
        "no section without tuning"
    );
    r.tuning = Some(vec![tune_row()]);
    let text = md(&r);
    assert!(
        text.contains("### Deployment tuning: correction lead and goal blend"),
        "{text}"
    );
    assert!(
        text.contains(
            "| fin_dwh | 7 | 50.0 | 0.0231 | 0.0195 | 0.8 × (D − 0.5 s), 0.1–1.5 s | 0.104 | 0.057 |"
        ),
        "{text}"
    );
    // results.json keeps the rows; files written before the tuning load without them.
    let json = std::fs::read_to_string(dir.path().join("results.json")).unwrap();
    let back: Results = serde_json::from_str(&json).unwrap();
    assert_eq!(back.tuning, r.tuning);
    let mut old: serde_json::Value = serde_json::from_str(&json).unwrap();
    old.as_object_mut().unwrap().remove("tuning");
    let old: Results = serde_json::from_value(old).unwrap();
    assert!(old.tuning.is_none());
}
