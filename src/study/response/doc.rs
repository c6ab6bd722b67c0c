//! Writing a [`ResponseDoc`]: summary tables, CSV, SVG charts and the
//! report text.

use super::*;

fn write(path: &Path, svg: &str) -> Result<(), Error> {
    plot::write_svg(path, svg).map_err(|e| Error::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

impl ResponseDoc {
    fn deg(&self) -> bool {
        self.deflection_unit == "deg"
    }

    fn what(&self) -> String {
        if self.deflection_unit.starts_with("csv") {
            format!("response to the input history ({})", self.input)
        } else {
            format!(
                "{} response to {} = {} {}",
                self.kind.name(),
                self.input,
                self.deflection,
                self.deflection_unit
            )
        }
    }

    /// Summary table: model, output, peak, value at `t_end`, steady state.
    pub fn summary_table(&self) -> Table {
        let header = [
            "Model",
            "Output",
            "Unit",
            "Peak",
            "t_peak (s)",
            &format!("At {} s", self.t_end),
            "Steady state (DC gain)",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let f = |x: f64| format!("{:.5}", if x.abs() < 1e-12 { 0.0 } else { x });
        let rows = self
            .models
            .iter()
            .flat_map(|m| {
                m.summary.iter().map(move |s| {
                    vec![
                        m.kind.name().to_string(),
                        s.output.clone(),
                        s.unit.clone(),
                        f(s.peak),
                        format!("{:.3}", s.t_peak),
                        f(s.final_value),
                        match (s.steady_state, m.stable) {
                            (None, _) => "-".into(),
                            (Some(x), true) => f(x),
                            (Some(x), false) => format!("{} (unstable)", f(x)),
                        },
                    ]
                })
            })
            .collect();
        Table { header, rows }
    }

    /// Human-readable text (the CLI's default output).
    pub fn to_text(&self) -> String {
        let speeds: Vec<String> = self
            .models
            .iter()
            .map(|m| format!("{} {:.1} {}", m.kind.name(), m.speed, self.units.speed))
            .collect();
        format!(
            "{}: {}, t = 0..{} s, dt = {} s (exact ZOH); V: {}\n\n{}\n",
            self.aircraft,
            self.what(),
            self.t_end,
            self.dt,
            speeds.join(", "),
            self.summary_table().to_text()
        ) + &skipped_notes(&self.skipped)
    }

    /// Stored samples as CSV: `model,t,<outputs...>` (state units).
    pub fn to_csv(&self) -> String {
        let outs: Vec<&String> = self.output_units.keys().collect();
        let mut header = vec!["model".to_string(), "t".to_string()];
        header.extend(outs.iter().map(|o| o.to_string()));
        let mut rows = Vec::new();
        for m in &self.models {
            for (i, t) in m.t.iter().enumerate() {
                let mut r = vec![m.kind.name().to_string(), format!("{t}")];
                for o in &outs {
                    r.push(
                        m.outputs
                            .get(*o)
                            .map_or(String::new(), |y| format!("{:e}", y[i])),
                    );
                }
                rows.push(r);
            }
        }
        Table { header, rows }.to_csv()
    }

    /// The models' responses on one chart (paper Figure 4 style), angles and
    /// rates in deg and deg/s when the deflection is in deg.
    pub fn write_plot(&self, path: &Path) -> Result<(), Error> {
        let mut series = Vec::new();
        let one = self.output_units.len() == 1;
        let mut units = Vec::new();
        for m in &self.models {
            for (o, y) in &m.outputs {
                let (f, unit) = display(
                    self.output_units.get(o).map_or("-", String::as_str),
                    self.deg(),
                );
                if !units.contains(&unit) {
                    units.push(unit);
                }
                let label = if one {
                    m.kind.title().to_string()
                } else {
                    format!("{} {o}", m.kind.title())
                };
                series.push(Series::new(
                    label,
                    m.t.clone(),
                    y.iter().map(|v| v * f).collect(),
                ));
            }
        }
        let names: Vec<&str> = self.output_units.keys().map(String::as_str).collect();
        let title = format!("{}: {} ({})", self.aircraft, names.join(", "), self.what());
        let axes = Axes::new(
            &title,
            "time (s)",
            format!("{} ({})", names.join(", "), units.join(", ")),
        )
        .hline(0.0);
        let svg = plot::line_chart(&axes, &series).map_err(|e| crate::study::chart("plot", e))?;
        write(path, &svg)
    }

    /// Bode charts of `output` from the input: magnitude (dB, output unit per
    /// rad) at `path` and unwrapped phase (deg) at `<stem>_phase.svg`.
    /// Returns the files written.
    pub fn write_bode(
        &self,
        path: &Path,
        output: &str,
        wmin: f64,
        wmax: f64,
    ) -> Result<Vec<std::path::PathBuf>, Error> {
        if self.deflection_unit.starts_with("csv") {
            return Err(crate::study::invalid(
                "--bode needs --input (not --input-csv)",
            ));
        }
        let ws = log_space(wmin, wmax, 400)?;
        let (mut mag, mut ph) = (Vec::new(), Vec::new());
        for m in &self.models {
            let h = frequency_response(&m.model, output, &self.input, &ws)?;
            mag.push(Series::new(m.kind.title(), ws.clone(), magnitude_db(&h)));
            ph.push(Series::new(m.kind.title(), ws.clone(), phase_deg(&h)));
        }
        let title = format!("{}: {output} / {}", self.aircraft, self.input);
        let ax = |y: &str, what: &str| {
            Axes::new(format!("{title}, {what}"), "frequency (rad/s)", y).log_x()
        };
        let unit = format!("dB, {} per rad", display_unit_raw(output, &self.units));
        let svg = plot::line_chart(&ax(&unit, "magnitude"), &mag)
            .map_err(|e| crate::study::chart("plot", e))?;
        write(path, &svg)?;
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("bode");
        let phase_path = path.with_file_name(format!("{stem}_phase.svg"));
        let svg = plot::line_chart(&ax("phase (deg)", "phase"), &ph)
            .map_err(|e| crate::study::chart("plot", e))?;
        write(&phase_path, &svg)?;
        Ok(vec![path.to_path_buf(), phase_path])
    }
}

/// One `note:` line per skipped model.
pub fn skipped_notes(skipped: &[Skipped]) -> String {
    skipped
        .iter()
        .map(|s| format!("note: {} model skipped: {}\n", s.kind.name(), s.reason))
        .collect()
}

fn display_unit_raw(name: &str, u: &UnitsDoc) -> String {
    crate::model::signal_unit(name, u.speed, u.length).unwrap_or_else(|| "-".into())
}
