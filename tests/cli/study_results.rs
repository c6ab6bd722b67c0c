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

/// A `[[response]]` section takes the gust input with `gust = <speed>`
/// (not `deflection_deg`) and accelerometer outputs: a 2 ft/s upward gust
/// on mAEWing1's rigid model settles at `alpha = -2 / V` (the aircraft
/// rises with the air; 1e-12 relative), and the accelerometer at the cg
/// starts negative (an upward force: body z is down) and settles at 0.
#[test]
fn a_response_section_takes_the_gust_and_accelerometers() {
    let dir = std::env::temp_dir().join(format!("flexdyn-gust-study-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let study_text = |extra: &str| {
        format!(
            "name = \"gust\"\naircraft = \"{}/studies/maewing1.toml\"\n[[response]]\nname = \"gust\"\n\
             input = \"w_gust\"\noutputs = [\"alpha\", \"nz(x=0,y=0)\"]\nmodels = [\"rigid\"]\ngust = 2.0\n{extra}",
            env!("CARGO_MANIFEST_DIR")
        )
    };
    let path = dir.join("study.toml");
    std::fs::write(&path, study_text("")).unwrap();
    let s = study::load(&path).unwrap();
    let (doc, _) = study::run(&s).unwrap();
    let j = serde_json::to_value(doc.for_json()).unwrap();
    let r = &j["response"][0];
    assert_eq!(r["deflection"], 2.0);
    assert_eq!(r["deflection_unit"], "ft/s");
    let summary = r["models"][0]["summary"].as_array().unwrap();
    let v = s.vehicle.flight.speed;
    let alpha = summary[0]["steady_state"].as_f64().unwrap();
    assert!((alpha + 2.0 / v).abs() <= 1e-12 * (2.0 / v), "{alpha}");
    assert_eq!(summary[1]["unit"], "ft/s^2");
    assert!(summary[1]["peak"].as_f64().unwrap() < 0.0);
    assert!(summary[1]["steady_state"].as_f64().unwrap().abs() < 1e-9);
    // a deflection for the gust input is an error naming the section
    std::fs::write(&path, study_text("deflection_deg = 1.0\n")).unwrap();
    let e = study::run(&study::load(&path).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("deflection_deg") && e.contains("gust"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
