//! The files of an `[optimize]` section: `optimize_history.csv`,
//! `optimize_convergence.svg` (objective, violation, KKT residual per
//! iteration), `optimize_variables.svg` (scaled variables at the start and
//! the end), the final design as `optimized_aircraft.toml`, its flutter
//! charts in `final_design/`, and the checkpoint.

use super::run::OptimizeDoc;
use crate::report::plot::{self, Axes, Series};
use crate::Error;
use std::fmt::Write;
use std::path::Path;

fn werr(p: &Path, e: impl std::fmt::Display) -> Error {
    Error::Write {
        path: p.display().to_string(),
        message: e.to_string(),
    }
}

impl OptimizeDoc {
    /// The iteration history as CSV.
    pub fn history_csv(&self) -> String {
        let mut s = String::from(
            "iteration,objective,violation,kkt,step,alpha,penalty,elastic,second_order_correction\n",
        );
        for r in &self.history {
            let _ = writeln!(
                s,
                "{},{:e},{:e},{:e},{:e},{},{:e},{},{}",
                r.iteration,
                r.objective,
                r.violation,
                r.kkt,
                r.step,
                r.alpha,
                r.penalty,
                r.elastic,
                r.second_order_correction
            );
        }
        s
    }

    /// Objective, violation and KKT residual per iteration (log scale;
    /// zeros, e.g. the violation of a feasible iterate, are not drawn).
    pub fn convergence_chart(&self) -> Result<String, plot::PlotError> {
        let it: Vec<f64> = self.history.iter().map(|r| r.iteration as f64).collect();
        let col = |f: fn(&crate::optimize::IterationRecord) -> f64| {
            self.history.iter().map(f).collect::<Vec<f64>>()
        };
        let mut series = vec![Series::new(
            "|objective|",
            it.clone(),
            col(|r| r.objective.abs()),
        )];
        if self.history.iter().any(|r| r.violation > 0.0) {
            series.push(Series::new(
                "violation (scaled)",
                it.clone(),
                col(|r| r.violation),
            ));
        }
        if self.history.iter().any(|r| r.kkt > 0.0) {
            series.push(Series::new("KKT residual (scaled)", it, col(|r| r.kkt)));
        }
        let axes = Axes::new(
            format!("Convergence: {} ({})", self.objective.name, self.method),
            "iteration",
            "value",
        )
        .log_y()
        .points();
        plot::line_chart(&axes, &series)
    }

    /// Each variable over its scale (`x / scale`), start and end.
    pub fn variables_chart(&self) -> Result<String, plot::PlotError> {
        let names: Vec<String> = self.variables.iter().map(|v| v.name.clone()).collect();
        let axes = Axes::new("Design variables (x / scale)", "variable", "x / scale");
        plot::bar_chart(
            &axes,
            &names,
            &[
                ("initial".into(), self.scaled.0.clone()),
                ("final".into(), self.scaled.1.clone()),
            ],
        )
    }

    /// Write every file into `dir`.
    pub fn write_files(&self, dir: &Path) -> Result<(), Error> {
        let put = |name: &str, text: &str| {
            let p = dir.join(name);
            std::fs::write(&p, text).map_err(|e| werr(&p, e))
        };
        put("optimize_history.csv", &self.history_csv())?;
        if !self.history.is_empty() {
            let p = dir.join("optimize_convergence.svg");
            put(
                "optimize_convergence.svg",
                &self.convergence_chart().map_err(|e| werr(&p, e))?,
            )?;
        }
        let p = dir.join("optimize_variables.svg");
        put(
            "optimize_variables.svg",
            &self.variables_chart().map_err(|e| werr(&p, e))?,
        )?;
        put(super::FINAL_AIRCRAFT, &self.aircraft_toml)?;
        if let Some(c) = &self.checkpoint {
            put(super::CHECKPOINT, c)?;
        }
        if let Some(f) = &self.final_flutter {
            f.write_plots(&dir.join("final_design"))?;
        }
        if let Some(f) = &self.feedback {
            f.write_files(dir)?;
        }
        if let Some(g) = &self.gust {
            g.write_files(dir)?;
        }
        if let Some(l) = &self.layout {
            l.write_files(dir)?;
        }
        Ok(())
    }
}
