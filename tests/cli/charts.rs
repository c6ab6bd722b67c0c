//! V-g / V-f charts and the root-locus zoom, checked by parsing the SVG:
//! one line per complex-conjugate pair, legend colours equal to line
//! colours, crossing markers in the legend, damping range from the data.

use flexdyn::report::plot::{
    one_per_pair, oscillatory_window, v_f, v_g, Axes, Crossing, RootBranch, Series, VgOptions,
};
use flexdyn::study::flutter::{flutter_doc, SpeedUnit};

/// A stroked polyline: colour and number of points.
#[derive(Debug)]
struct Line {
    stroke: String,
    points: usize,
}

fn attr(line: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let rest = line.split(&key).nth(1)?;
    Some(rest.split('"').next()?.to_string())
}

/// Polylines in document order, and for every text element the polyline
/// drawn just before it (a legend entry is its sample line, then its text).
fn parse(svg: &str) -> (Vec<Line>, Vec<(String, Option<usize>)>) {
    let mut lines = Vec::new();
    let mut texts = Vec::new();
    let mut it = svg.lines();
    while let Some(l) = it.next() {
        if l.starts_with("<polyline") {
            let pts = attr(l, "points").unwrap_or_default();
            lines.push(Line {
                stroke: attr(l, "stroke").unwrap_or_default(),
                points: pts.split_whitespace().count(),
            });
        } else if l.starts_with("<text") {
            let content = it.next().unwrap_or_default().to_string();
            texts.push((content, lines.len().checked_sub(1)));
        }
    }
    (lines, texts)
}

/// Legend label -> colour of its sample line (a 2-point polyline).
fn legend_colour(svg: &str, label: &str) -> Option<String> {
    let (lines, texts) = parse(svg);
    let (_, idx) = texts.iter().find(|(t, _)| t == label)?;
    let l = &lines[(*idx)?];
    (l.points == 2).then(|| l.stroke.clone())
}

/// Data polylines (more than two points) by colour.
fn data_lines<'a>(lines: &'a [Line], stroke: &str) -> Vec<&'a Line> {
    lines
        .iter()
        .filter(|l| l.stroke == stroke && l.points > 2)
        .collect()
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// A pair `lambda = -zeta w +- i w sqrt(1 - zeta^2)` with zeta falling from
/// 0.1 to `z1`, as two branches (X, X_conj), plus a pair that splits into
/// two real roots halfway (X_conj then being a distinct real root).
fn synthetic(z1: f64) -> (Vec<f64>, Vec<RootBranch>) {
    let v = linspace(30.0, 160.0, 61);
    let w = 20.0;
    let zeta: Vec<f64> = v
        .iter()
        .map(|x| 0.1 + (z1 - 0.1) * (x - 30.0) / 130.0)
        .collect();
    let re: Vec<f64> = zeta.iter().map(|z| -z * w).collect();
    let im: Vec<f64> = zeta.iter().map(|z| w * (1.0 - z * z).sqrt()).collect();
    let mut out = vec![
        RootBranch::new("flex", re.clone(), im.clone()),
        RootBranch::new("flex_conj", re, im.iter().map(|i| -i).collect()),
    ];
    // Second pair: complex (-3 +- 2i) up to the middle, then real -3 -+ s.
    let n = v.len();
    let (mut r1, mut i1, mut r2, mut i2) = (vec![], vec![], vec![], vec![]);
    for k in 0..n {
        if k < n / 2 {
            r1.push(-3.0);
            i1.push(2.0);
            r2.push(-3.0);
            i2.push(-2.0);
        } else {
            let s = (k - n / 2) as f64 * 0.1;
            r1.push(-3.0 + s);
            i1.push(0.0);
            r2.push(-3.0 - s);
            i2.push(0.0);
        }
    }
    out.push(RootBranch::new("sp", r1, i1));
    out.push(RootBranch::new("sp_conj", r2, i2));
    (v, out)
}

#[test]
fn one_member_per_pair_is_kept() {
    let (_, b) = synthetic(-0.3);
    let kept = one_per_pair(&b);
    let names: Vec<&str> = kept.iter().map(|b| b.label.as_str()).collect();
    // flex_conj is complex with Im < 0 everywhere: dropped. sp_conj is the
    // mirror while complex (dropped there) and a distinct real root after.
    assert_eq!(names, ["flex", "sp", "sp_conj"]);
    let spc = &kept[2];
    let n = spc.re.len();
    assert!(spc.re[..n / 2].iter().all(|r| r.is_nan()));
    assert!(spc.re[n / 2..].iter().all(|r| r.is_finite()));
}

#[test]
fn v_g_one_line_per_pair_legend_colours_and_crossings() {
    // zeta falls from 0.1 to -0.3; the pair crosses zero damping at 62.5 kt.
    let (v, b) = synthetic(-0.3);
    let cross = Crossing {
        speed: 30.0 + 130.0 * 0.1 / 0.4,
        frequency_hz: 20.0 / (2.0 * std::f64::consts::PI),
        destabilizing: true,
        label: "62.5 kt".into(),
    };
    let axes = Axes::new("V-g", "airspeed [kt]", "damping ratio zeta");
    let svg = v_g(
        &axes,
        &v,
        &b,
        std::slice::from_ref(&cross),
        &VgOptions::default(),
    )
    .unwrap();
    let (lines, _) = parse(&svg);
    for label in ["flex", "sp", "sp_conj"] {
        let c = legend_colour(&svg, label).unwrap_or_else(|| panic!("no legend for {label}"));
        let data = data_lines(&lines, &c);
        assert!(
            !data.is_empty(),
            "{label}: no line in its legend colour {c}"
        );
        if label == "flex" {
            // A pair that stays complex: exactly one polyline, all 61 speeds.
            assert_eq!(data.len(), 1, "{label}: {data:?}");
            assert_eq!(data[0].points, 61);
        }
    }
    assert!(legend_colour(&svg, "flex_conj").is_none());
    assert!(!svg.contains("flex_conj"));
    // Legend colours are distinct (no two entries for one colour).
    let cs: Vec<String> = ["flex", "sp", "sp_conj"]
        .iter()
        .filter_map(|l| legend_colour(&svg, l))
        .collect();
    assert_eq!(cs.len(), 3);
    assert!(cs[0] != cs[1] && cs[1] != cs[2] && cs[0] != cs[2]);
    // Crossing marker with its legend entry and label.
    assert!(svg.contains("\ndestabilizing crossing\n"));
    assert!(!svg.contains("\nrestabilizing crossing\n"));
    assert!(svg.contains("\n62.5 kt\n"));
    let vf = v_f(&axes, &v, &b, &[cross]).unwrap();
    assert!(vf.contains("\ndestabilizing crossing\n") && !vf.contains("flex_conj"));
}

#[test]
fn v_g_damping_range_comes_from_the_data() {
    // zeta reaches -0.8: the old fixed range [-0.5, 1] cut the line.
    let (v, b) = synthetic(-0.8);
    let axes = Axes::new("V-g", "airspeed [kt]", "zeta");
    let svg = v_g(&axes, &v, &b, &[], &VgOptions::default()).unwrap();
    let (lines, _) = parse(&svg);
    let c = legend_colour(&svg, "flex").unwrap();
    let data = data_lines(&lines, &c);
    // Unclipped: one polyline through all 61 samples; no clipping note.
    assert_eq!(data.len(), 1);
    assert_eq!(data[0].points, 61);
    assert!(!svg.contains("clipped"));
    // A cap (or an explicit range) that cuts the data says so.
    let capped = VgOptions {
        zeta_cap: (-0.5, 1.05),
    };
    let svg = v_g(&axes, &v, &b, &[], &capped).unwrap();
    assert!(svg.contains("outside [-0.5, "), "note expected");
    let svg = v_g(
        &axes.clone().y_range(-0.5, 1.0),
        &v,
        &b,
        &[],
        &VgOptions::default(),
    )
    .unwrap();
    assert!(svg.contains("clipped"));
    // Mismatched lengths are an error, not a panic.
    let bad = vec![RootBranch::new("x", vec![1.0], vec![0.0])];
    assert!(v_g(&axes, &v, &bad, &[], &VgOptions::default()).is_err());
}

#[test]
fn zoom_window_only_when_real_roots_dominate() {
    // Complex roots within Re in [-5, 1]; a real root running to -60.
    let osc = Series::new("osc", linspace(-5.0, 1.0, 20), linspace(20.0, 30.0, 20));
    let real = Series::new("real", linspace(-10.0, -60.0, 20), vec![0.0; 20]);
    let ((xlo, xhi), (ylo, yhi)) = oscillatory_window(&[osc.clone(), real]).unwrap();
    // 8 % padding of the 6-wide window; imaginary from just below 0 to 30 * 1.08.
    assert!((xlo - (-5.48)).abs() < 1e-9 && (xhi - 1.48).abs() < 1e-9);
    assert!(ylo < 0.0 && ylo > -1.0 && (yhi - 32.4).abs() < 1e-9);
    assert!(oscillatory_window(&[osc]).is_none());
}

#[test]
fn maewing2_flutter_charts() {
    let v = flexdyn::load("studies/maewing2.toml").unwrap();
    let doc = flutter_doc(&v, 30.0, 160.0, 0.5, SpeedUnit::Kt, &mut |_, _| {}).unwrap();
    let dir = std::env::temp_dir().join(format!("flexdyn-charts-{}", std::process::id()));
    let written = doc.write_plots(&dir).unwrap();
    let names: Vec<String> = written
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    // Real roots (the short period splitting, to -64 1/s) dominate the
    // locus: the zoom is written.
    assert!(
        names.contains(&"root_locus_zoom.svg".to_string()),
        "{names:?}"
    );
    let svg = std::fs::read_to_string(dir.join("v_g.svg")).unwrap();
    let (lines, _) = parse(&svg);
    let mut colours = Vec::new();
    for b in &doc.tracked.branches {
        if let Some(c) = legend_colour(&svg, &b.name) {
            assert!(
                !data_lines(&lines, &c).is_empty(),
                "{}: legend colour {c} has no line",
                b.name
            );
            colours.push(c);
        }
    }
    let mut dedup = colours.clone();
    dedup.sort();
    dedup.dedup();
    assert_eq!(dedup.len(), colours.len(), "one colour per legend entry");
    // The aeroelastic pairs never split: their conjugates are not drawn.
    for n in [
        "aeroelastic_1_conj",
        "aeroelastic_2_conj",
        "aeroelastic_3_conj",
    ] {
        assert!(!svg.contains(n), "{n} drawn");
    }
    // Divergence (a real root, zeta = -1) inside the range, not clipped.
    let (_, texts) = parse(&svg);
    let lowest_tick = texts
        .iter()
        .filter_map(|(t, _)| t.trim().parse::<f64>().ok())
        .fold(f64::INFINITY, f64::min);
    assert!(!svg.contains("clipped") && lowest_tick <= -1.0 + 1e-12);
    assert!(
        svg.contains("\ndestabilizing crossing\n") && svg.contains("\nrestabilizing crossing\n")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
