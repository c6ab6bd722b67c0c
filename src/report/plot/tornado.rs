//! Sensitivity tornado charts.

use super::*;

/// Tornado chart of signed sensitivities: one horizontal bar per label, in
/// the order given (first on top; sort before calling), centred on zero,
/// positive values blue and negative values orange, each annotated with its
/// value. NaN values show "n/a".
///
/// Without an explicit `size` the chart is 900 px wide and as tall as its
/// rows need. Uses `title`, `x_label` (the sensitivity, with units),
/// `y_label`, `size` and `x_range`.
///
/// Errors: no labels, `labels.len() != values.len()`, no finite value, an
/// invalid explicit range or size.
pub fn tornado(axes: &Axes, labels: &[String], values: &[f64]) -> Result<String, PlotError> {
    if labels.is_empty() {
        return Err(PlotError::Empty("no tornado rows given"));
    }
    if labels.len() != values.len() {
        return Err(PlotError::CategoryCount {
            name: "values".to_string(),
            expected: labels.len(),
            got: values.len(),
        });
    }
    let n = labels.len();
    let title_h = if axes.title.is_empty() { 16 } else { 57 };
    let size = check_size(axes.size.unwrap_or((
        900,
        (title_h + 28 * n.min(700) as u32 + 80).max(MIN_SIZE + 60),
    )))?;
    let max_abs = values
        .iter()
        .filter(|v| v.is_finite())
        .map(|v| v.abs())
        .fold(f64::NAN, f64::max);
    if max_abs.is_nan() {
        return Err(PlotError::NoFiniteData);
    }
    let label_w = 0.45 * f64::from(size.0);
    let shown: Vec<String> = labels
        .iter()
        .map(|l| fit_text(l, TICK_PX, label_w))
        .collect();
    let widest = shown
        .iter()
        .map(|l| text_width(l, TICK_PX))
        .fold(0.0, f64::max);
    let annotation = |v: f64| -> String {
        if v.is_finite() {
            let s = format_sig(v, 3);
            if v > 0.0 {
                format!("+{s}")
            } else {
                s
            }
        } else {
            "n/a".to_string()
        }
    };
    let (xlo, xhi) = match axes.x_range {
        Some(r) => r,
        None => {
            let m = if max_abs > 0.0 { max_abs } else { 1.0 };
            // Leave room for the value annotations at the ends of the longest bars.
            let half_px = (f64::from(size.0) - widest - 100.0).max(100.0) / 2.0;
            let ann_px = values
                .iter()
                .map(|v| text_width(&annotation(*v), NOTE_PX))
                .fold(0.0, f64::max)
                + 10.0;
            let scale = half_px / (half_px - ann_px).max(0.3 * half_px);
            (-m * scale, m * scale)
        }
    };
    check_range("x", xlo, xhi, false)?;
    let (pw, _) = estimated_plot_size(size, &axes.title);
    let x = AxisSpec::numeric(xlo, xhi, false, tick_target(pw - widest, 95.0));
    // Row i sits at y = n-1-i so that the first row is on top.
    let mut rows = shown;
    rows.reverse();
    let y = AxisSpec::categories(rows);
    let frame = Frame {
        size,
        axes,
        x: x.clone(),
        y: y.clone(),
        x_grid: true,
        y_grid: false,
        x_label_extra: 0,
        legend: Vec::new(),
    };
    frame.render(|chart, root, _| {
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let row_px = f64::from(yr.end - yr.start) / n as f64;
        let half = (0.35 * row_px).clamp(1.0, 14.0) as i32;
        let zero = 0.0_f64.clamp(x.lo, x.hi);
        for (i, &v) in values.iter().enumerate() {
            let yc = px(chart, zero, (n - 1 - i) as f64).1;
            let x0 = px(chart, zero, 0.0).0;
            if !v.is_finite() {
                root.draw(&Text::new(
                    "n/a",
                    (x0 + 6, yc),
                    text_style(NOTE_PX, &IMAG_AXIS, HPos::Left, VPos::Center),
                ))?;
                continue;
            }
            let color = if v >= 0.0 { POSITIVE } else { NEGATIVE };
            let x1 = px(chart, v.clamp(x.lo, x.hi), 0.0).0;
            if x1 != x0 {
                root.draw(&Rectangle::new(
                    [(x0.min(x1), yc - half), (x0.max(x1), yc + half)],
                    color.filled(),
                ))?;
            }
            let (tx, h) = if v >= 0.0 {
                (x1 + 5, HPos::Left)
            } else {
                (x1 - 5, HPos::Right)
            };
            if tx > xr.start && tx < xr.end {
                root.draw(&Text::new(
                    annotation(v),
                    (tx, yc),
                    text_style(NOTE_PX, &TICK_TEXT, h, VPos::Center),
                ))?;
            }
        }
        if x.contains(0.0) {
            let x0 = px(chart, 0.0, 0.0).0;
            root.draw(&PathElement::new(
                vec![(x0, yr.start), (x0, yr.end)],
                TEXT.stroke_width(1),
            ))?;
        }
        Ok(())
    })
}
