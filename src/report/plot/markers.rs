//! Labelled point markers (flutter points, crossings) shared by the root
//! locus and the line charts, and their legend entries.

use super::*;

/// Legend entries for the markers' kinds: one per distinct non-empty
/// [`Marker::legend`] text, in order of first appearance.
pub(super) fn marker_legend(markers: &[Marker]) -> Vec<LegendEntry> {
    let mut out: Vec<LegendEntry> = Vec::new();
    for m in markers.iter().filter(|m| !m.legend.is_empty()) {
        if out.iter().any(|e| e.label == m.legend) {
            continue;
        }
        out.push(LegendEntry {
            label: m.legend.clone(),
            icon: Icon::Symbol {
                symbol: marker_symbol(m),
                color: MARKER_INK,
            },
        });
    }
    out
}

fn marker_symbol(m: &Marker) -> Symbol {
    if m.filled {
        Symbol::DiamondFilled
    } else {
        Symbol::Diamond
    }
}

/// The finite data points of `series` (on the axes' log scales) and of
/// `markers`, for range fitting; [`PlotError::NoFiniteData`] when the series
/// have none (markers alone do not make a chart).
pub(super) fn data_extent(
    axes: &Axes,
    series: &[Series],
    markers: &[Marker],
) -> Result<(Vec<f64>, Vec<f64>), PlotError> {
    let (mut xs, mut ys) = plottable(series, axes.log_x, axes.log_y);
    if xs.is_empty() {
        return Err(PlotError::NoFiniteData);
    }
    for (mx, my) in marker_points(markers) {
        xs.push(mx);
        ys.push(my);
    }
    Ok((xs, ys))
}

/// Finite markers, for range fitting.
fn marker_points(markers: &[Marker]) -> impl Iterator<Item = (f64, f64)> + '_ {
    markers
        .iter()
        .filter(|m| m.x.is_finite() && m.y.is_finite())
        .map(|m| (m.x, m.y))
}

/// Draw the markers inside the axes as diamonds, each label to the upper
/// right (flipped where it would leave the plot); record their pixels.
pub(super) fn draw_markers(
    chart: &Chart<'_, '_>,
    root: &Root<'_>,
    markers: &[Marker],
    x: &AxisSpec,
    y: &AxisSpec,
    occupied: &mut Vec<(i32, i32)>,
) -> Result<(), PlotError> {
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    for m in markers
        .iter()
        .filter(|m| x.contains(m.x) && y.contains(m.y))
    {
        let c = px(chart, m.x, m.y);
        draw_symbol(root, marker_symbol(m), c, &MARKER_INK)?;
        if !m.label.is_empty() {
            let w = text_width(&m.label, NOTE_PX) as i32;
            let (tx, h) = if c.0 + 10 + w <= xr.end {
                (c.0 + 10, HPos::Left)
            } else {
                (c.0 - 10, HPos::Right)
            };
            let (ty, v) = if c.1 - 8 - (NOTE_PX as i32) >= yr.start {
                (c.1 - 8, VPos::Bottom)
            } else {
                (c.1 + 8, VPos::Top)
            };
            root.draw(&Text::new(
                m.label.clone(),
                (tx, ty),
                text_style(NOTE_PX, &MARKER_INK, h, v),
            ))?;
        }
        occupied.push(c);
    }
    Ok(())
}
