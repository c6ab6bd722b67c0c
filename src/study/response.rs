//! The `response` job: step or impulse responses of several models to one
//! control deflection, compared on one chart as in the paper's Figure 4
//! (rigid, fully elastic and SEA `q_cb` for -1 deg L3-R3 on mAEWing1) and
//! Figures 12, 14-17; optional Bode charts of `C (j w I - A)^-1 B + D`.

use super::analyze::UnitsDoc;
use super::table::Table;
use crate::analysis::response::{
    self as resp, dc_gain, frequency_response, log_space, magnitude_db, phase_deg,
};
use crate::model::{assemble, ModelKind, StateSpace};
use crate::report::plot::{self, Axes, Series};
use crate::vehicle::Vehicle;
use crate::Error;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

pub(crate) use super::response_section::RESPONSE_KEYS;
pub use super::response_section::{ResponseSection, ResponseSectionDoc};

/// At most this many stored samples per series (the simulation runs at `dt`).
pub const MAX_POINTS: usize = 2000;

mod doc;
pub use doc::skipped_notes;

/// Step or impulse.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ResponseKind {
    Step,
    Impulse,
}

impl ResponseKind {
    pub fn parse(s: &str) -> Result<Self, Error> {
        match s.to_ascii_lowercase().as_str() {
            "step" => Ok(ResponseKind::Step),
            "impulse" => Ok(ResponseKind::Impulse),
            _ => Err(crate::study::invalid(format!(
                "--kind: expected step or impulse, found `{s}`"
            ))),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            ResponseKind::Step => "step",
            ResponseKind::Impulse => "impulse",
        }
    }
}

/// An input history read from CSV: columns `t`, then input names.
#[derive(Debug, Clone)]
pub struct InputHistory {
    pub file: String,
    pub columns: Vec<String>,
    /// `(t, values per column)`, in increasing `t`.
    pub rows: Vec<(f64, Vec<f64>)>,
}

impl InputHistory {
    /// Parse CSV text (header `t,<input>,...`; values in input units, rad).
    pub fn parse(file: &str, text: &str) -> Result<Self, Error> {
        let bad = |line: usize, m: String| crate::study::invalid(format!("{file}:{line}: {m}"));
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let Some((hl, header)) = lines.next() else {
            return Err(crate::study::invalid(format!("{file}: empty input CSV")));
        };
        let cols: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
        if cols.first().map(String::as_str) != Some("t") || cols.len() < 2 {
            return Err(bad(
                hl + 1,
                "header must be `t,<input name>,...`, e.g. `t,delta_3`".into(),
            ));
        }
        let mut rows: Vec<(f64, Vec<f64>)> = Vec::new();
        for (i, l) in lines {
            let vals = l
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| bad(i + 1, format!("expected numbers: {e}")))?;
            if vals.len() != cols.len() || vals.iter().any(|v| !v.is_finite()) {
                return Err(bad(i + 1, format!("expected {} finite values", cols.len())));
            }
            if rows.last().is_some_and(|(t, _)| vals[0] <= *t) {
                return Err(bad(i + 1, "times must increase".into()));
            }
            rows.push((vals[0], vals[1..].to_vec()));
        }
        if rows.is_empty() {
            return Err(crate::study::invalid(format!("{file}: no data rows")));
        }
        Ok(InputHistory {
            file: file.to_string(),
            columns: cols[1..].to_vec(),
            rows,
        })
    }

    /// Last time in the file.
    pub fn t_last(&self) -> f64 {
        self.rows.last().map_or(0.0, |r| r.0)
    }

    /// The input columns' indices in `m`'s inputs (unknown names are an
    /// error naming the file).
    fn indices(&self, m: &StateSpace<f64>) -> Result<Vec<usize>, Error> {
        self.columns
            .iter()
            .map(|c| {
                crate::analysis::residues::input_index(m, c)
                    .map_err(|e| Error::from(e).context(crate::fmt::printable(&self.file, 200)))
            })
            .collect()
    }
}

/// Zero-order hold of the CSV rows on the grid `s dt` (before the first
/// row: zero); inputs not in the file are zero. Advances with the
/// simulation: no per-sample storage.
struct HistoryCursor<'a> {
    h: &'a InputHistory,
    idx: Vec<usize>,
    r: usize,
    dt: f64,
}

impl HistoryCursor<'_> {
    fn fill(&mut self, s: usize, u: &mut [f64]) {
        let t = s as f64 * self.dt + 1e-12;
        while self.r < self.h.rows.len() && self.h.rows[self.r].0 <= t {
            self.r += 1;
        }
        if self.r > 0 {
            for (c, &j) in self.idx.iter().enumerate() {
                u[j] = self.h.rows[self.r - 1].1[c];
            }
        }
    }
}

/// What to simulate.
#[derive(Debug, Clone)]
pub struct ResponseSpec {
    /// Control input (ignored with `history`).
    pub input: String,
    pub outputs: Vec<String>,
    pub models: Vec<ModelKind>,
    /// Deflection in `deflection_unit` (`deg` or `rad`).
    pub deflection: f64,
    pub deflection_unit: &'static str,
    pub t_end: f64,
    pub dt: f64,
    pub kind: ResponseKind,
    pub history: Option<InputHistory>,
    /// Speed override, file units.
    pub speed: Option<f64>,
    /// Where `t_end` and `dt` came from, for messages: e.g. `--t-end`,
    /// `the last time of h.csv`, `t_end`.
    pub t_end_from: String,
    pub dt_from: String,
    /// The model list was `all` (or the default): a model that cannot be
    /// built or lacks an output is skipped with a note instead of failing.
    pub lenient: bool,
}

impl ResponseSpec {
    fn amplitude_rad(&self) -> f64 {
        if self.deflection_unit == "deg" {
            self.deflection.to_radians()
        } else {
            self.deflection
        }
    }
}

/// Summary of one output of one model (values in `unit`).
#[derive(Debug, Clone, Serialize)]
pub struct OutputSummary {
    pub output: String,
    pub unit: String,
    /// Value of largest magnitude, and when.
    pub peak: f64,
    pub t_peak: f64,
    /// Value at `t_end`.
    pub final_value: f64,
    /// `DC gain x deflection` for a step (where `A` is nonsingular).
    pub steady_state: Option<f64>,
}

/// One model's responses.
#[derive(Debug, Clone, Serialize)]
pub struct ModelResponseDoc {
    pub kind: ModelKind,
    pub speed: f64,
    pub density: f64,
    /// Stored sample times (downsampled to at most [`MAX_POINTS`]).
    pub t: Vec<f64>,
    /// Output histories in state units (see `output_units`).
    pub outputs: BTreeMap<String, Vec<f64>>,
    pub summary: Vec<OutputSummary>,
    /// Every pole in the open left half-plane (else the steady state is
    /// never reached).
    pub stable: bool,
    #[serde(skip)]
    model: StateSpace<f64>,
}

/// The `flexdyn response --json` document.
#[derive(Debug, Clone, Serialize)]
pub struct ResponseDoc {
    pub aircraft: String,
    pub units: UnitsDoc,
    pub input: String,
    pub deflection: f64,
    pub deflection_unit: String,
    pub kind: ResponseKind,
    pub t_end: f64,
    pub dt: f64,
    /// Unit of each output history (state units: rad, rad/s, file speed unit).
    pub output_units: BTreeMap<String, String>,
    pub models: Vec<ModelResponseDoc>,
    /// Models of an `all` list left out, with the reason.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub skipped: Vec<Skipped>,
}

/// Unit of an output in state units.
pub fn output_unit(name: &str, v: &Vehicle<f64>) -> String {
    if v.controls.iter().any(|c| c.name == name) {
        // a fed-back control's command (closed loop)
        return "rad".into();
    }
    if let Some(l) = v.loads.iter().find(|l| l.name == name) {
        return l.unit.clone();
    }
    crate::model::signal_unit(name, v.units.speed(), v.units.length()).unwrap_or_else(|| "-".into())
}

/// Factor and unit for display: angles in deg when the deflection is in deg.
fn display(unit: &str, deg: bool) -> (f64, String) {
    match (unit, deg) {
        ("rad", true) => (180.0 / std::f64::consts::PI, "deg".into()),
        ("rad/s", true) => (180.0 / std::f64::consts::PI, "deg/s".into()),
        _ => (1.0, unit.to_string()),
    }
}

fn stride_indices(n: usize) -> Vec<usize> {
    if n <= MAX_POINTS {
        return (0..n).collect();
    }
    let stride = (n - 1).div_ceil(MAX_POINTS - 2);
    let mut idx: Vec<usize> = (0..n).step_by(stride).collect();
    if idx.last() != Some(&(n - 1)) {
        idx.push(n - 1);
    }
    idx
}

/// A model left out of a document, and why.
#[derive(Debug, Clone, Serialize)]
pub struct Skipped {
    pub kind: ModelKind,
    pub reason: String,
}

/// Built models with their output indices, and the models left out.
pub(crate) type BuiltModels = (Vec<(StateSpace<f64>, Vec<usize>)>, Vec<Skipped>);

/// Each model of `kinds` built from `veh`, with the indices of `outputs`
/// in it. With `lenient` (an `all` list of several models) a model that
/// cannot be built or lacks an output is skipped with its reason; no model
/// left is an error listing the reasons.
pub(crate) fn models_with_outputs(
    veh: &Vehicle<f64>,
    kinds: &[ModelKind],
    outputs: &[String],
    lenient: bool,
) -> Result<BuiltModels, Error> {
    let mut models = Vec::with_capacity(kinds.len());
    let mut skipped = Vec::new();
    for &kind in kinds {
        let built = assemble(veh, kind).map_err(Error::from).and_then(|m| {
            let ks = outputs
                .iter()
                .map(|o| crate::analysis::residues::output_index(&m, o))
                .collect::<Result<Vec<_>, _>>()?;
            Ok((m, ks))
        });
        match built {
            Ok(x) => models.push(x),
            Err(e) if lenient && kinds.len() > 1 => skipped.push(Skipped {
                kind,
                reason: e.to_string(),
            }),
            Err(e) => return Err(e),
        }
    }
    if models.is_empty() {
        let why: Vec<String> = skipped
            .iter()
            .map(|s| format!("{}: {}", s.kind.name(), s.reason))
            .collect();
        return Err(crate::study::invalid(format!(
            "no model can give these outputs ({})",
            why.join("; ")
        )));
    }
    Ok((models, skipped))
}

/// Simulate every model of `spec`. The sample count is checked before
/// anything runs (error naming `spec.t_end_from` / `spec.dt_from` and the
/// limit); the simulation streams (memory independent of the length).
pub fn response_doc(v: &Vehicle<f64>, spec: &ResponseSpec) -> Result<ResponseDoc, Error> {
    if spec.outputs.is_empty() {
        return Err(crate::study::invalid(
            "outputs: give at least one output, e.g. q_cb",
        ));
    }
    if spec.models.is_empty() {
        return Err(crate::study::invalid("models: give at least one model"));
    }
    let n = resp::sample_count(spec.t_end, spec.dt).map_err(|e| match e {
        resp::ResponseError::TooManySamples { samples, limit, .. } => {
            crate::study::invalid(format!(
                "{} = {} s with {} = {} s gives {} samples; the limit is {} per simulation: \
             increase {} or shorten {}",
                spec.t_end_from,
                crate::fmt::sig(spec.t_end, 4),
                spec.dt_from,
                crate::fmt::sig(spec.dt, 4),
                crate::fmt::sig(samples, 3),
                crate::fmt::grouped(limit),
                spec.dt_from,
                spec.t_end_from
            ))
        }
        resp::ResponseError::Step { dt } => crate::study::invalid(format!(
            "{}: time step must be positive and finite, got {}",
            spec.dt_from,
            crate::fmt::sig(dt, 4)
        )),
        resp::ResponseError::End { t_end } => crate::study::invalid(format!(
            "{}: end time must be non-negative and finite, got {}",
            spec.t_end_from,
            crate::fmt::sig(t_end, 4)
        )),
        other => other.into(),
    })?;
    let veh = match spec.speed {
        Some(s) => {
            crate::vehicle::plausible::check_speed(v, s)
                .map_err(|m| crate::study::invalid(format!("speed: {m}")))?;
            v.at_speed(s)
        }
        None => v.clone(),
    };
    // a control deflection beyond +-90 deg is not a deflection (the linear
    // model is meant for a few degrees), nor a gust faster than the flight
    // speed a gust; it also keeps responses finite
    let max_rad = std::f64::consts::FRAC_PI_2;
    let max_gust = veh.flight.speed.abs();
    let a = spec.amplitude_rad().abs();
    let gust = spec.input == crate::model::gust::GUST_INPUT && spec.history.is_none();
    if gust && (a.is_nan() || a > max_gust) {
        return Err(crate::study::invalid(format!(
            "gust {} {}: expected a finite gust velocity within +-{} {} (the flight speed)",
            crate::fmt::sig(spec.deflection, 4),
            spec.deflection_unit,
            crate::fmt::sig(max_gust, 4),
            v.units.speed()
        )));
    }
    if !gust && (a.is_nan() || a > max_rad) {
        return Err(crate::study::invalid(format!(
            "deflection {} {}: expected a finite deflection within +-90 deg (+-1.571 rad)",
            crate::fmt::sig(spec.deflection, 4),
            spec.deflection_unit
        )));
    }
    if let Some(h) = &spec.history {
        let bound = |k: usize| match h.columns[k] == crate::model::gust::GUST_INPUT {
            true => max_gust,
            false => max_rad,
        };
        if let Some((t, _)) = h
            .rows
            .iter()
            .find(|(_, u)| u.iter().enumerate().any(|(k, x)| x.abs() > bound(k)))
        {
            return Err(crate::study::invalid(format!(
                "{}: the input at t = {} s exceeds +-90 deg (+-1.571 rad; deflections are in rad) \
                 or, for {}, the flight speed {} {}",
                h.file,
                crate::fmt::sig(*t, 6),
                crate::model::gust::GUST_INPUT,
                crate::fmt::sig(max_gust, 4),
                v.units.speed()
            )));
        }
    }
    let veh = crate::model::accelerometer::with_requested(&veh, &spec.outputs)?.unwrap_or(veh);
    let deg = spec.deflection_unit == "deg" && spec.history.is_none();
    let amp = spec.amplitude_rad();
    let (built, skipped) = models_with_outputs(&veh, &spec.models, &spec.outputs, spec.lenient)?;
    let mut models = Vec::with_capacity(built.len());
    for (m, ks) in &built {
        let doc = simulate_model(m, ks, spec, n, amp, deg, v)
            .map_err(|e| e.context(format!("{} model", m.kind.name())))?;
        models.push(doc);
    }
    let (input, deflection, unit) = match &spec.history {
        Some(h) => (
            h.columns.join(","),
            1.0,
            match h
                .columns
                .iter()
                .any(|c| c == crate::model::gust::GUST_INPUT)
            {
                true => format!(
                    "csv (rad; {} in {})",
                    crate::model::gust::GUST_INPUT,
                    v.units.speed()
                ),
                false => "csv (rad)".to_string(),
            },
        ),
        None => (
            spec.input.clone(),
            spec.deflection,
            spec.deflection_unit.to_string(),
        ),
    };
    Ok(ResponseDoc {
        aircraft: v.name.clone(),
        units: UnitsDoc::of(v),
        input,
        deflection,
        deflection_unit: unit,
        kind: spec.kind,
        t_end: spec.t_end,
        dt: spec.dt,
        output_units: spec
            .outputs
            .iter()
            .map(|o| (o.clone(), output_unit(o, v)))
            .collect(),
        models,
        skipped,
    })
}

/// One model's streamed simulation: stored samples (at most
/// [`MAX_POINTS`]), peak, final value and steady state per output.
fn simulate_model(
    m: &StateSpace<f64>,
    ks: &[usize],
    spec: &ResponseSpec,
    n: usize,
    amp: f64,
    deg: bool,
    v: &Vehicle<f64>,
) -> Result<ModelResponseDoc, Error> {
    let idx = stride_indices(n);
    let mut stored: Vec<Vec<f64>> = vec![Vec::with_capacity(idx.len()); ks.len()];
    let mut peak = vec![(0usize, 0.0f64); ks.len()];
    let mut last = vec![0.0f64; ks.len()];
    let mut next = 0usize;
    let mut visit = |s: usize, y: &[f64]| -> Result<(), Error> {
        let keep = idx.get(next) == Some(&s);
        for (c, &k) in ks.iter().enumerate() {
            let x = y[k];
            if x.abs() > peak[c].1.abs() {
                peak[c] = (s, x);
            }
            last[c] = x;
            if keep {
                stored[c].push(x);
            }
        }
        if keep {
            next += 1;
        }
        Ok(())
    };
    match (&spec.history, spec.kind) {
        (Some(h), _) => {
            let mut cur = HistoryCursor {
                h,
                idx: h.indices(m)?,
                r: 0,
                dt: spec.dt,
            };
            resp::simulate_each(m, None, n, spec.dt, |s, u| cur.fill(s, u), &mut visit)?
        }
        (None, kind) => {
            let j = crate::analysis::residues::input_index(m, &spec.input)?;
            match kind {
                ResponseKind::Step => {
                    resp::simulate_each(m, None, n, spec.dt, |_, u| u[j] = amp, &mut visit)?
                }
                ResponseKind::Impulse => {
                    let x0 = m.b.column(j) * amp;
                    resp::simulate_each(m, Some(x0), n, spec.dt, |_, _| {}, &mut visit)?
                }
            }
        }
    }
    let mut outputs = BTreeMap::new();
    let mut summary = Vec::new();
    for (c, name) in spec.outputs.iter().enumerate() {
        let (f, unit) = display(&output_unit(name, v), deg);
        let steady = if spec.history.is_none() && spec.kind == ResponseKind::Step {
            dc_gain(m, name, &spec.input)?.map(|g| g * amp * f)
        } else {
            None
        };
        summary.push(OutputSummary {
            output: name.clone(),
            unit,
            peak: peak[c].1 * f,
            t_peak: peak[c].0 as f64 * spec.dt,
            final_value: last[c] * f,
            steady_state: steady,
        });
        outputs.insert(name.clone(), std::mem::take(&mut stored[c]));
    }
    Ok(ModelResponseDoc {
        kind: m.kind,
        speed: m.speed,
        density: m.density,
        t: idx.iter().map(|&i| i as f64 * spec.dt).collect(),
        outputs,
        summary,
        stable: crate::linalg::eigen(&m.a)?
            .values
            .iter()
            .all(|l| l.re < 0.0),
        model: m.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downsampling_keeps_ends_and_limit() {
        for n in [1, 5, 2000, 2001, 5001, 123_457] {
            let idx = stride_indices(n);
            assert!(idx.len() <= MAX_POINTS, "{n}: {}", idx.len());
            assert_eq!(idx[0], 0);
            assert_eq!(*idx.last().unwrap(), n - 1);
        }
    }

    #[test]
    fn csv_history_parses_and_rejects() {
        let h = InputHistory::parse("x.csv", "t,delta_3\n0,0\n1,-0.01\n").unwrap();
        assert_eq!(h.columns, vec!["delta_3"]);
        assert_eq!(h.t_last(), 1.0);
        assert!(InputHistory::parse("x.csv", "time,d\n0,0\n").is_err());
        assert!(InputHistory::parse("x.csv", "t,d\n1,0\n0,1\n").is_err());
        assert!(InputHistory::parse("x.csv", "t,d\n0,abc\n").is_err());
    }
}
