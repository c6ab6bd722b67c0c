//! Grouped bar charts.

use super::*;

/// Grouped vertical bar chart: one cluster of bars per category, one bar
/// (and legend entry) per group, e.g. impulse-residue magnitude per mode
/// (category) for each control surface (group).
///
/// Each group holds one value per category; NaN values leave a gap. Bars
/// start at zero (at the bottom of the axis with `log_y`). Uses `title`,
/// `x_label`, `y_label`, `size`, `log_y`, `y_range`, `hlines` and `legend`.
///
/// Errors: no categories or groups, a group with the wrong number of
/// values, no finite value, an invalid explicit range or size.
pub fn bar_chart(
    axes: &Axes,
    categories: &[String],
    groups: &[(String, Vec<f64>)],
) -> Result<String, PlotError> {
    if categories.is_empty() {
        return Err(PlotError::Empty("no categories given"));
    }
    if groups.is_empty() {
        return Err(PlotError::Empty("no bar groups given"));
    }
    for (name, values) in groups {
        if values.len() != categories.len() {
            return Err(PlotError::CategoryCount {
                name: name.clone(),
                expected: categories.len(),
                got: values.len(),
            });
        }
    }
    let size = check_size(axes.size.unwrap_or(DEFAULT_SIZE))?;
    let log = axes.log_y;
    let ok = |v: f64| v.is_finite() && (!log || v > 0.0);
    let mut ys: Vec<f64> = groups
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .filter(|v| ok(*v))
        .collect();
    if ys.is_empty() {
        return Err(PlotError::NoFiniteData);
    }
    ys.extend(axes.hlines.iter().filter(|v| ok(**v)));
    let (ylo, yhi) = match axes.y_range {
        Some(r) => r,
        None if log => fit_range(&ys, true, 0.05).ok_or(PlotError::NoFiniteData)?,
        None => {
            let lo = ys.iter().copied().fold(0.0, f64::min);
            let hi = ys.iter().copied().fold(0.0, f64::max);
            let span = if hi > lo { hi - lo } else { 1.0 };
            let lo = if lo < 0.0 { lo - 0.05 * span } else { 0.0 };
            let hi = if hi > 0.0 || lo == 0.0 {
                hi + 0.05 * span
            } else {
                0.0
            };
            (lo, hi)
        }
    };
    check_range("y", ylo, yhi, log)?;
    let (pw, ph) = estimated_plot_size(size, &axes.title);
    let y = AxisSpec::numeric(ylo, yhi, log, tick_target(ph, 55.0));
    let x = AxisSpec::categories(vec![String::new(); categories.len()]);

    // Category labels: horizontal if they fit their slot, else rotated.
    let slot = pw / categories.len() as f64;
    let widest = categories
        .iter()
        .map(|c| text_width(c, TICK_PX))
        .fold(0.0, f64::max);
    let rotate = widest > slot * 0.92;
    let max_rot = 0.3 * f64::from(size.1);
    let labels: Vec<String> = categories
        .iter()
        .map(|c| {
            if rotate {
                fit_text(c, TICK_PX, max_rot)
            } else {
                c.clone()
            }
        })
        .collect();
    let extra = if rotate {
        (widest.min(max_rot) - TICK_PX * 1.25).max(0.0) as u32 + 4
    } else {
        0
    };
    let legend = groups
        .iter()
        .enumerate()
        .filter(|(_, (name, _))| !name.is_empty())
        .map(|(i, (name, _))| LegendEntry {
            label: name.clone(),
            icon: Icon::Swatch(colour(i)),
        })
        .collect();
    let frame = Frame {
        size,
        axes,
        x: x.clone(),
        y: y.clone(),
        x_grid: false,
        y_grid: true,
        x_label_extra: extra,
        legend,
    };
    let k = groups.len() as f64;
    let cluster = 0.8;
    let bar_w = cluster / k;
    frame.render(|chart, root, occupied| {
        let base = if log { y.lo } else { 0.0_f64.clamp(y.lo, y.hi) };
        for (g, (_, values)) in groups.iter().enumerate() {
            let color = colour(g);
            for (c, &v) in values.iter().enumerate() {
                if !ok(v) {
                    continue;
                }
                let v = v.clamp(y.lo, y.hi);
                let x0 = c as f64 - cluster / 2.0 + g as f64 * bar_w;
                let a = px(chart, x0, base);
                let b = px(chart, x0 + bar_w, v);
                // 1 px white gap between neighbouring bars when they are wide enough.
                let gap = i32::from(b.0 - a.0 > 6);
                let (a, b) = ((a.0 + gap, a.1), (b.0 - gap, b.1));
                root.draw(&Rectangle::new([a, b], color.filled()))?;
                sample_rect(a, b, occupied);
            }
        }
        if !log && y.lo < 0.0 && y.hi > 0.0 {
            let (xr, _) = chart.plotting_area().get_pixel_range();
            let y0 = px(chart, 0.0, 0.0).1;
            root.draw(&PathElement::new(
                vec![(xr.start, y0), (xr.end, y0)],
                AXIS.stroke_width(1),
            ))?;
        }
        let (_, yr) = chart.plotting_area().get_pixel_range();
        let ty = yr.end + 2 * TICK_LEN;
        for (c, label) in labels.iter().enumerate() {
            let tx = px(chart, c as f64, y.lo).0;
            let style = if rotate {
                text_style(TICK_PX, &TICK_TEXT, HPos::Right, VPos::Center)
                    .transform(FontTransform::Rotate270)
            } else {
                text_style(TICK_PX, &TICK_TEXT, HPos::Center, VPos::Top)
            };
            root.draw(&Text::new(label.clone(), (tx, ty), style))?;
        }
        Ok(())
    })
}
