//! The Markdown of an `[optimize]` section: derivative check, status,
//! variables, constraints with multipliers, outputs before and after, fit
//! statistics, the final design's flutter table and the charts.

use super::run::{agrees, FitDoc, OptimizeDoc, VariableDoc, FD_ABSOLUTE, FD_AGREEMENT};
use crate::study::table::Table;

fn num(x: f64) -> String {
    crate::fmt::sig(x, 6)
}

fn bound(b: Option<f64>) -> String {
    b.map_or("-".into(), num)
}

fn table(header: &[&str], rows: Vec<Vec<String>>) -> String {
    let t = Table {
        header: header.iter().map(|s| s.to_string()).collect(),
        rows,
    };
    format!("{}\n\n", t.to_markdown())
}

impl OptimizeDoc {
    pub(super) fn markdown(&self) -> String {
        let mut md = format!(
            "## Optimization\n\nMethod: {} on the {} model; {} design variables. \
             Values in the aircraft file's units (speeds in {}).\n\n",
            self.method,
            self.model,
            self.variables.len(),
            self.speed_unit
        );
        let c = &self.derivative_check;
        let bad = c.functions.iter().filter(|f| !agrees(f)).count();
        md.push_str(&format!(
            "Derivative check at the start point (exact derivatives of the evaluation path \
             against central differences, scaled problem): {}.\n\n",
            if bad == 0 {
                format!(
                    "all {} functions agree (relative {FD_AGREEMENT:.0e} or absolute \
                     {FD_ABSOLUTE:.0e})",
                    c.functions.len()
                )
            } else {
                format!(
                    "{bad} of {} functions DISAGREE: see the table",
                    c.functions.len()
                )
            }
        ));
        md.push_str(&table(
            &[
                "Function",
                "Largest relative difference",
                "Absolute",
                "Worst variable",
            ],
            c.functions
                .iter()
                .map(|f| {
                    vec![
                        format!("`{}`", f.name),
                        format!("{:.1e}", f.max_relative_error),
                        format!("{:.1e}", f.max_absolute_error),
                        format!("`{}`", f.worst_variable),
                    ]
                })
                .collect(),
        ));
        md.push_str(&format!(
            "Status: **{}**{} after {} iterations; scaled KKT residual {:.2e}, largest scaled \
             violation {:.1e}; {} value and {} derivative evaluations.\n\n",
            self.status,
            if self.message.is_empty() {
                String::new()
            } else {
                format!(" ({})", self.message)
            },
            self.iterations,
            self.kkt_residual,
            self.max_violation,
            self.evaluations.values,
            self.evaluations.derivatives
        ));
        md.push_str(&format!(
            "Objective `{}`: {} -> {}.\n\n",
            self.objective.name,
            num(self.objective.initial),
            num(self.objective.final_value)
        ));
        md.push_str("### Design variables\n\n");
        md.push_str(&table(
            &["Variable", "Initial", "Final", "Change", "Lower", "Upper"],
            self.variables
                .iter()
                .map(|v| {
                    vec![
                        format!("`{}`", v.name),
                        num(v.initial),
                        num(v.value),
                        if v.initial != 0.0 {
                            format!("{:+.2} %", 100.0 * (v.value - v.initial) / v.initial.abs())
                        } else {
                            num(v.value - v.initial)
                        },
                        bound(v.lower),
                        bound(v.upper),
                    ]
                })
                .collect(),
        ));
        if !self.constraints.is_empty() {
            md.push_str("### Constraints at the optimum\n\n");
            md.push_str(&table(
                &[
                    "Constraint",
                    "Value",
                    "Lower",
                    "Upper",
                    "Multiplier",
                    "Active",
                ],
                self.constraints
                    .iter()
                    .map(|c| {
                        vec![
                            format!("`{}`", c.output),
                            num(c.value),
                            bound(c.lower),
                            bound(c.upper),
                            format!("{:.3e}", c.multiplier),
                            if c.active { "yes" } else { "no" }.into(),
                        ]
                    })
                    .collect(),
            ));
        }
        if !self.outputs.is_empty() && self.fit.is_none() {
            md.push_str("### Outputs, initial and final design\n\n");
            md.push_str(&table(
                &["Output", "Initial", "Final"],
                self.outputs
                    .iter()
                    .map(|o| vec![format!("`{}`", o.name), num(o.initial), num(o.final_value)])
                    .collect(),
            ));
        }
        if let Some(f) = &self.fit {
            md.push_str(&fit_markdown(f, &self.variables));
        }
        if let Some(fl) = &self.final_flutter {
            md.push_str(&format!(
                "### Flutter of the final design\n\nSweep {}-{} kt by 0.5 kt of the final design \
                 (`{}`).\n\n",
                fl.from,
                fl.to,
                super::FINAL_AIRCRAFT
            ));
            md.push_str(&fl.points_table().to_markdown());
            md.push_str("\n\n![V-g of the final design](final_design/v_g.svg)\n\n");
        }
        if let Some(f) = &self.feedback {
            md.push_str(&f.markdown());
        }
        if let Some(g) = &self.gust {
            md.push_str(&g.markdown());
        }
        if let Some(l) = &self.layout {
            md.push_str(&l.markdown(self.length_unit));
        }
        md.push_str(&format!(
            "History: `optimize_history.csv`. ![convergence](optimize_convergence.svg)\n\n\
             ![design variables](optimize_variables.svg)\n\nFinal design: `{}`.\n\n",
            super::FINAL_AIRCRAFT
        ));
        md
    }
}

fn fit_markdown(f: &FitDoc, vars: &[VariableDoc]) -> String {
    let mut md =
        String::from("### Residuals\n\n`(output - target) / sigma` at the fitted design.\n\n");
    md.push_str(&table(
        &[
            "Output", "Target", "Sigma", "Initial", "Fitted", "Residual", "Source",
        ],
        f.residuals
            .iter()
            .map(|r| {
                vec![
                    format!("`{}`", r.output),
                    num(r.target),
                    num(r.sigma),
                    num(r.initial),
                    num(r.final_value),
                    format!("{:+.3}", r.residual),
                    r.source.clone().unwrap_or_default(),
                ]
            })
            .collect(),
    ));
    let s = &f.statistics;
    md.push_str(&format!(
        "Sum of squares {:.4}, {} degrees of freedom, `sigma^2 = r^T r / (m - n)` = {}.\n\n",
        s.sum_of_squares,
        s.degrees_of_freedom,
        s.sigma2.map_or("-".into(), num)
    ));
    match (&s.standard_errors, &s.correlation) {
        (Some(se), Some(corr)) => {
            md.push_str(
                "Fitted values with their linearized standard errors \
                 (`sigma^2 (J^T J)^-1`) and correlations:\n\n",
            );
            let mut header = vec!["Parameter", "Fitted", "Standard error"];
            let names: Vec<String> = (0..vars.len()).map(|j| format!("corr {j}")).collect();
            header.extend(names.iter().map(String::as_str));
            md.push_str(&table(
                &header,
                vars.iter()
                    .enumerate()
                    .map(|(j, v)| {
                        let mut row = vec![format!("{j}: `{}`", v.name), num(v.value), num(se[j])];
                        row.extend(corr[j].iter().map(|c| format!("{c:+.3}")));
                        row
                    })
                    .collect(),
            ));
        }
        _ => md.push_str(&format!("No standard errors: {}.\n\n", s.note)),
    }
    md
}
