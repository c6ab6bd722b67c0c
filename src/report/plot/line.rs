//! Line charts (time responses, V-g / V-f, Bode).

use super::*;

/// Line chart of one or more labelled series, e.g. step responses of
/// competing models, V-g / V-f diagrams or Bode plots (`log_x`).
///
/// Uses every [`Axes`] option except `endpoint_labels`. The x range fits the
/// data tightly, the y range with 5 % padding. Non-finite points break the
/// line; isolated points are drawn as dots.
///
/// Errors: no series, a series with `x.len() != y.len()`, no plottable point,
/// an invalid explicit range or size.
pub fn line_chart(axes: &Axes, series: &[Series]) -> Result<String, PlotError> {
    line_chart_with_markers(axes, series, &[])
}

/// [`line_chart`] with labelled point markers (e.g. stability crossings on a
/// V-g chart) drawn over the lines; markers with a [`Marker::legend`] text
/// get one legend entry per distinct text, after the series. Markers count
/// for the axis ranges.
pub fn line_chart_with_markers(
    axes: &Axes,
    series: &[Series],
    markers: &[Marker],
) -> Result<String, PlotError> {
    check_series(series)?;
    let size = axes.size.unwrap_or(DEFAULT_SIZE);
    let (xs, ys) = data_extent(axes, series, markers)?;
    let (x, y) = numeric_axes(axes, size, xs, ys, 0.0, 0.05)?;
    let mut legend: Vec<LegendEntry> = series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty())
        .map(|(i, s)| LegendEntry {
            label: s.label.clone(),
            icon: Icon::Line {
                color: colour(i),
                dashed: dashed(i),
            },
        })
        .collect();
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
        for (i, s) in series.iter().enumerate() {
            let color = colour(i);
            for run in runs(s, &x, &y) {
                let pieces = clip_polyline(&run, &x, &y);
                draw_pieces(chart, &pieces, &color, dashed(i), occupied)?;
                if axes.show_points {
                    let area = chart.plotting_area();
                    for &p in run.iter().filter(|p| x.contains(p.0) && y.contains(p.1)) {
                        area.draw(&Circle::new(p, 3, color.filled()))?;
                    }
                }
            }
        }
        draw_markers(chart, root, markers, &x, &y, occupied)?;
        Ok(())
    })
}
