//! `[optimize.gust]`: the gust loads of the optimum against the open loop
//! (the optimum with every `[[feedback]]` gain set to 0) for a
//! gust-load-alleviation study: per output the RMS and zero-crossing rate
//! in turbulence and the critical 1-cos peak, their change, and the PSD,
//! critical-gust and envelope charts of both ([`crate::study::gust`]).

use super::fields::field;
use super::spec::Built;
use crate::analysis::turbulence::{Spectrum, Turbulence};
use crate::study::gust::{gust_doc, write_charts, GustDoc, GustSpec};
use crate::study::table::Table;
use crate::vehicle::Vehicle;
use crate::Error;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The section as written (numbers in the aircraft file's units).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GustReportSpec {
    /// Outputs to report (model outputs, `nz_cg`, accelerometers, the
    /// fed-back controls' commands).
    pub outputs: Vec<String>,
    /// Design gust velocity `U_ds` (default: 14 CFR 25.341(a)).
    pub u: Option<f64>,
    /// Gradient distances (default: the rule's 30 to 350 ft).
    pub h: Option<Vec<f64>>,
    /// `dryden` or `von_karman` (default).
    pub spectrum: Option<String>,
    /// RMS gust velocity (default 1).
    pub sigma: Option<f64>,
    /// Scale length (default 2,500 ft).
    pub scale: Option<f64>,
    /// `[w_min, w_max]` of the PSDs, rad/s (default [0.1, 1000]).
    pub frequencies: Option<Vec<f64>>,
}

pub(crate) const GUST_KEYS: crate::vehicle::file::Section = crate::vehicle::file::Section {
    keys: crate::vehicle::file::fields_of::<GustReportSpec>,
    children: &[],
};

impl GustReportSpec {
    /// Check against `v`: the computation's spec (its model is the
    /// section's).
    pub fn plan(&self, file: &str, v: &Vehicle<f64>) -> Result<GustSpec, Error> {
        let f = |k: &str, m: String| field(file, format!("gust.{k}"), m);
        if v.feedback.is_empty() {
            return Err(f(
                "outputs",
                "compares the closed loop with the open loop: the aircraft has no [[feedback]] \
                 loop"
                    .into(),
            ));
        }
        if self.outputs.is_empty() {
            return Err(f("outputs", "give at least one output, e.g. nz_cg".into()));
        }
        let mut spec = GustSpec::new(v, self.outputs.clone());
        spec.velocity = self.u;
        if let Some(h) = &self.h {
            spec.h = h.clone();
        }
        if let Some(s) = &self.spectrum {
            spec.turbulence.spectrum = Spectrum::parse(s).ok_or_else(|| {
                f(
                    "spectrum",
                    format!("expected dryden or von_karman, found `{s}`"),
                )
            })?;
        }
        let Turbulence { sigma, scale, .. } = spec.turbulence;
        spec.turbulence.sigma = self.sigma.unwrap_or(sigma);
        spec.turbulence.scale = self.scale.unwrap_or(scale);
        match self.frequencies.as_deref() {
            None => {}
            Some([a, b]) => spec.omega = (*a, *b),
            Some(x) => {
                return Err(f(
                    "frequencies",
                    format!("expected [w_min, w_max] in rad/s, found {x:?}"),
                ))
            }
        }
        // the checks of the computation itself, on the file's design
        gust_doc(v, &spec).map_err(|e| field(file, "gust", e.to_string()))?;
        Ok(spec)
    }
}

/// Open and closed loop.
#[derive(Debug, Clone, Serialize)]
pub struct GustReportDoc {
    pub open_loop: GustDoc,
    pub closed_loop: GustDoc,
}

/// The report of a solved section at the optimum `end`.
pub fn gust_report(
    built: &Built,
    spec: &GustSpec,
    end: &Vehicle<f64>,
) -> Result<GustReportDoc, Error> {
    let mut spec = spec.clone();
    spec.models = vec![built.model];
    spec.lenient = false;
    let mut open = end.clone();
    for l in &mut open.feedback {
        l.gain = 0.0;
    }
    Ok(GustReportDoc {
        open_loop: gust_doc(&open, &spec)?,
        closed_loop: gust_doc(end, &spec)?,
    })
}

fn num(x: f64) -> String {
    crate::fmt::sig(x, 5)
}

fn change(open: Option<f64>, closed: Option<f64>) -> String {
    match (open, closed) {
        (Some(o), Some(c)) if o != 0.0 => format!("{:+.1} %", 100.0 * (c / o - 1.0)),
        _ => "-".into(),
    }
}

impl GustReportDoc {
    /// The report section.
    pub fn markdown(&self) -> String {
        let (o, c) = (&self.open_loop, &self.closed_loop);
        let mut md = format!(
            "## Gust loads: open and closed loop\n\n{} (open loop: every [[feedback]] gain 0; \
             closed loop: the optimum; {} model).\n\n",
            c.heading(),
            c.models.first().map_or("-", |m| m.kind.name())
        );
        let header = [
            "Output",
            "Unit",
            "RMS open",
            "RMS closed",
            "change",
            "N0 open (Hz)",
            "N0 closed (Hz)",
            "critical peak open",
            "critical peak closed",
            "change",
        ]
        .map(String::from)
        .to_vec();
        let mut rows = Vec::new();
        if let (Some(mo), Some(mc)) = (o.models.first(), c.models.first()) {
            for (a, b) in mo.outputs.iter().zip(&mc.outputs) {
                let opt = |x: Option<f64>| x.map_or("-".into(), num);
                rows.push(vec![
                    format!("`{}`", a.output),
                    a.unit.clone(),
                    opt(a.rms),
                    opt(b.rms),
                    change(a.rms, b.rms),
                    opt(a.n0),
                    opt(b.n0),
                    format!("{} (H = {})", num(a.critical.peak.abs()), num(a.critical.h)),
                    format!("{} (H = {})", num(b.critical.peak.abs()), num(b.critical.h)),
                    change(Some(a.critical.peak.abs()), Some(b.critical.peak.abs())),
                ]);
            }
        }
        md.push_str(&format!("{}\n\n", Table { header, rows }.to_markdown()));
        if let Some(m) = c.models.first() {
            for out in &m.outputs {
                let s = crate::study::gust::slug(&out.output);
                md.push_str(&format!(
                    "`{}`: ![PSD](gust/psd_{s}.svg) ![critical 1-cos gust](gust/gusts_{s}.svg) \
                     ![tuned-gust envelope](gust/envelope_{s}.svg)\n\n",
                    out.output
                ));
            }
        }
        md
    }

    /// The charts into `dir/gust/`.
    pub fn write_files(&self, dir: &Path) -> Result<(), Error> {
        let d = dir.join("gust");
        std::fs::create_dir_all(&d).map_err(|e| Error::Write {
            path: d.display().to_string(),
            message: e.to_string(),
        })?;
        let (Some(o), Some(c)) = (
            self.open_loop.models.first(),
            self.closed_loop.models.first(),
        ) else {
            return Ok(());
        };
        write_charts(
            &d,
            &self.closed_loop,
            &[("open loop".to_string(), o), ("closed loop".to_string(), c)],
        )?;
        Ok(())
    }
}
