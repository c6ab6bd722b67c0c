//! The SVG charts of a [`GustDoc`]: tuned-gust envelopes, critical-gust
//! and sweep time responses, output PSDs.

use super::{num, slug, GustDoc, GustPeakDoc, ModelGustDoc};
use crate::analysis::gust::{self, OneMinusCosine};
use crate::model::StateSpace;
use crate::report::plot::{self, Axes, Series};
use crate::Error;
use std::path::{Path, PathBuf};

/// Stored samples of a time response in a chart.
const CHART_POINTS: usize = 1500;

impl GustDoc {
    /// The charts of every output into `dir`: `envelope_<output>.svg` (peak
    /// magnitude over H), `gusts_<output>.svg` (the critical gust's
    /// response of each model), `sweep_<output>.svg` (the first model's
    /// responses over H), `psd_<output>.svg`. Returns the files written.
    pub fn write_plots(&self, dir: &Path) -> Result<Vec<PathBuf>, Error> {
        let labelled: Vec<(String, &ModelGustDoc)> = self
            .models
            .iter()
            .map(|m| (m.kind.title().to_string(), m))
            .collect();
        let mut files = write_charts(dir, self, &labelled)?;
        if let Some(m) = self.models.first() {
            for o in &m.outputs {
                let path = dir.join(format!("sweep_{}.svg", slug(&o.output)));
                let step = self.gust.h.len().div_ceil(6).max(1);
                let mut series = Vec::new();
                for p in o.one_minus_cosine.iter().step_by(step) {
                    let kk = crate::analysis::residues::output_index(&m.model, &o.output)?;
                    let (t, y) = history(&m.model, kk, p)?;
                    series.push(Series::new(
                        format!("H = {} {}", num(p.h), self.lengths()),
                        t,
                        y,
                    ));
                }
                let axes = Axes::new(
                    format!(
                        "{}: {} 1-cos gust responses ({} model)",
                        self.aircraft,
                        o.output,
                        m.kind.name()
                    ),
                    "time (s)",
                    format!("{} ({})", o.output, o.unit),
                )
                .hline(0.0);
                write(&path, &axes, &series)?;
                files.push(path);
            }
        }
        Ok(files)
    }
}

fn write(path: &Path, axes: &Axes, series: &[Series]) -> Result<(), Error> {
    let svg = plot::line_chart(axes, series).map_err(|e| crate::study::chart("plot", e))?;
    plot::write_svg(path, &svg).map_err(|e| Error::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// The response of output `k` to one gust, at most [`CHART_POINTS`] samples.
fn history(m: &StateSpace<f64>, k: usize, p: &GustPeakDoc) -> Result<(Vec<f64>, Vec<f64>), Error> {
    let (t, y) = gust::response(m, k, &OneMinusCosine { h: p.h, u: p.u })
        .map_err(|e| crate::study::invalid(e.to_string()))?;
    let stride = t.len().div_ceil(CHART_POINTS).max(1);
    Ok((
        t.iter().step_by(stride).copied().collect(),
        y.iter().step_by(stride).copied().collect(),
    ))
}

/// The envelope, critical-gust and PSD charts of every output of `doc`,
/// one series per labelled model (models of `doc` or of other documents
/// with the same outputs and gusts: open and closed loop).
pub fn write_charts(
    dir: &Path,
    doc: &GustDoc,
    models: &[(String, &ModelGustDoc)],
) -> Result<Vec<PathBuf>, Error> {
    let mut files = Vec::new();
    let Some((_, first)) = models.first() else {
        return Ok(files);
    };
    for (k, o) in first.outputs.iter().enumerate() {
        let s = slug(&o.output);
        let ylabel = format!("{} ({})", o.output, o.unit);
        // the tuned-gust envelope
        let series: Vec<Series> = models
            .iter()
            .map(|(label, m)| {
                let p = &m.outputs[k].one_minus_cosine;
                Series::new(
                    label.clone(),
                    p.iter().map(|p| p.h).collect(),
                    p.iter().map(|p| p.peak.abs()).collect(),
                )
            })
            .collect();
        let axes = Axes::new(
            format!(
                "{}: tuned 1-cos gust envelope of {}",
                doc.aircraft, o.output
            ),
            format!("gradient distance H ({})", doc.lengths()),
            format!("peak |{}| ({})", o.output, o.unit),
        )
        .points();
        let path = dir.join(format!("envelope_{s}.svg"));
        write(&path, &axes, &series)?;
        files.push(path);
        // each model's critical gust
        let mut series = Vec::new();
        for (label, m) in models {
            let c = &m.outputs[k].critical;
            let kk = crate::analysis::residues::output_index(&m.model, &o.output)?;
            let (t, y) = history(&m.model, kk, c)?;
            series.push(Series::new(
                format!("{label}, H = {} {}", num(c.h), doc.lengths()),
                t,
                y,
            ));
        }
        let axes = Axes::new(
            format!("{}: {} in the critical 1-cos gust", doc.aircraft, o.output),
            "time (s)",
            ylabel.clone(),
        )
        .hline(0.0);
        let path = dir.join(format!("gusts_{s}.svg"));
        write(&path, &axes, &series)?;
        files.push(path);
        // spectral densities (stable models)
        let series: Vec<Series> = models
            .iter()
            .filter_map(|(label, m)| {
                m.outputs[k].psd.as_ref().map(|p| {
                    let (w, y): (Vec<f64>, Vec<f64>) = doc
                        .omega
                        .iter()
                        .zip(p)
                        .filter(|(_, y)| **y > 0.0)
                        .map(|(w, y)| (*w, *y))
                        .unzip();
                    Series::new(label.clone(), w, y)
                })
            })
            .filter(|s| !s.x.is_empty())
            .collect();
        if !series.is_empty() {
            let axes = Axes::new(
                format!(
                    "{}: PSD of {} in {} turbulence (sigma = {} {}, L = {} {})",
                    doc.aircraft,
                    o.output,
                    doc.turbulence.spectrum,
                    num(doc.turbulence.sigma),
                    doc.speeds(),
                    num(doc.turbulence.scale),
                    doc.lengths()
                ),
                "frequency (rad/s)",
                format!("PSD ({}^2 per rad/s)", o.unit),
            )
            .log_x()
            .log_y();
            let path = dir.join(format!("psd_{s}.svg"));
            write(&path, &axes, &series)?;
            files.push(path);
        }
    }
    Ok(files)
}
