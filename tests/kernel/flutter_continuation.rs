//! Sweeps by continuation (`Method::Continuation`, issue 12 part 3)
//! against the fixed grid: the same crossings (kind, direction, branch
//! name, speed to 1e-6 kt, frequency) on every shipped aircraft (the
//! mAEWing1/2 and GeRi data) and on random aircraft (3-10 modes, several seeds);
//! the locus at the accepted speeds equals a fresh decomposition there;
//! a bad method name is a typed error.

use flexdyn::analysis::flutter::{flutter, FlutterError, FlutterSweep, Method, SweepOptions};
use flexdyn::linalg::eigen;
use flexdyn::model::{state_matrix, ModelKind};
use flexdyn::vehicle::Vehicle;

/// Sweep on the grid and by continuation (the CLI's defaults, 30-160 kt
/// from 0.5 kt, crossings converged to 1e-7 kt as `flexdyn flutter` does).
fn both(v: &Vehicle<f64>, kind: ModelKind) -> (FlutterSweep, FlutterSweep) {
    let kt = v.units.speed_per_kt();
    let mut opts = SweepOptions::new(30.0 * kt, 160.0 * kt, 0.5 * kt);
    opts.tol = 1e-7 * kt;
    let grid = flutter(v, kind, &opts, &mut |_, _| {}).expect("grid sweep");
    opts.method = Method::Continuation;
    let cont = flutter(v, kind, &opts, &mut |_, _| {}).expect("continuation sweep");
    assert_eq!(
        (grid.method, cont.method),
        (Method::Grid, Method::Continuation)
    );
    (grid, cont)
}

/// Same crossings: each is converged to 1e-7 kt from its bracket, so two
/// sweeps that bracket the same root agree to well within 1e-6 kt; the
/// frequency of the same root then agrees to ~1e-7 relative (1e-6 Hz
/// stated, the table prints 1e-4).
fn same_crossings(what: &str, kt: f64, a: &FlutterSweep, b: &FlutterSweep) {
    let show = |s: &FlutterSweep| {
        s.points
            .iter()
            .map(|p| {
                format!(
                    "{} {} {:?} {:.7} {:.6}",
                    p.branch,
                    p.kind.name(),
                    p.direction,
                    p.speed / kt,
                    p.frequency_hz
                )
            })
            .collect::<Vec<_>>()
    };
    let msg = || format!("{what}: grid {:#?} vs continuation {:#?}", show(a), show(b));
    assert_eq!(a.points.len(), b.points.len(), "{}", msg());
    for (p, q) in a.points.iter().zip(&b.points) {
        assert!(
            p.kind == q.kind
                && p.direction == q.direction
                && p.branch == q.branch
                && p.converged
                && q.converged
                && (p.speed - q.speed).abs() < 1e-6 * kt
                && (p.frequency_hz - q.frequency_hz).abs() < 1e-6,
            "{}",
            msg()
        );
    }
}

/// Every reported eigenvalue at every accepted continuation speed is an
/// eigenvalue of a fresh decomposition of `A(V)` there (to 1e-9 of the
/// spectrum's scale: both are backward-stable decompositions of the same
/// matrix, the dual assembly's real part being the f64 assembly), each
/// used once per speed; the speeds increase from `from` to `to`.
fn locus_is_fresh(what: &str, v: &Vehicle<f64>, kind: ModelKind, s: &FlutterSweep) {
    let (from, to) = (s.speeds[0], *s.speeds.last().unwrap());
    let kt = v.units.speed_per_kt();
    assert!(
        (from - 30.0 * kt).abs() < 1e-12 && (to - 160.0 * kt).abs() < 1e-9,
        "{what}"
    );
    assert!(s.speeds.windows(2).all(|w| w[1] > w[0]), "{what}");
    let mut fixed = v.clone();
    fixed.flight.air = flexdyn::vehicle::Air::Density(v.density());
    for (k, &speed) in s.speeds.iter().enumerate() {
        let a = state_matrix(&fixed.at_speed(speed), kind).unwrap();
        let e = eigen(&a).unwrap();
        let scale = e.values.iter().map(|z| z.norm()).fold(1.0, f64::max);
        let mut used = vec![false; e.len()];
        for br in &s.branches {
            let z = nalgebra::Complex::new(br.re[k], br.im[k]);
            let (j, d) = (0..e.len())
                .filter(|&j| !used[j])
                .map(|j| (j, (e.values[j] - z).norm()))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .unwrap();
            used[j] = true;
            assert!(
                d < 1e-9 * scale,
                "{what}: branch {} at {speed}: {z} vs {}",
                br.name,
                e.values[j]
            );
        }
    }
}

fn shipped_aircraft() -> Vec<(String, Vehicle<f64>)> {
    flexdyn::testing::shipped_aircraft()
        .expect("the studies folders are readable")
        .into_iter()
        .map(|(f, v)| (f.display().to_string(), v))
        .collect()
}

#[test]
fn shipped_aircraft_same_crossings() {
    let all = shipped_aircraft();
    // geri, geri_schmidt, maewing1, maewing2, maewing2_calibrated at least
    assert!(all.len() >= 5, "{} aircraft", all.len());
    for (name, v) in &all {
        let kt = v.units.speed_per_kt();
        for kind in [ModelKind::Elastic, ModelKind::Rigid] {
            let (grid, cont) = both(v, kind);
            let what = format!("{name} {kind:?}");
            same_crossings(&what, kt, &grid, &cont);
            locus_is_fresh(&what, v, kind, &cont);
            eprintln!(
                "{what}: {} crossings; speeds {} (grid {}), refinements {} (grid {}), {:?} / {:?}",
                cont.points.len(),
                cont.speeds.len(),
                grid.speeds.len(),
                cont.refinements,
                grid.refinements,
                cont.tracking,
                grid.tracking
            );
        }
    }
}

#[test]
fn random_aircraft_same_crossings() {
    let (mut cont_speeds, mut grid_speeds) = (0, 0);
    for n in 3..=10 {
        for seed in 1..=3 {
            let v = flexdyn::testing::random_aircraft(n, seed).unwrap();
            let kt = v.units.speed_per_kt();
            let (grid, cont) = both(&v, ModelKind::Elastic);
            let what = format!("random {n} modes seed {seed}");
            same_crossings(&what, kt, &grid, &cont);
            if seed == 1 {
                locus_is_fresh(&what, &v, ModelKind::Elastic, &cont);
            }
            eprintln!(
                "{what}: {} crossings; speeds {} (grid {}), {:?} / {:?}",
                cont.points.len(),
                cont.speeds.len(),
                grid.speeds.len(),
                cont.tracking,
                grid.tracking
            );
            cont_speeds += cont.speeds.len();
            grid_speeds += grid.speeds.len();
        }
    }
    eprintln!("decomposed speeds: continuation {cont_speeds}, grid {grid_speeds}");
}

#[test]
fn method_names_parse_and_bad_ones_are_typed_errors() {
    assert_eq!("grid".parse::<Method>(), Ok(Method::Grid));
    assert_eq!(" Continuation ".parse::<Method>(), Ok(Method::Continuation));
    match "adaptive".parse::<Method>() {
        Err(FlutterError::Method(s)) => assert_eq!(s, "adaptive"),
        other => panic!("{other:?}"),
    }
    let e = "".parse::<Method>().unwrap_err();
    assert!(
        e.to_string().contains("expected `grid` or `continuation`"),
        "{e}"
    );
    // JSON name
    assert_eq!(
        serde_json::to_value(Method::Continuation).unwrap(),
        serde_json::json!("continuation")
    );
}

/// The study file's `[flutter] method`: `continuation` gives the same
/// crossings as the default grid (the points as reported, rounded by
/// neither), its document says which method ran; a bad name is an error
/// naming the choices.
#[test]
fn study_flutter_method_field() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/maewing2/study.toml");
    let mut s = flexdyn::study::load(path).unwrap();
    let points = |s: &flexdyn::study::LoadedStudy| {
        let (r, _) = flexdyn::study::run(s).unwrap();
        let f = r.flutter.expect("flutter section");
        let v = serde_json::to_value(&f).unwrap();
        (v["method"].clone(), f.points)
    };
    let (m0, grid) = points(&s);
    assert_eq!(m0, serde_json::json!("grid"));
    s.study.flutter.as_mut().unwrap().method = "continuation".into();
    let (m1, cont) = points(&s);
    assert_eq!(m1, serde_json::json!("continuation"));
    assert_eq!(grid.len(), cont.len());
    assert!(!grid.is_empty());
    for (p, q) in grid.iter().zip(&cont) {
        // both converged to 1e-7 kt from their own brackets
        assert!(p.branch == q.branch && p.kind == q.kind && p.direction == q.direction);
        assert!(
            (p.speed - q.speed).abs() < 1e-6,
            "{} vs {}",
            p.speed,
            q.speed
        );
    }
    s.study.flutter.as_mut().unwrap().method = "bogus".into();
    let e = flexdyn::study::run(&s).unwrap_err().to_string();
    assert!(
        e.contains("expected `grid` or `continuation`") && e.contains("bogus"),
        "{e}"
    );
}
