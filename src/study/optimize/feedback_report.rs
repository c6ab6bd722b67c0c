//! Markdown and charts of `[optimize.suppression]`: open- vs closed-loop
//! flutter speed, V-g and velocity root locus of both (`open_loop/`,
//! `closed_loop/`), the margins table and the gain schedule
//! (`feedback_schedule.svg`).

use super::feedback::FeedbackDoc;
use crate::analysis::Margin;
use crate::report::plot::{self, Axes, Series};
use crate::study::table::Table;
use crate::Error;
use std::path::Path;

fn num(x: f64) -> String {
    crate::fmt::sig(x, 6)
}

fn margin(m: &Option<Margin>) -> String {
    m.as_ref()
        .map_or("-".into(), |m| format!("{:.2} at {:.2}", m.value, m.omega))
}

fn table(header: &[&str], rows: Vec<Vec<String>>) -> String {
    let t = Table {
        header: header.iter().map(|s| s.to_string()).collect(),
        rows,
    };
    format!("{}\n\n", t.to_markdown())
}

impl FeedbackDoc {
    /// The report section.
    pub fn markdown(&self) -> String {
        let kt = |s: f64| format!("{:.2}", s / self.kt);
        let speed = |s: Option<f64>| {
            s.map_or(format!("none in {}", self.flutter_range), |s| {
                format!("{} kt", kt(s))
            })
        };
        let (title, open) = match self.effort {
            true => ("Flutter-suppression feedback", "the start design"),
            false => ("Feedback loop", "every [[feedback]] gain 0"),
        };
        let mut md = format!(
            "## {title}\n\nLoop {}: `{}` fed back to the blended command of \
             {} (`u = gain * blend * {}`, rad per output unit). Open loop: {open}; \
             closed loop: the optimum. `||K||_F^2 = sum gain^2 |blend|^2`.\n\n",
            self.loop_index,
            self.output,
            self.controls
                .iter()
                .map(|c| format!("`{c}`"))
                .collect::<Vec<_>>()
                .join(", "),
            self.output
        );
        md.push_str(&table(
            &["", "gain", "blend", "||K||_F^2", "flutter speed"],
            [
                ("open loop", &self.open_loop),
                ("closed loop", &self.closed_loop),
            ]
            .iter()
            .map(|(n, s)| {
                vec![
                    n.to_string(),
                    num(s.gain),
                    s.blend
                        .iter()
                        .map(|b| num(*b))
                        .collect::<Vec<_>>()
                        .join(", "),
                    num(s.effort),
                    speed(s.flutter_speed),
                ]
            })
            .collect(),
        ));
        let (o, c) = &self.sweeps;
        md.push_str(&format!(
            "Sweeps {}-{} kt by 0.5 kt (elastic model). Open loop: ![open-loop V-g](open_loop/v_g.svg) \
             ![open-loop velocity root locus](open_loop/root_locus.svg)\n\nClosed loop: \
             ![closed-loop V-g](closed_loop/v_g.svg) ![closed-loop velocity root locus](closed_loop/root_locus.svg)\n\n",
            c.from, c.to
        ));
        for (name, d) in [("Open", o), ("Closed", c)] {
            if !d.points.is_empty() {
                md.push_str(&format!("{name}-loop crossings:\n\n"));
                md.push_str(&d.points_table().to_markdown());
                md.push_str("\n\n");
            }
        }
        if !self.margins.is_empty() {
            md.push_str(
                "### Margins at the loop break point\n\nClosed-loop design, loop opened at the \
                 blended command (`L = -gain e^T G(jw) b`): gain margin in dB and phase margin in \
                 deg, each at its frequency (rad/s). A negative gain margin where the open loop is \
                 unstable is the gain reduction the loop tolerates.\n\n",
            );
            md.push_str(&table(
                &[
                    "speed (kt)",
                    "open-loop unstable poles",
                    "gain margin (dB) at rad/s",
                    "phase margin (deg) at rad/s",
                ],
                self.margins
                    .iter()
                    .map(|m| {
                        vec![
                            kt(m.speed),
                            m.open_loop_unstable.to_string(),
                            margin(&m.gain_margin_db),
                            margin(&m.phase_margin_deg),
                        ]
                    })
                    .collect(),
            ));
        }
        if !self.schedule.is_empty() {
            md.push_str(
                "### Gain schedule\n\nThe same problem at each speed, every sweep constraint \
                 over the band around it, from the start design.\n\n",
            );
            let mut header = vec!["speed (kt)".to_string(), "band".into(), "status".into()];
            header.extend(self.variable_names.iter().map(|n| format!("`{n}`")));
            header.push("||K||_F^2".into());
            let h: Vec<&str> = header.iter().map(String::as_str).collect();
            md.push_str(&table(
                &h,
                self.schedule
                    .iter()
                    .map(|r| {
                        let mut row = vec![
                            kt(r.speed),
                            r.range.clone(),
                            format!("{} ({} it.)", r.status, r.iterations),
                        ];
                        row.extend(r.variables.iter().map(|x| num(*x)));
                        row.push(num(r.effort));
                        row
                    })
                    .collect(),
            ));
            md.push_str("![gain schedule](feedback_schedule.svg)\n\n");
        }
        md
    }

    /// Each schedule variable over its largest |value| in the schedule
    /// (the divisor in the legend), against speed.
    pub fn schedule_chart(&self) -> Result<String, plot::PlotError> {
        let v: Vec<f64> = self.schedule.iter().map(|r| r.speed / self.kt).collect();
        let series: Vec<Series> = self
            .variable_names
            .iter()
            .enumerate()
            .map(|(j, n)| {
                let scale = self
                    .schedule
                    .iter()
                    .map(|r| r.variables[j].abs())
                    .fold(0.0, f64::max);
                let scale = if scale > 0.0 { scale } else { 1.0 };
                Series::new(
                    format!("{n} / {}", num(scale)),
                    v.clone(),
                    self.schedule
                        .iter()
                        .map(|r| r.variables[j] / scale)
                        .collect(),
                )
            })
            .collect();
        let axes = Axes::new(
            "Gain schedule: optimal loop variables by speed",
            "airspeed [kt]",
            "variable / its largest |value|",
        )
        .points();
        plot::line_chart(&axes, &series)
    }

    /// `open_loop/`, `closed_loop/` (flutter charts) and `feedback_schedule.svg`.
    pub fn write_files(&self, dir: &Path) -> Result<(), Error> {
        self.sweeps.0.write_plots(&dir.join("open_loop"))?;
        self.sweeps.1.write_plots(&dir.join("closed_loop"))?;
        if !self.schedule.is_empty() {
            let p = dir.join("feedback_schedule.svg");
            let werr = |e: plot::PlotError| Error::Write {
                path: p.display().to_string(),
                message: e.to_string(),
            };
            let svg = self.schedule_chart().map_err(werr)?;
            plot::write_svg(&p, &svg).map_err(werr)?;
        }
        Ok(())
    }
}
