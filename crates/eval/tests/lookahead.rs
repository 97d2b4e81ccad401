//! A tiny lookahead study: one FIN, then DWH and FIN-DWH for k = 1 and 2 (and for k = 2 a
//! FIN-DWH reading two FIN steps), trained on a few seconds of data and evaluated on two
//! motions. Checks the rows, the models written, and the parameter counts against a hand count.

mod common;

use deploy::ModelFile;
use eval::{lookahead_study, EvalError};
use sim::{Mode, Profile};
use std::sync::{Arc, Mutex};

#[test]
fn the_study_trains_and_evaluates_each_method_for_each_lookahead() {
    let profile = Profile::baxter();
    let setup = common::setup(&profile, 5);
    let data = sim::dataset(&profile, 0.3, 3, Mode::PositionWId, 0.0, |_, _| {}).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let heard = Arc::new(Mutex::new(std::collections::BTreeSet::new()));
    let h = heard.clone();
    let on_epoch: eval::LookaheadEpoch = Arc::new(move |k, m, _| {
        h.lock().unwrap().insert((k, m.key()));
    });
    let err = lookahead_study(&setup, &data, &[1, 0], 1, 2, dir.path(), on_epoch.clone());
    assert!(matches!(
        err,
        Err(EvalError::InvalidOption {
            what: "lookahead",
            ..
        })
    ));
    let rows = lookahead_study(&setup, &data, &[1, 2], 1, 2, dir.path(), on_epoch).unwrap();
    let keys: Vec<(usize, &str, usize)> = rows
        .iter()
        .map(|r| (r.lookahead, r.method.as_str(), r.fin_steps))
        .collect();
    assert_eq!(
        keys,
        [
            (1, "dwh", 1),
            (1, "fin_dwh", 1),
            (2, "dwh", 1),
            (2, "fin_dwh", 1),
            (2, "fin_dwh", 2)
        ]
    );
    // G1 of both branches grows by (outputs 14) × (extra inputs 21) × (b and a, 2 each) per
    // branch when the window grows from 42 to 63 values, and by 14 inputs more for a second
    // FIN prediction.
    let grow = |inputs: usize| 2 * 14 * inputs * 4;
    let params: Vec<usize> = rows.iter().map(|r| r.params).collect();
    assert_eq!(
        params,
        [
            6_518,
            8_086,
            6_518 + grow(21),
            8_086 + grow(21),
            8_086 + grow(21 + 14)
        ]
    );
    for r in &rows {
        assert_eq!(r.summary.n, 2);
        assert!(r.summary.runtime_s.is_some() && r.summary.improvement_pct.is_some());
        let steps = match r.fin_steps {
            1 => String::new(),
            s => format!("_s{s}"),
        };
        let path = dir.path().join(format!(
            "lookahead/{}_k{}{steps}.safetensors",
            r.method, r.lookahead
        ));
        let m = ModelFile::load(&path).unwrap();
        assert_eq!((m.lookahead, m.fin_steps), (r.lookahead, r.fin_steps));
        if let Some(fin) = &m.fin {
            assert_eq!(fin.lookahead, 1, "one FIN with the paper's window");
        }
    }
    let heard = heard.lock().unwrap();
    for want in [(1, "fin"), (1, "dwh"), (2, "dwh"), (2, "fin_dwh")] {
        assert!(heard.contains(&want), "{want:?} in {heard:?}");
    }
}
