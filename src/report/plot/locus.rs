//! Root locus charts.

use super::*;

/// Root locus: each series is one branch with x = real part and y =
/// imaginary part, ordered along the locus parameter.
///
/// Each branch is a coloured line with small dots at the computed points, a
/// filled circle at its first point and a filled square at its last point
/// (named in the legend by `axes.endpoint_labels`). The imaginary axis
/// (x = 0) is drawn in grey and always inside the x range. `markers` (e.g.
/// flutter points) are drawn as diamonds with their label next to them.
///
/// Uses every [`Axes`] option except `show_points`; both ranges get 8 %
/// padding. Errors as for [`line_chart`].
pub fn root_locus(
    axes: &Axes,
    branches: &[Series],
    markers: &[Marker],
) -> Result<String, PlotError> {
    check_series(branches)?;
    let size = axes.size.unwrap_or(DEFAULT_SIZE);
    let (mut xs, ys) = data_extent(axes, branches, markers)?;
    if !axes.log_x {
        xs.push(0.0);
    }
    let (x, y) = numeric_axes(axes, size, xs, ys, 0.08, 0.08)?;
    let mut legend: Vec<LegendEntry> = branches
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty())
        .map(|(i, s)| LegendEntry {
            label: s.label.clone(),
            icon: Icon::LineDot { color: colour(i) },
        })
        .collect();
    let grey = RGBColor(0x77, 0x77, 0x77);
    for (label, symbol) in [
        (&axes.endpoint_labels.0, Symbol::Circle),
        (&axes.endpoint_labels.1, Symbol::Square),
    ] {
        if !label.is_empty() {
            legend.push(LegendEntry {
                label: label.clone(),
                icon: Icon::Symbol {
                    symbol,
                    color: grey,
                },
            });
        }
    }
    legend.extend(marker_legend(markers));
    let frame = Frame {
        size,
        axes,
        x: x.clone(),
        y: y.clone(),
        x_grid: true,
        y_grid: true,
        x_label_extra: 0,
        legend,
    };
    frame.render(|chart, root, occupied| {
        if x.contains(0.0) {
            let (_, yr) = chart.plotting_area().get_pixel_range();
            let x0 = px(chart, 0.0, y.lo).0;
            root.draw(&PathElement::new(
                vec![(x0, yr.start), (x0, yr.end)],
                IMAG_AXIS.stroke_width(2),
            ))?;
        }
        let visible = |p: &(f64, f64)| x.contains(p.0) && y.contains(p.1);
        for (i, s) in branches.iter().enumerate() {
            let color = colour(i);
            let runs = runs(s, &x, &y);
            for run in &runs {
                let pieces = clip_polyline(run, &x, &y);
                draw_pieces(chart, &pieces, &color, dashed(i), occupied)?;
                for p in run.iter().filter(|p| visible(p)) {
                    draw_symbol(root, Symbol::Dot, px(chart, p.0, p.1), &color)?;
                }
            }
            let first = runs.first().and_then(|r| r.first()).filter(|p| visible(p));
            let last = runs.last().and_then(|r| r.last()).filter(|p| visible(p));
            if let Some(p) = first {
                draw_symbol(root, Symbol::Circle, px(chart, p.0, p.1), &color)?;
            }
            if let Some(p) = last {
                draw_symbol(root, Symbol::Square, px(chart, p.0, p.1), &color)?;
            }
        }
        draw_markers(chart, root, markers, &x, &y, occupied)?;
        Ok(())
    })
}
