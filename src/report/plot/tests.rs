//! Unit tests of the chart functions (SVG parsed back).

use super::*;

pub(super) fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// Number of `<polyline` elements stroked with colour `c`.
pub(super) fn polylines_in(svg: &str, c: RGBColor) -> usize {
    let stroke = format!("stroke=\"{}\"", hex(c));
    svg.lines()
        .filter(|l| l.starts_with("<polyline") && l.contains(&stroke))
        .count()
}

pub(super) fn count(svg: &str, tag: &str) -> usize {
    svg.matches(tag).count()
}

pub(super) fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// All coordinates of all polylines, in pixels.
pub(super) fn polyline_points(svg: &str) -> Vec<(f64, f64)> {
    svg.lines()
        .filter(|l| l.starts_with("<polyline"))
        .filter_map(|l| l.split("points=\"").nth(1))
        .filter_map(|rest| rest.split('"').next())
        .flat_map(|pts| {
            pts.split_whitespace()
                .filter_map(|p| {
                    let (x, y) = p.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

pub(super) fn svg_height(svg: &str) -> u32 {
    svg.split("height=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .and_then(|h| h.parse().ok())
        .unwrap_or(0)
}

pub(super) fn step(label: &str, zeta: f64, wn: f64) -> Series {
    let t = linspace(0.0, 10.0, 201);
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let y = t
        .iter()
        .map(|&t| 1.0 - (-zeta * wn * t).exp() * (wd * t).cos())
        .collect();
    Series::new(label, t, y)
}

#[test]
fn line_chart_has_title_labels_and_one_line_per_series() {
    let axes = Axes::new("Step response", "time [s]", "q [deg/s]");
    let one = line_chart(&axes, &[step("rigid", 0.5, 2.0)]).unwrap();
    let two = line_chart(
        &axes,
        &[step("rigid", 0.5, 2.0), step("flexible", 0.2, 3.0)],
    )
    .unwrap();
    for s in [&one, &two] {
        assert!(s.starts_with("<svg"));
        assert!(s.contains("Step response"));
        assert!(s.contains("time [s]"));
        assert!(s.contains("q [deg/s]"));
        assert!(s.contains(">\nrigid\n</text>") || s.contains("rigid"));
    }
    assert!(two.contains("flexible"));
    assert!(!one.contains("flexible"));
    // Data line + legend sample per series, in the series' colour.
    assert_eq!(polylines_in(&one, PALETTE[0]), 2);
    assert_eq!(polylines_in(&one, PALETTE[1]), 0);
    assert_eq!(polylines_in(&two, PALETTE[1]), 2);
    // Default size.
    assert!(one.contains("width=\"900\" height=\"600\""));
}

#[test]
fn nan_points_are_skipped_and_break_the_line() {
    let mut s = step("with gap", 0.3, 2.0);
    s.y[50] = f64::NAN;
    s.y[120] = f64::INFINITY;
    let axes = Axes::new("gap", "t [s]", "y [-]");
    let svg = line_chart(&axes, &[s]).unwrap();
    // Three runs plus the legend sample.
    assert_eq!(polylines_in(&svg, PALETTE[0]), 4);
    assert!(!svg.to_lowercase().contains("nan"));
    assert!(!svg.contains("inf"));
}

#[test]
fn empty_and_invalid_input_are_errors() {
    let axes = Axes::new("t", "x", "y");
    assert!(matches!(line_chart(&axes, &[]), Err(PlotError::Empty(_))));
    let empty = Series::new("e", vec![], vec![]);
    assert!(matches!(
        line_chart(&axes, std::slice::from_ref(&empty)),
        Err(PlotError::NoFiniteData)
    ));
    let nan = Series::new("n", vec![f64::NAN, 1.0], vec![1.0, f64::NAN]);
    assert!(matches!(
        line_chart(&axes, &[nan]),
        Err(PlotError::NoFiniteData)
    ));
    let bad = Series::new("bad", vec![1.0, 2.0], vec![1.0]);
    assert!(matches!(
        line_chart(&axes, std::slice::from_ref(&bad)),
        Err(PlotError::SeriesLength {
            x_len: 2,
            y_len: 1,
            ..
        })
    ));
    assert!(root_locus(&axes, &[bad], &[]).is_err());
    assert!(matches!(
        root_locus(&axes, &[], &[]),
        Err(PlotError::Empty(_))
    ));
    let ok = step("ok", 0.5, 1.0);
    for a in [
        axes.clone().x_range(1.0, 1.0),
        axes.clone().y_range(f64::NAN, 1.0),
        axes.clone().log_x().x_range(-1.0, 10.0),
    ] {
        assert!(matches!(
            line_chart(&a, std::slice::from_ref(&ok)),
            Err(PlotError::InvalidRange { .. })
        ));
    }
    assert!(matches!(
        line_chart(&axes.clone().size(10, 10), std::slice::from_ref(&ok)),
        Err(PlotError::InvalidSize { .. })
    ));
    // Spans that overflow are rejected, not looped on.
    let huge = Series::new("h", vec![0.0, 1.0], vec![-1e308, 1e308]);
    assert!(matches!(
        line_chart(&axes, &[huge]),
        Err(PlotError::InvalidRange { .. })
    ));
    // An empty series next to a real one is fine (legend entry, no line).
    let svg = line_chart(&axes, &[ok, empty]).unwrap();
    assert_eq!(polylines_in(&svg, PALETTE[1]), 1);
}

#[test]
fn degenerate_ranges_are_padded() {
    let axes = Axes::new("flat", "t [s]", "y [-]");
    let flat = Series::new("flat", linspace(0.0, 1.0, 11), vec![2.5; 11]);
    let svg = line_chart(&axes, &[flat]).unwrap();
    assert_eq!(polylines_in(&svg, PALETTE[0]), 2);
    assert!(svg.contains("2.5"));
    let zero = Series::new("zero", linspace(0.0, 1.0, 11), vec![0.0; 11]);
    assert!(line_chart(&axes, &[zero]).is_ok());
    // A single point: degenerate in x and y, drawn as a dot.
    let single = Series::new("single", vec![3.0], vec![-1.0]);
    let svg = line_chart(&axes, std::slice::from_ref(&single)).unwrap();
    assert!(svg.contains(&format!("fill=\"{}\"", hex(PALETTE[0]))));
    assert!(root_locus(&axes, std::slice::from_ref(&single), &[]).is_ok());
    assert!(line_chart(
        &axes.clone().log_x().log_y(),
        &[Series::new("p", vec![5.0], vec![5.0])]
    )
    .is_ok());
    let tiny = Series::new("tiny", vec![0.0, 1.0], vec![1.0, 1.0 + 1e-15]);
    assert!(line_chart(&axes, &[tiny]).is_ok());
}

#[test]
fn explicit_range_clips_lines_inside_the_canvas() {
    let axes = Axes::new("clip", "t [s]", "y [-]").y_range(-0.5, 0.5);
    let s = Series::new("s", vec![0.0, 1.0, 2.0, 3.0], vec![0.0, 1e6, -1e6, 0.0]);
    let svg = line_chart(&axes, &[s]).unwrap();
    let pts = polyline_points(&svg);
    assert!(!pts.is_empty());
    for (x, y) in pts {
        assert!(
            (0.0..=900.0).contains(&x) && (0.0..=600.0).contains(&y),
            "{x},{y}"
        );
    }
    // Three visible pieces (up, across, down) + legend sample.
    let axes = axes.legend(Legend::Hidden);
    let s = Series::new("s", vec![0.0, 1.0, 2.0, 3.0], vec![0.0, 1e6, -1e6, 0.0]);
    assert_eq!(
        polylines_in(&line_chart(&axes, &[s]).unwrap(), PALETTE[0]),
        3
    );
}

#[test]
fn reference_lines_and_points() {
    let base = Axes::new("V-g", "V [m/s]", "g [-]");
    let s = Series::new("mode 1", linspace(50.0, 250.0, 9), linspace(-0.1, 0.05, 9));
    let plain = line_chart(&base, std::slice::from_ref(&s)).unwrap();
    let with = line_chart(&base.clone().hline(0.0).vline(200.0).points(), &[s]).unwrap();
    let refs = |svg: &str| polylines_in(svg, REFERENCE);
    assert_eq!(refs(&plain), 0);
    assert!(refs(&with) >= 2);
    assert_eq!(count(&with, "<circle") - count(&plain, "<circle"), 9);
}

#[test]
fn log_axes_skip_non_positive_points() {
    let w = linspace(-1.0, 3.0, 41)
        .into_iter()
        .map(|e| 10f64.powf(e))
        .collect::<Vec<_>>();
    let mag: Vec<f64> = w.iter().map(|w| 1.0 / (1.0 + w * w).sqrt()).collect();
    let mut x = w.clone();
    x[0] = 0.0;
    x[1] = -1.0;
    let axes = Axes::new("Bode", "frequency [rad/s]", "|G| [-]")
        .log_x()
        .log_y();
    let svg = line_chart(&axes, &[Series::new("G", x, mag)]).unwrap();
    assert_eq!(polylines_in(&svg, PALETTE[0]), 2);
    for tick in ["0.1", "1", "10", "100", "1000"] {
        assert!(
            svg.contains(&format!("\n{tick}\n</text>")),
            "missing tick {tick}"
        );
    }
}

#[test]
fn root_locus_draws_branches_axis_endpoints_and_markers() {
    let branch = |label: &str, n: usize, re0: f64| {
        let v = linspace(0.0, 1.0, n);
        Series::new(
            label,
            v.iter().map(|v| re0 + 3.0 * v).collect(),
            v.iter().map(|v| 10.0 + 5.0 * v).collect(),
        )
    };
    let axes = Axes::new("Root locus", "Re [1/s]", "Im [rad/s]");
    let flutter = Marker::new("flutter 182 m/s", 0.0, 12.5);
    let a = root_locus(&axes, &[branch("bending", 10, -2.0)], &[]).unwrap();
    let b = root_locus(
        &axes,
        &[branch("bending", 10, -2.0), branch("torsion", 20, -2.5)],
        std::slice::from_ref(&flutter),
    )
    .unwrap();
    assert!(b.contains("bending") && b.contains("torsion") && b.contains("Root locus"));
    assert!(b.contains("flutter 182 m/s") && !a.contains("flutter"));
    assert!(a.contains(">\nstart\n</text>") && a.contains(">\nend\n</text>"));
    // Dots per point + start/end symbols grow with the number of points.
    assert!(count(&b, "<circle") >= count(&a, "<circle") + 20);
    // The imaginary axis.
    assert_eq!(polylines_in(&a, IMAG_AXIS), 1);
    // Diamond marker outline in marker ink.
    assert_eq!(polylines_in(&b, MARKER_INK), 1);
    let named = root_locus(
        &axes.clone().endpoint_labels("V = 50 m/s", ""),
        &[branch("bending", 10, -2.0)],
        &[],
    )
    .unwrap();
    assert!(named.contains("V = 50 m/s") && !named.contains(">\nend\n</text>"));
}

#[test]
fn bar_chart_draws_one_bar_per_finite_value() {
    let axes = Axes::new("Residues", "mode", "|residue| [-]");
    let cats: Vec<String> = (1..=4).map(|i| format!("mode {i}")).collect();
    let groups = vec![
        ("aileron".to_string(), vec![1.0, 2.0, 0.5, 3.0]),
        ("elevator".to_string(), vec![0.2, f64::NAN, 1.5, 0.1]),
    ];
    let svg = bar_chart(&axes, &cats, &groups).unwrap();
    let rects = |c: RGBColor| {
        let fill = format!("fill=\"{}\"", hex(c));
        svg.lines()
            .filter(|l| l.starts_with("<rect") && l.contains(&fill))
            .count()
    };
    // Bars + legend swatch.
    assert_eq!(rects(PALETTE[0]), 5);
    assert_eq!(rects(PALETTE[1]), 4);
    for c in &cats {
        assert!(svg.contains(c.as_str()));
    }
    assert!(svg.contains("aileron") && svg.contains("elevator"));
    assert!(matches!(
        bar_chart(&axes, &cats, &[("x".into(), vec![1.0])]),
        Err(PlotError::CategoryCount {
            expected: 4,
            got: 1,
            ..
        })
    ));
    assert!(bar_chart(&axes, &[], &groups).is_err());
    assert!(bar_chart(&axes, &cats, &[]).is_err());
    assert!(matches!(
        bar_chart(&axes, &cats, &[("x".into(), vec![f64::NAN; 4])]),
        Err(PlotError::NoFiniteData)
    ));
    // Negative, all-zero and log-scale bars render.
    assert!(bar_chart(&axes, &cats, &[("n".into(), vec![-1.0, 2.0, -3.0, 0.0])]).is_ok());
    assert!(bar_chart(&axes, &cats, &[("z".into(), vec![0.0; 4])]).is_ok());
    assert!(bar_chart(&axes.clone().log_y(), &cats, &groups).is_ok());
}

#[test]
fn tornado_uses_two_colours_and_grows_with_rows() {
    let axes = Axes::new("Sensitivity", "dV_f / dp [m/s per unit]", "");
    let labels: Vec<String> = (0..6).map(|i| format!("param {i}")).collect();
    let mixed = tornado(&axes, &labels, &[5.0, -4.0, 3.0, -2.0, 1.0, f64::NAN]).unwrap();
    assert!(mixed.contains(&hex(POSITIVE)) && mixed.contains(&hex(NEGATIVE)));
    assert!(mixed.contains("+5") && mixed.contains("-4") && mixed.contains("n/a"));
    for l in &labels {
        assert!(mixed.contains(l.as_str()));
    }
    let positive = tornado(&axes, &labels, &[5.0, 4.0, 3.0, 2.0, 1.0, 0.5]).unwrap();
    assert!(positive.contains(&hex(POSITIVE)) && !positive.contains(&hex(NEGATIVE)));
    let many: Vec<String> = (0..20).map(|i| format!("p{i}")).collect();
    let tall = tornado(&axes, &many, &linspace(-1.0, 1.0, 20)).unwrap();
    assert!(svg_height(&tall) > svg_height(&positive));
    assert!(tornado(&axes, &[], &[]).is_err());
    assert!(tornado(&axes, &labels, &[1.0]).is_err());
    assert!(matches!(
        tornado(&axes, &labels[..1], &[f64::NAN]),
        Err(PlotError::NoFiniteData)
    ));
    assert!(tornado(&axes, &labels[..2], &[0.0, 0.0]).is_ok());
}

#[test]
fn text_is_escaped() {
    let axes = Axes::new("a < b & c", "x", "y");
    let svg = line_chart(
        &axes,
        &[Series::new("<tag>", vec![0.0, 1.0], vec![0.0, 1.0])],
    )
    .unwrap();
    assert!(svg.contains("a &lt; b &amp; c") && svg.contains("&lt;tag&gt;"));
    assert!(!svg.contains("<tag>"));
}

#[test]
fn write_svg_creates_directories_and_reports_errors() {
    let dir = std::env::temp_dir().join(format!("flexdyn-plot-{}", std::process::id()));
    let path = dir.join("sub/chart.svg");
    write_svg(&path, "<svg/>").unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "<svg/>");
    // A file in the way of the directory.
    let err = write_svg(path.join("x.svg"), "<svg/>").unwrap_err();
    assert!(matches!(err, PlotError::Io { .. }));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn tick_formatting() {
    assert_eq!(TickFormat::Fixed(1).format(-0.0001), "0.0");
    assert_eq!(TickFormat::Fixed(2).format(1.5), "1.50");
    assert_eq!(TickFormat::Log.format(0.01), "0.01");
    assert_eq!(TickFormat::Log.format(1000.0), "1000");
    assert_eq!(TickFormat::Log.format(1e-6), "1e-6");
    assert_eq!(TickFormat::Log.format(2e7), "2e7");
    assert_eq!(format_sig(0.012345, 3), "0.0123");
    assert_eq!(format_sig(-4.0, 3), "-4");
    assert_eq!(format_sig(123456789.0, 3), "1.23e8");
    let (major, _, f) = linear_ticks(0.0, 10.0, 5);
    assert_eq!(major, vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
    assert!(matches!(f, TickFormat::Fixed(0)));
    let (major, minor, _) = log_ticks(0.1, 1000.0, 10);
    assert_eq!(major.len(), 5);
    assert_eq!(minor.len(), 4 * 8);
}

#[test]
fn extreme_inputs_do_not_panic() {
    let long = "a very long label that does not fit anywhere at all, really".to_string();
    let tiny = Axes::new(long.clone(), long.clone(), long.clone()).size(MIN_SIZE, MIN_SIZE);
    let s = Series::new(
        long.clone(),
        vec![0.0, 1e-300, 2e-300],
        vec![1e300, -1e300, 0.0],
    );
    let _ = line_chart(&tiny, std::slice::from_ref(&s));
    let _ = line_chart(&tiny.clone().log_x().log_y(), std::slice::from_ref(&s));
    let _ = root_locus(
        &tiny,
        std::slice::from_ref(&s),
        &[Marker::new(long.clone(), 0.0, 0.0)],
    );
    let cats = vec![long.clone(); 50];
    let _ = bar_chart(&tiny, &cats, &[(long.clone(), vec![1e300; 50])]);
    let _ = bar_chart(
        &tiny.clone().log_y(),
        &cats,
        &[(long.clone(), vec![1e-300; 50])],
    );
    let _ = tornado(&tiny, &cats, &vec![1e-300; 50]);
    let _ = tornado(&tiny.clone().x_range(1.0, 2.0), &cats, &vec![-5.0; 50]);
    let wide = Axes::new("", "", "").size(MAX_SIZE, MIN_SIZE);
    let many: Vec<String> = (0..5000).map(|i| format!("r{i}")).collect();
    let svg = tornado(&Axes::new("", "", ""), &many, &vec![1.0; 5000]).unwrap();
    assert!(svg_height(&svg) <= MAX_SIZE);
    let sub = Series::new("sub", vec![0.0, 5e-324], vec![5e-324, 0.0]);
    let _ = line_chart(&wide, std::slice::from_ref(&sub));
    let _ = root_locus(&wide.log_y(), &[sub], &[]);
}
