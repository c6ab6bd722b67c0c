//! The text, tables and CSV of a [`GustDoc`].

use super::{num, opt, GustDoc};
use crate::study::table::Table;

impl GustDoc {
    pub(super) fn lengths(&self) -> &'static str {
        self.units.length
    }
    pub(super) fn speeds(&self) -> &'static str {
        self.units.speed
    }

    /// One line on the flight condition, the gusts and the turbulence.
    pub fn heading(&self) -> String {
        let (h0, h1) = (
            self.gust.h.iter().copied().fold(f64::INFINITY, f64::min),
            self.gust
                .h
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max),
        );
        let velocity = match &self.gust.f_g {
            Some(f) => format!(
                "U_ds by 14 CFR 25.341(a) (Fg = {}) from {} to {} {}",
                num(*f),
                num(self.gust.u.iter().copied().fold(f64::INFINITY, f64::min)),
                num(self
                    .gust
                    .u
                    .iter()
                    .copied()
                    .fold(f64::NEG_INFINITY, f64::max)),
                self.speeds()
            ),
            None => format!(
                "U_ds = {} {} (given)",
                num(self.gust.u.first().copied().unwrap_or(0.0)),
                self.speeds()
            ),
        };
        let alt = self.altitude.map_or(String::new(), |a| {
            format!(", altitude {} {}", num(a), self.lengths())
        });
        format!(
            "{} at V = {} {}{alt}, density {} {}: 1-cos vertical gusts, H = {} to {} {} ({} \
             values), {velocity}; {} turbulence, sigma = {} {}, L = {} {}",
            self.aircraft,
            num(self.speed),
            self.speeds(),
            num(self.density),
            self.units.density,
            num(h0),
            num(h1),
            self.lengths(),
            self.gust.h.len(),
            self.turbulence.spectrum,
            num(self.turbulence.sigma),
            self.speeds(),
            num(self.turbulence.scale),
            self.lengths()
        )
    }

    /// Per model and output: the critical gust, RMS and N0.
    pub fn summary_table(&self) -> Table {
        let header = vec![
            "Model".into(),
            "Output".into(),
            "Unit".into(),
            format!("Critical H ({})", self.lengths()),
            format!("U_ds ({})", self.speeds()),
            "Peak".into(),
            "t_peak (s)".into(),
            "RMS".into(),
            "N0 (Hz)".into(),
        ];
        let mut rows = Vec::new();
        for m in &self.models {
            for o in &m.outputs {
                rows.push(vec![
                    m.kind.name().to_string(),
                    o.output.clone(),
                    o.unit.clone(),
                    num(o.critical.h),
                    num(o.critical.u),
                    num(o.critical.peak),
                    format!("{:.4}", o.critical.t_peak),
                    opt(o.rms),
                    opt(o.n0),
                ]);
            }
        }
        Table { header, rows }
    }

    /// The sweep: one row per H, one column per model and output (peaks).
    pub fn sweep_table(&self) -> Table {
        let mut header = vec![
            format!("H ({})", self.lengths()),
            format!("U_ds ({})", self.speeds()),
        ];
        for m in &self.models {
            for o in &m.outputs {
                header.push(format!("{} {}", m.kind.name(), o.output));
            }
        }
        let rows = (0..self.gust.h.len())
            .map(|i| {
                let mut r = vec![num(self.gust.h[i]), num(self.gust.u[i])];
                for m in &self.models {
                    for o in &m.outputs {
                        r.push(num(o.one_minus_cosine[i].peak));
                    }
                }
                r
            })
            .collect();
        Table { header, rows }
    }

    fn notes(&self) -> String {
        let mut s = crate::study::response::skipped_notes(&self.skipped);
        for m in &self.models {
            for o in &m.outputs {
                for n in &o.notes {
                    s.push_str(&format!("note: {} {}: {n}\n", m.kind.name(), o.output));
                }
            }
        }
        s
    }

    /// The text of `flexdyn gust`.
    pub fn to_text(&self) -> String {
        format!(
            "{}\n{}\n\nPeaks over the gradient distances\n{}\n{}",
            self.heading(),
            self.summary_table().to_text(),
            self.sweep_table().to_text(),
            self.notes()
        )
    }

    /// CSV: one row per model, output and H (RMS and N0 repeated).
    pub fn to_csv(&self) -> String {
        let header = [
            "model", "output", "unit", "h", "u", "peak", "t_peak", "rms", "n0",
        ]
        .map(String::from)
        .to_vec();
        let e = |x: Option<f64>| x.map_or(String::new(), |x| format!("{x:e}"));
        let mut rows = Vec::new();
        for m in &self.models {
            for o in &m.outputs {
                for p in &o.one_minus_cosine {
                    rows.push(vec![
                        m.kind.name().to_string(),
                        o.output.clone(),
                        o.unit.clone(),
                        format!("{:e}", p.h),
                        format!("{:e}", p.u),
                        format!("{:e}", p.peak),
                        format!("{:e}", p.t_peak),
                        e(o.rms),
                        e(o.n0),
                    ]);
                }
            }
        }
        Table { header, rows }.to_csv()
    }
}
