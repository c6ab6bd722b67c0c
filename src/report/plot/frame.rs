//! Frame: title, axes, grid and reference lines; the chart functions draw into it.

use super::*;

pub(super) type Root<'b> = DrawingArea<SVGBackend<'b>, Shift>;
pub(super) type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<AxisSpec, AxisSpec>>;

pub(super) struct Frame<'t> {
    pub(super) size: (u32, u32),
    pub(super) axes: &'t Axes,
    pub(super) x: AxisSpec,
    pub(super) y: AxisSpec,
    pub(super) x_grid: bool,
    pub(super) y_grid: bool,
    /// Extra room below the axis for hand-drawn x tick labels.
    pub(super) x_label_extra: u32,
    pub(super) legend: Vec<LegendEntry>,
}

/// Approximate plotting-area size for a canvas, before layout.
pub(super) fn estimated_plot_size(size: (u32, u32), title: &str) -> (f64, f64) {
    let top = if title.is_empty() { 20.0 } else { 50.0 };
    (f64::from(size.0) - 120.0, f64::from(size.1) - top - 70.0)
}

/// Tick count for an axis of `len` pixels, one label per `spacing` pixels.
pub(super) fn tick_target(len: f64, spacing: f64) -> usize {
    (len / spacing).clamp(3.0, 12.0) as usize
}

/// Point `(x, y)` in data coordinates to pixels.
pub(super) fn px(chart: &Chart<'_, '_>, x: f64, y: f64) -> (i32, i32) {
    chart.backend_coord(&(x, y))
}

impl Frame<'_> {
    /// Lay out title, axes and grid, add the reference lines, call `draw` for
    /// the content, then add the legend. `draw` appends the pixels it covered,
    /// so that an automatic legend can avoid them; if every corner would hide
    /// data, the chart is drawn again with the legend outside.
    pub(super) fn render<F>(self, draw: F) -> Result<String, PlotError>
    where
        F: Fn(&Chart<'_, '_>, &Root<'_>, &mut Vec<(i32, i32)>) -> Result<(), PlotError>,
    {
        let (svg, hidden) = self.render_pass(&draw, false)?;
        if hidden > 0 && self.axes.legend == Legend::Auto && self.room_outside() {
            return Ok(self.render_pass(&draw, true)?.0);
        }
        Ok(svg)
    }

    /// Whether a legend outside the plot leaves most of the width to the plot.
    pub(super) fn room_outside(&self) -> bool {
        f64::from(legend_size(&self.legend).0 + 30) <= 0.3 * f64::from(self.size.0)
    }

    /// One rendering; also returns how many data pixels the legend covers.
    pub(super) fn render_pass<F>(
        &self,
        draw: &F,
        legend_outside: bool,
    ) -> Result<(String, usize), PlotError>
    where
        F: Fn(&Chart<'_, '_>, &Root<'_>, &mut Vec<(i32, i32)>) -> Result<(), PlotError>,
    {
        let (w, h) = check_size(self.size)?;
        let hidden;
        let mut buf = String::new();
        {
            let root = SVGBackend::with_string(&mut buf, (w, h)).into_drawing_area();
            root.fill(&WHITE)?;

            let top = if self.axes.title.is_empty() {
                16
            } else {
                let t = fit_text(&self.axes.title, TITLE_PX, f64::from(w) - 40.0);
                root.draw(&Text::new(
                    t,
                    (w as i32 / 2, 14),
                    font(TITLE_PX)
                        .style(FontStyle::Bold)
                        .color(&TEXT)
                        .pos(Pos::new(HPos::Center, VPos::Top)),
                ))?;
                (14.0 + TITLE_PX * 1.25 + 14.0) as u32
            };

            let (pw, ph) = estimated_plot_size((w, h), &self.axes.title);
            let legend_outside = !self.legend.is_empty()
                && (legend_outside
                    || match self.axes.legend {
                        Legend::Outside => true,
                        Legend::Auto => {
                            self.room_outside()
                                && outside_legend(&self.legend, pw as i32, ph as i32)
                        }
                        _ => false,
                    });
            let right = if legend_outside {
                (legend_size(&self.legend).0 + 30) as u32
            } else {
                // Room for half of the last x tick label.
                let last = self.x.tick_labels().last().unwrap_or_default();
                (text_width(&last, TICK_PX) / 2.0 + 12.0).max(24.0) as u32
            };
            let desc_h = (DESC_PX * 1.3) as u32;
            let y_desc = if self.axes.y_label.is_empty() {
                0
            } else {
                desc_h + 8
            };
            let x_desc = if self.axes.x_label.is_empty() {
                0
            } else {
                desc_h + 6
            };
            let y_ticks = self
                .y
                .tick_labels()
                .map(|s| text_width(&s, TICK_PX))
                .fold(0.0, f64::max);
            let y_area = (2 * TICK_LEN) as u32 + y_ticks.ceil() as u32 + 6 + y_desc;
            let x_area =
                (2 * TICK_LEN) as u32 + (TICK_PX * 1.25) as u32 + 6 + x_desc + self.x_label_extra;

            let mut chart = ChartBuilder::on(&root)
                .margin_top(top)
                .margin_right(right)
                .margin_left(12)
                .margin_bottom(if self.axes.note.is_empty() {
                    10
                } else {
                    10 + (NOTE_PX * 1.5) as u32
                })
                .x_label_area_size(x_area)
                .y_label_area_size(y_area)
                .build_cartesian_2d(self.x.clone(), self.y.clone())?;

            let x_fmt = |v: &f64| self.x.format.format(*v);
            let y_fmt = |v: &f64| self.y.format.format(*v);
            let tick_font = font(TICK_PX).color(&TICK_TEXT);
            let desc_font = font(DESC_PX).color(&TEXT);
            {
                let mut mesh = chart.configure_mesh();
                mesh.x_label_formatter(&x_fmt)
                    .y_label_formatter(&y_fmt)
                    .label_style(tick_font)
                    .axis_desc_style(desc_font)
                    .bold_line_style(GRID.stroke_width(1))
                    .light_line_style(GRID_MINOR.stroke_width(1))
                    .axis_style(AXIS.stroke_width(1))
                    .set_all_tick_mark_size(TICK_LEN);
                if !self.axes.x_label.is_empty() {
                    mesh.x_desc(self.axes.x_label.clone());
                }
                if !self.axes.y_label.is_empty() {
                    mesh.y_desc(self.axes.y_label.clone());
                }
                if !self.x_grid {
                    mesh.disable_x_mesh();
                }
                if !self.y_grid {
                    mesh.disable_y_mesh();
                }
                mesh.draw()?;
            }

            // Reference lines under the data.
            let (xr, yr) = chart.plotting_area().get_pixel_range();
            for &v in self.axes.hlines.iter().filter(|v| self.y.contains(**v)) {
                let y = px(&chart, self.x.lo, v).1;
                root.draw(&DashedPathElement::new(
                    vec![(xr.start, y), (xr.end, y)],
                    6,
                    4,
                    REFERENCE.stroke_width(1),
                ))?;
            }
            for &v in self.axes.vlines.iter().filter(|v| self.x.contains(**v)) {
                let x = px(&chart, v, self.y.lo).0;
                root.draw(&DashedPathElement::new(
                    vec![(x, yr.start), (x, yr.end)],
                    6,
                    4,
                    REFERENCE.stroke_width(1),
                ))?;
            }

            let mut occupied = Vec::new();
            draw(&chart, &root, &mut occupied)?;

            let placement = if legend_outside {
                Legend::Outside
            } else {
                self.axes.legend
            };
            hidden = draw_legend(&root, &self.legend, placement, (xr, yr), &occupied)?;
            if !self.axes.note.is_empty() {
                let note = fit_text(&self.axes.note, NOTE_PX, f64::from(w) - 24.0);
                root.draw(&Text::new(
                    note,
                    (12, h as i32 - 6),
                    text_style(NOTE_PX, &TICK_TEXT, HPos::Left, VPos::Bottom),
                ))?;
            }
            root.present()?;
        }
        Ok((buf, hidden))
    }
}

/// Draw data polyline pieces (data coordinates) in pixels.
pub(super) fn draw_pieces(
    chart: &Chart<'_, '_>,
    pieces: &[Vec<(f64, f64)>],
    color: &RGBColor,
    is_dashed: bool,
    occupied: &mut Vec<(i32, i32)>,
) -> Result<(), PlotError> {
    let style = color.stroke_width(2);
    // Pieces are already clipped to the axes (plotters does not clip paths);
    // plotters maps them to pixels through the chart's coordinates.
    let area = chart.plotting_area();
    for piece in pieces {
        if piece.len() == 1 {
            area.draw(&Circle::new(piece[0], 2, color.filled()))?;
        } else if is_dashed {
            area.draw(&DashedPathElement::new(piece.iter().copied(), 9, 5, style))?;
        } else {
            area.draw(&PathElement::new(piece.clone(), style))?;
        }
        let pix: Vec<(i32, i32)> = piece.iter().map(|&(x, y)| px(chart, x, y)).collect();
        sample_path(&pix, occupied);
    }
    Ok(())
}

pub(super) fn check_series(series: &[Series]) -> Result<(), PlotError> {
    if series.is_empty() {
        return Err(PlotError::Empty("no series given"));
    }
    for s in series {
        if s.x.len() != s.y.len() {
            return Err(PlotError::SeriesLength {
                label: s.label.clone(),
                x_len: s.x.len(),
                y_len: s.y.len(),
            });
        }
    }
    Ok(())
}

/// Plottable coordinates of all series, for range fitting.
pub(super) fn plottable(series: &[Series], log_x: bool, log_y: bool) -> (Vec<f64>, Vec<f64>) {
    let ok = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
    series
        .iter()
        .flat_map(|s| s.x.iter().zip(&s.y))
        .filter(|(x, y)| ok(**x, log_x) && ok(**y, log_y))
        .map(|(x, y)| (*x, *y))
        .unzip()
}

pub(super) fn numeric_axes(
    axes: &Axes,
    size: (u32, u32),
    mut xs: Vec<f64>,
    mut ys: Vec<f64>,
    x_pad: f64,
    y_pad: f64,
) -> Result<(AxisSpec, AxisSpec), PlotError> {
    if xs.is_empty() && axes.x_range.is_none() || ys.is_empty() && axes.y_range.is_none() {
        return Err(PlotError::NoFiniteData);
    }
    let ok = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
    xs.extend(axes.vlines.iter().filter(|v| ok(**v, axes.log_x)));
    ys.extend(axes.hlines.iter().filter(|v| ok(**v, axes.log_y)));
    let (xlo, xhi) = axis_range("x", axes.x_range, &xs, axes.log_x, x_pad)?;
    let (ylo, yhi) = axis_range("y", axes.y_range, &ys, axes.log_y, y_pad)?;
    let (pw, ph) = estimated_plot_size(size, &axes.title);
    Ok((
        AxisSpec::numeric(xlo, xhi, axes.log_x, tick_target(pw, 95.0)),
        AxisSpec::numeric(ylo, yhi, axes.log_y, tick_target(ph, 55.0)),
    ))
}
