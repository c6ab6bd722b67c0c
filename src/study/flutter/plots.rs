//! Charts of a flutter sweep: velocity root locus (paper Figures 5 and 18),
//! a zoom on its oscillatory roots when real roots dominate it, V-g and V-f.

use super::{Direction, FlutterDoc, PointKind};
use crate::report::plot::{self, Axes, Crossing, Marker, RootBranch, Series, VgOptions};
use crate::Error;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

impl FlutterDoc {
    fn locus_series(&self) -> Vec<Series> {
        self.tracked
            .branches
            .iter()
            .map(|b| Series::new(b.name.clone(), b.re.clone(), b.im.clone()))
            .collect()
    }

    /// The root-locus window of the oscillatory roots (`root_locus_zoom.svg`),
    /// when real roots stretch the full locus to more than twice its width.
    pub fn zoom_window(&self) -> Option<((f64, f64), (f64, f64))> {
        plot::oscillatory_window(&self.locus_series())
    }

    /// Write `root_locus.svg`, `root_locus_zoom.svg` (when
    /// [`FlutterDoc::zoom_window`] gives one), `v_g.svg` and `v_f.svg` into `dir`.
    pub fn write_plots(&self, dir: &Path) -> Result<Vec<PathBuf>, Error> {
        let perr = |p: &Path, e: plot::PlotError| Error::Write {
            path: p.display().to_string(),
            message: e.to_string(),
        };
        std::fs::create_dir_all(dir).map_err(|e| Error::Write {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?;
        let u = self.unit.label();
        let t = &self.tracked;
        let mut out = Vec::new();
        let mut save = |name: &str, svg: Result<String, plot::PlotError>| {
            let p = dir.join(name);
            let svg = svg.map_err(|e| perr(&p, e))?;
            plot::write_svg(&p, &svg).map_err(|e| perr(&p, e))?;
            out.push(p);
            Ok::<(), Error>(())
        };

        let locus = self.locus_series();
        // Destabilizing crossings first, so that the legend names them first.
        let mut flutter: Vec<_> = self
            .points
            .iter()
            .filter(|p| p.kind == PointKind::Flutter)
            .collect();
        flutter.sort_by_key(|p| p.direction != Direction::Destabilizing);
        let markers: Vec<Marker> = flutter
            .into_iter()
            .map(|p| {
                let m = Marker::new(
                    format!("{} {:.1} {u}, {:.2} Hz", p.branch, p.speed, p.frequency_hz),
                    0.0,
                    2.0 * PI * p.frequency_hz,
                );
                if p.direction == Direction::Destabilizing {
                    m.filled().legend("destabilizing crossing")
                } else {
                    m.legend("restabilizing crossing")
                }
            })
            .collect();
        let axes = Axes::new(
            format!(
                "{}: velocity root locus, {}-{} {u}",
                self.aircraft, self.from, self.to
            ),
            "Re(lambda) [1/s]",
            "Im(lambda) [rad/s]",
        )
        .endpoint_labels(format!("{} {u}", self.from), format!("{} {u}", self.to));
        save("root_locus.svg", plot::root_locus(&axes, &locus, &markers))?;
        if let Some(((xlo, xhi), (ylo, yhi))) = self.zoom_window() {
            let mut zoom = axes.clone().x_range(xlo, xhi).y_range(ylo, yhi);
            zoom.title = format!(
                "{}: velocity root locus, oscillatory roots, {}-{} {u}",
                self.aircraft, self.from, self.to
            );
            zoom.note = "Zoom of root_locus.svg: real roots further left, and the \
                         lower half plane (the mirror image), are off this chart"
                .into();
            save(
                "root_locus_zoom.svg",
                plot::root_locus(&zoom, &locus, &markers),
            )?;
        }

        let branches: Vec<RootBranch> = t
            .branches
            .iter()
            .map(|b| RootBranch::new(b.name.clone(), b.re.clone(), b.im.clone()))
            .collect();
        let crossings: Vec<Crossing> = self
            .points
            .iter()
            .map(|p| Crossing {
                speed: p.speed,
                frequency_hz: p.frequency_hz,
                destabilizing: p.direction == Direction::Destabilizing,
                label: format!("{:.1} {u}", p.speed),
            })
            .collect();
        let a = Axes::new(
            format!("{}: V-g (damping ratio vs speed)", self.aircraft),
            format!("airspeed [{u}]"),
            "damping ratio zeta",
        );
        save(
            "v_g.svg",
            plot::v_g(&a, &t.speeds, &branches, &crossings, &VgOptions::default()),
        )?;
        let a = Axes::new(
            format!("{}: V-f (frequency vs speed)", self.aircraft),
            format!("airspeed [{u}]"),
            "damped frequency [Hz]",
        );
        save("v_f.svg", plot::v_f(&a, &t.speeds, &branches, &crossings))?;
        Ok(out)
    }
}
