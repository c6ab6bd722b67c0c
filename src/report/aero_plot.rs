//! Charts of the aero layer: the planform with its lattice, flaps and mode
//! node lines, and the spanwise loadings of the unit inputs.

use super::plot::{line_chart, Axes, PlotError, Series};
use crate::aero::{geometry::planform_at, AeroDerivatives};
use crate::vehicle::Vehicle;
use plotters::prelude::*;

const COLORS: [RGBColor; 6] = [
    RGBColor(0x4E, 0x79, 0xA7),
    RGBColor(0xF2, 0x8E, 0x2B),
    RGBColor(0xE1, 0x57, 0x59),
    RGBColor(0x76, 0xB7, 0xB2),
    RGBColor(0x59, 0xA1, 0x4F),
    RGBColor(0xB0, 0x7A, 0xA1),
];

/// Top view of the planform (nose up, span across): panels, flaps (shaded
/// by their coverage of each panel), the moment reference and, for each
/// mode, its node line (where the shape's displacement
/// `plunge - twist (x - x_axis)` vanishes within the chord).
pub fn planform(veh: &Vehicle<f64>, d: &AeroDerivatives<f64>) -> Result<String, PlotError> {
    let g = veh.geometry.as_ref().ok_or(PlotError::Empty("geometry"))?;
    let lat = &d.lattice;
    let s = lat.edges[lat.ns];
    let (mut xmax, mut xmin) = (f64::MIN, f64::MAX);
    for sec in &g.sections {
        xmax = xmax.max(sec.x_le + sec.chord);
        xmin = xmin.min(sec.x_le);
    }
    let pad = 0.06 * (2.0 * s).max(xmax - xmin);
    let mut svg = String::new();
    {
        let w = 900u32;
        let h = ((w as f64) * (xmax - xmin + 2.0 * pad) / (2.0 * s + 2.0 * pad)).clamp(300.0, 900.0)
            as u32
            + 60;
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{}: planform, lattice, flaps and mode node lines", veh.name),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(50)
            .build_cartesian_2d((-s - pad)..(s + pad), (-(xmax + pad))..(-(xmin - pad)))?;
        chart
            .configure_mesh()
            .x_desc(format!("y [{}]", veh.units.length()))
            .y_desc(format!("-x [{}]", veh.units.length()))
            .light_line_style(WHITE)
            .draw()?;
        let nc = lat.nc;
        let grey = RGBColor(0x9a, 0x9a, 0x9a);
        for side in [1.0, -1.0] {
            for k in 0..lat.ns {
                let (ya, yb) = (lat.edges[k], lat.edges[k + 1]);
                let (xa, ca) = planform_at(g, &ya);
                let (xb, cb) = planform_at(g, &yb);
                for m in 0..nc {
                    let (f0, f1) = (m as f64 / nc as f64, (m + 1) as f64 / nc as f64);
                    let quad = vec![
                        (side * ya, -(xa + f0 * ca)),
                        (side * yb, -(xb + f0 * cb)),
                        (side * yb, -(xb + f1 * cb)),
                        (side * ya, -(xa + f1 * ca)),
                    ];
                    // flap coverage of this panel
                    let mut cover = 0.0;
                    let mut color = COLORS[0];
                    for (fi, _) in g.flaps.iter().enumerate() {
                        let wgt = crate::aero::geometry::flap_weights(g, lat, fi)[k * nc + m];
                        if wgt > cover {
                            cover = wgt;
                            color = COLORS[(fi + 1) % COLORS.len()];
                        }
                    }
                    if cover > 0.0 {
                        chart.draw_series(std::iter::once(Polygon::new(
                            quad.clone(),
                            color.mix(0.15 + 0.5 * cover).filled(),
                        )))?;
                    }
                    let mut outline = quad.clone();
                    outline.push(quad[0]);
                    chart.draw_series(std::iter::once(PathElement::new(
                        outline,
                        grey.stroke_width(1),
                    )))?;
                }
            }
        }
        // moment reference
        chart
            .draw_series(std::iter::once(Cross::new(
                (0.0, -g.x_ref),
                8,
                BLACK.stroke_width(2),
            )))?
            .label("x_ref")
            .legend(|(x, y)| Cross::new((x, y), 5, BLACK.stroke_width(2)));
        // node lines
        for (i, m) in veh.modes.iter().enumerate().take(COLORS.len()) {
            let Some(shape) = &m.shape else { continue };
            let at = crate::aero::virtual_work::ShapeAtStrips::new(shape, &lat.strip_y);
            let color = COLORS[i % COLORS.len()];
            let mut pts = Vec::new();
            for k in 0..lat.ns {
                for (side, h, th, xa) in [
                    (1.0, at.plunge_r[k], at.twist_r[k], at.axis_r[k]),
                    (-1.0, at.plunge_l[k], at.twist_l[k], at.axis_l[k]),
                ] {
                    if th.abs() > 1e-12 {
                        let x0 = xa + h / th;
                        let (xl, c) = (lat.strip_xle[k], lat.strip_chord[k]);
                        if x0 >= xl && x0 <= xl + c {
                            pts.push((side * lat.strip_y[k], -x0));
                        }
                    }
                }
            }
            chart
                .draw_series(pts.iter().map(|p| Circle::new(*p, 3, color.filled())))?
                .label(format!("node line: {}", m.name))
                .legend(move |(x, y)| Circle::new((x, y), 4, color.filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()?;
        root.present()?;
    }
    Ok(svg)
}

/// Spanwise loading `c_l c / cbar` of each named unit input (`alpha` per
/// rad, `q` per `q/V`, controls per rad, modes per unit `eta`), over the
/// whole span.
pub fn loadings(
    veh: &Vehicle<f64>,
    d: &AeroDerivatives<f64>,
    which: &dyn Fn(&str) -> bool,
    title: &str,
) -> Result<String, PlotError> {
    let lat = &d.lattice;
    let cref = veh.reference.chord;
    let mut series = Vec::new();
    for (name, l) in &d.loadings {
        if !which(name) {
            continue;
        }
        let mut x = Vec::with_capacity(2 * lat.ns);
        let mut y = Vec::with_capacity(2 * lat.ns);
        for k in (0..lat.ns).rev() {
            x.push(-lat.strip_y[k]);
            y.push(l.lift_l[k] / (lat.strip_dy[k] * cref));
        }
        for k in 0..lat.ns {
            x.push(lat.strip_y[k]);
            y.push(l.lift_r[k] / (lat.strip_dy[k] * cref));
        }
        series.push(Series::new(name.clone(), x, y));
    }
    let axes = Axes::new(
        title,
        format!("y [{}]", veh.units.length()),
        "c_l c / cbar per unit input",
    )
    .hline(0.0);
    line_chart(&axes, &series)
}
