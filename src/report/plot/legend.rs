//! Legend: point symbols, legend icons and automatic placement.

use super::*;

#[derive(Debug, Clone, Copy)]
pub(super) enum Symbol {
    Dot,
    Circle,
    Square,
    Diamond,
    DiamondFilled,
}

#[derive(Debug, Clone)]
pub(super) enum Icon {
    Line { color: RGBColor, dashed: bool },
    LineDot { color: RGBColor },
    Symbol { symbol: Symbol, color: RGBColor },
    Swatch(RGBColor),
}

#[derive(Debug, Clone)]
pub(super) struct LegendEntry {
    pub(super) label: String,
    pub(super) icon: Icon,
}

pub(super) const LEGEND_PAD: i32 = 8;
pub(super) const LEGEND_ROW: i32 = 20;
pub(super) const LEGEND_ICON: i32 = 28;
pub(super) const LEGEND_GAP: i32 = 6;

pub(super) fn legend_size(entries: &[LegendEntry]) -> (i32, i32) {
    let text = entries
        .iter()
        .map(|e| text_width(&e.label, LEGEND_PX))
        .fold(0.0, f64::max)
        .ceil() as i32;
    (
        2 * LEGEND_PAD + LEGEND_ICON + LEGEND_GAP + text,
        2 * LEGEND_PAD + LEGEND_ROW * entries.len() as i32 - 4,
    )
}

/// Draw a point symbol centred at pixel `c`.
pub(super) fn draw_symbol(
    root: &Root<'_>,
    symbol: Symbol,
    c: (i32, i32),
    color: &RGBColor,
) -> Result<(), PlotError> {
    let white = ShapeStyle::from(&WHITE).stroke_width(1);
    match symbol {
        Symbol::Dot => root.draw(&Circle::new(c, 2, color.filled()))?,
        Symbol::Circle => {
            root.draw(&Circle::new(c, 6, white.filled()))?;
            root.draw(&Circle::new(c, 5, color.filled()))?;
        }
        Symbol::Square => {
            root.draw(&Rectangle::new(
                [(c.0 - 5, c.1 - 5), (c.0 + 5, c.1 + 5)],
                white.filled(),
            ))?;
            root.draw(&Rectangle::new(
                [(c.0 - 4, c.1 - 4), (c.0 + 4, c.1 + 4)],
                color.filled(),
            ))?;
        }
        Symbol::DiamondFilled => {
            let d = 7;
            let pts = vec![
                (c.0, c.1 - d),
                (c.0 + d, c.1),
                (c.0, c.1 + d),
                (c.0 - d, c.1),
            ];
            root.draw(&Polygon::new(pts.clone(), color.filled()))?;
            let mut outline = pts;
            outline.push((c.0, c.1 - d));
            root.draw(&PathElement::new(outline, WHITE.stroke_width(1)))?;
        }
        Symbol::Diamond => {
            let d = 7;
            let pts = vec![
                (c.0, c.1 - d),
                (c.0 + d, c.1),
                (c.0, c.1 + d),
                (c.0 - d, c.1),
            ];
            root.draw(&Polygon::new(pts.clone(), WHITE.filled()))?;
            let mut outline = pts;
            outline.push((c.0, c.1 - d));
            root.draw(&PathElement::new(outline, color.stroke_width(2)))?;
            root.draw(&Circle::new(c, 1, color.filled()))?;
        }
    }
    Ok(())
}

pub(super) fn draw_icon(root: &Root<'_>, icon: &Icon, x: i32, yc: i32) -> Result<(), PlotError> {
    match icon {
        Icon::Line { color, dashed } => {
            if *dashed {
                for (a, b) in [(0, 8), (12, 20), (24, LEGEND_ICON)] {
                    root.draw(&PathElement::new(
                        vec![(x + a, yc), (x + b, yc)],
                        color.stroke_width(2),
                    ))?;
                }
            } else {
                root.draw(&PathElement::new(
                    vec![(x, yc), (x + LEGEND_ICON, yc)],
                    color.stroke_width(2),
                ))?;
            }
        }
        Icon::LineDot { color } => {
            root.draw(&PathElement::new(
                vec![(x, yc), (x + LEGEND_ICON, yc)],
                color.stroke_width(2),
            ))?;
            draw_symbol(root, Symbol::Dot, (x + LEGEND_ICON / 2, yc), color)?;
        }
        Icon::Symbol { symbol, color } => {
            draw_symbol(root, *symbol, (x + LEGEND_ICON / 2, yc), color)?;
        }
        Icon::Swatch(color) => {
            root.draw(&Rectangle::new(
                [(x + 6, yc - 6), (x + LEGEND_ICON - 6, yc + 6)],
                color.filled(),
            ))?;
        }
    }
    Ok(())
}

/// Place and draw the legend. `plot` is the plotting area in pixels,
/// `occupied` pixels already holding data.
pub(super) fn draw_legend(
    root: &Root<'_>,
    entries: &[LegendEntry],
    placement: Legend,
    plot: (Range<i32>, Range<i32>),
    occupied: &[(i32, i32)],
) -> Result<usize, PlotError> {
    if entries.is_empty() || placement == Legend::Hidden {
        return Ok(0);
    }
    let (w, h) = legend_size(entries);
    let (xr, yr) = plot;
    let inset = 10;
    let corner = |p: Legend| -> (i32, i32) {
        match p {
            Legend::UpperLeft => (xr.start + inset, yr.start + inset),
            Legend::LowerRight => (xr.end - inset - w, yr.end - inset - h),
            Legend::LowerLeft => (xr.start + inset, yr.end - inset - h),
            Legend::Outside => (xr.end + 18, yr.start),
            _ => (xr.end - inset - w, yr.start + inset),
        }
    };
    let score = |p: Legend| {
        if p == Legend::Outside {
            return 0;
        }
        let (cx, cy) = corner(p);
        occupied
            .iter()
            .filter(|(px, py)| {
                *px >= cx - 4 && *px <= cx + w + 4 && *py >= cy - 4 && *py <= cy + h + 4
            })
            .count()
    };
    let chosen = match placement {
        Legend::Auto => [
            Legend::UpperRight,
            Legend::UpperLeft,
            Legend::LowerRight,
            Legend::LowerLeft,
        ]
        .into_iter()
        .min_by_key(|p| score(*p))
        .unwrap_or(Legend::UpperRight),
        p => p,
    };
    let (x0, y0) = corner(chosen);
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + w, y0 + h)],
        WHITE.mix(0.92).filled(),
    ))?;
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + w, y0 + h)],
        LEGEND_BORDER.stroke_width(1),
    ))?;
    for (i, e) in entries.iter().enumerate() {
        let yc = y0 + LEGEND_PAD + LEGEND_ROW * i as i32 + (LEGEND_ROW - 4) / 2;
        draw_icon(root, &e.icon, x0 + LEGEND_PAD, yc)?;
        root.draw(&Text::new(
            e.label.clone(),
            (x0 + LEGEND_PAD + LEGEND_ICON + LEGEND_GAP, yc),
            text_style(LEGEND_PX, &TEXT, HPos::Left, VPos::Center),
        ))?;
    }
    Ok(score(chosen))
}

/// Whether an automatic legend is too big for the plot and goes outside.
pub(super) fn outside_legend(entries: &[LegendEntry], plot_w: i32, plot_h: i32) -> bool {
    let (w, h) = legend_size(entries);
    f64::from(h) > 0.6 * f64::from(plot_h) || f64::from(w) > 0.4 * f64::from(plot_w)
}
