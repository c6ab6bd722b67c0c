//! `[results]` thinning: `results.json` without histories and branches is
//! much smaller and keeps every crossing and summary.

use flexdyn::study::{self, ResultsOptions};

#[test]
fn thinned_results_keep_points_and_summaries() {
    let mut s = study::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/studies/maewing2/study.toml"
    ))
    .unwrap();
    assert_eq!(s.study.results, ResultsOptions::default());
    let (full, _) = study::run(&s).unwrap();
    s.study.results = ResultsOptions {
        histories: false,
        branches: false,
    };
    let (thin, _) = study::run(&s).unwrap();
    let a = serde_json::to_value(full.for_json()).unwrap();
    let b = serde_json::to_value(thin.for_json()).unwrap();
    let (la, lb) = (a.to_string().len(), b.to_string().len());
    // histories and branches are most of the document
    assert!(lb * 5 < la, "thin {lb} vs full {la} bytes");
    assert_eq!(a["flutter"]["points"], b["flutter"]["points"]);
    assert!(b["flutter"]["tracked"]["branches"]
        .as_array()
        .unwrap()
        .is_empty());
    for (ra, rb) in a["response"]
        .as_array()
        .unwrap()
        .iter()
        .zip(b["response"].as_array().unwrap())
    {
        for (ma, mb) in ra["models"]
            .as_array()
            .unwrap()
            .iter()
            .zip(rb["models"].as_array().unwrap())
        {
            assert_eq!(ma["summary"], mb["summary"]);
            assert!(mb["t"].as_array().unwrap().is_empty());
            assert!(!ma["t"].as_array().unwrap().is_empty());
        }
    }
    // the report and charts are made from the full documents either way
    assert_eq!(
        thin.flutter.as_ref().unwrap().tracked.branches.len(),
        full.flutter.as_ref().unwrap().tracked.branches.len()
    );
}
