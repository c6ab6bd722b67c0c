//! Flutter-suppression feedback in an `[optimize]` study (issue 14 part 4):
//! the `feedback_effort` objective (minimize `||K||_F^2` of the static
//! output feedback, [`EffortProblem`]) and the `[optimize.suppression]`
//! report: open- and closed-loop flutter speed and sweeps (V-g, velocity
//! root locus), gain and phase margins at the loop break point
//! ([`loop_margins`]) and a gain schedule (the same problem re-solved with
//! every sweep constraint over `V +- band` at each speed of `schedule`).

use super::error::{OptimizeStudyError, Step};
use super::fields::{field, quantity};
use super::spec::{Built, Quantity};
use crate::analysis::{loop_margins, Margin};
use crate::evaluate::{evaluate, Design, Output, Request, SpeedRange};
use crate::optimize::{
    minimize, DesignProblem, EffortProblem, Method, Options, OutputConstraint, SqpOptions,
};
use crate::study::flutter::{flutter_doc, FlutterDoc, SpeedUnit};
use crate::vehicle::file::Section;
use crate::vehicle::Vehicle;
use crate::Error;
use serde::{Deserialize, Serialize};

/// The objective name of the feedback effort (`minimize = "feedback_effort"`).
pub const EFFORT: &str = "feedback_effort";

/// Points of the margin frequency grid (log spaced).
const MARGIN_POINTS: usize = 800;

/// `[optimize.suppression]`: what the report shows of the loop.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeedbackSpec {
    /// Index of the `[[feedback]]` loop (default 0).
    #[serde(rename = "loop", default)]
    pub loop_index: usize,
    /// Open/closed-loop flutter sweeps (default: the first sweep constraint's range).
    pub flutter_range: Option<String>,
    /// Speeds of the gain and phase margins.
    #[serde(default)]
    pub margins: Vec<Quantity>,
    /// `[w_min, w_max]` (rad/s) of the margin grid (default [0.5, 200]).
    pub frequencies: Option<Vec<f64>>,
    /// Speeds of the gain schedule.
    #[serde(default)]
    pub schedule: Vec<Quantity>,
    /// Half width of each schedule point's band (default `2kt`).
    pub band: Option<Quantity>,
}

pub(crate) const FEEDBACK_KEYS: Section = Section {
    keys: crate::vehicle::file::fields_of::<FeedbackSpec>,
    children: &[],
};

/// A checked `[optimize.suppression]` (speeds in file units).
#[derive(Debug, Clone)]
pub struct FeedbackPlan {
    pub loop_index: usize,
    pub flutter_range: SpeedRange,
    pub margins: Vec<f64>,
    pub omegas: Vec<f64>,
    pub schedule: Vec<f64>,
    pub band: f64,
}

fn speeds(file: &str, v: &Vehicle<f64>, name: &str, list: &[Quantity]) -> Result<Vec<f64>, Error> {
    list.iter()
        .enumerate()
        .map(|(k, q)| {
            let p = format!("suppression.{name}[{k}]");
            let s = quantity(v, q).map_err(|m| field(file, p.clone(), m))?;
            crate::vehicle::plausible::check_speed(v, s).map_err(|m| field(file, p, m))?;
            Ok(s)
        })
        .collect()
}

impl FeedbackSpec {
    /// Check against `v` and the problem's constraints.
    pub fn plan(
        &self,
        file: &str,
        v: &Vehicle<f64>,
        constraints: &[OutputConstraint],
    ) -> Result<FeedbackPlan, Error> {
        if self.loop_index >= v.feedback.len() {
            return Err(field(
                file,
                "suppression.loop",
                format!(
                    "loop {} does not exist: the aircraft has {} [[feedback]] loop(s)",
                    self.loop_index,
                    v.feedback.len()
                ),
            ));
        }
        let sweep_range = constraints.iter().find_map(|c| c.range.clone());
        let text = self.flutter_range.clone().or(sweep_range).ok_or_else(|| {
            field(
                file,
                "suppression.flutter_range",
                "missing: give `flutter_range = \"30kt..150kt\"` (no constraint has a range)",
            )
        })?;
        let flutter_range = SpeedRange::parse(&text, v.units)
            .map_err(|e| field(file, "suppression.flutter_range", e.to_string()))?;
        let margins = speeds(file, v, "margins", &self.margins)?;
        let (w0, w1) = match self.frequencies.as_deref() {
            None => (0.5, 200.0),
            Some([a, b]) if a.is_finite() && b.is_finite() && *a > 0.0 && b > a => (*a, *b),
            Some(f) => {
                return Err(field(
                    file,
                    "suppression.frequencies",
                    format!("expected [w_min, w_max] in rad/s with 0 < w_min < w_max, found {f:?}"),
                ))
            }
        };
        let omegas = crate::analysis::response::log_space(w0, w1, MARGIN_POINTS)
            .map_err(|e| field(file, "suppression.frequencies", e.to_string()))?;
        let schedule = speeds(file, v, "schedule", &self.schedule)?;
        let band = match &self.band {
            None => 2.0 * SpeedUnit::Kt.to_file(v.units),
            Some(q) => quantity(v, q).map_err(|m| field(file, "suppression.band", m))?,
        };
        // `quantity` only returns finite numbers
        if band <= 0.0 {
            return Err(field(
                file,
                "suppression.band",
                format!("expected a positive speed, found {band}"),
            ));
        }
        if !schedule.is_empty() {
            if !constraints.iter().any(|c| c.range.is_some()) {
                return Err(field(
                    file,
                    "suppression.schedule",
                    "a gain schedule re-solves the sweep constraints over V +- band: \
                     the section has no constraint with a `range`",
                ));
            }
            if let Some((k, s)) = schedule.iter().enumerate().find(|(_, s)| **s <= band) {
                return Err(field(
                    file,
                    format!("suppression.schedule[{k}]"),
                    format!("speed {s} minus the band {band} is not positive"),
                ));
            }
        }
        Ok(FeedbackPlan {
            loop_index: self.loop_index,
            flutter_range,
            margins,
            omegas,
            schedule,
            band,
        })
    }
}

/// The loop at one design.
#[derive(Debug, Clone, Serialize)]
pub struct LoopState {
    pub gain: f64,
    pub blend: Vec<f64>,
    /// `||K||_F^2` of every loop.
    pub effort: f64,
    /// First destabilizing flutter crossing in the flutter range (file units).
    pub flutter_speed: Option<f64>,
}

/// Margins at one speed, loop broken at the blended command.
#[derive(Debug, Clone, Serialize)]
pub struct MarginRow {
    pub speed: f64,
    pub open_loop_unstable: usize,
    pub gain_margin_db: Option<Margin>,
    pub phase_margin_deg: Option<Margin>,
}

/// One point of the gain schedule.
#[derive(Debug, Clone, Serialize)]
pub struct ScheduleRow {
    pub speed: f64,
    pub range: String,
    pub status: String,
    pub iterations: u64,
    pub kkt_residual: f64,
    /// The design variables at this point's optimum (physical units).
    pub variables: Vec<f64>,
    pub effort: f64,
}

/// Everything `[optimize.suppression]` reports.
#[derive(Debug, Clone, Serialize)]
pub struct FeedbackDoc {
    pub loop_index: usize,
    pub output: String,
    pub controls: Vec<String>,
    pub speed_unit: &'static str,
    pub flutter_range: String,
    pub open_loop: LoopState,
    pub closed_loop: LoopState,
    pub margins: Vec<MarginRow>,
    pub variable_names: Vec<String>,
    pub schedule: Vec<ScheduleRow>,
    /// Sweeps of the start (open loop) and final (closed loop) designs.
    #[serde(skip)]
    pub sweeps: (FlutterDoc, FlutterDoc),
    /// File speed units per knot (the report writes knots).
    #[serde(skip)]
    pub kt: f64,
    /// The section minimizes the feedback effort (flutter suppression);
    /// else the loop serves another objective (gust-load alleviation).
    #[serde(skip)]
    pub effort: bool,
}

fn effort_of(v: &Vehicle<f64>) -> f64 {
    v.feedback
        .iter()
        .map(|f| f.gain * f.gain * f.blend.iter().map(|w| w * w).sum::<f64>())
        .sum()
}

/// The first destabilizing flutter crossing of the elastic model, `None`
/// when there is none in `range`.
fn flutter_speed(
    v: &Vehicle<f64>,
    built: &Built,
    range: &SpeedRange,
) -> Result<Option<f64>, Error> {
    let out: Output = "flutter.speed"
        .parse()
        .map_err(OptimizeStudyError::analysis(Step::FlutterOutput))?;
    let req = Request::new(built.model, vec![out])
        .with_range(&range.text, v)
        .map_err(OptimizeStudyError::analysis(Step::FlutterRange))?;
    let r = evaluate(&Design::new(v.clone()), &req)
        .map_err(OptimizeStudyError::analysis(Step::FlutterSpeed))?;
    // an error of the value itself means: no crossing in the range
    Ok(r.value(0).ok())
}

fn state(
    v: &Vehicle<f64>,
    built: &Built,
    plan: &FeedbackPlan,
) -> Result<(LoopState, FlutterDoc), Error> {
    let f = &v.feedback[plan.loop_index];
    let kt = SpeedUnit::Kt.to_file(v.units);
    let r = &plan.flutter_range;
    let sweep = flutter_doc(
        v,
        (r.from / kt * 10.0).round() / 10.0,
        (r.to / kt * 10.0).round() / 10.0,
        0.5,
        SpeedUnit::Kt,
        &mut |_, _| {},
    )?;
    Ok((
        LoopState {
            gain: f.gain,
            blend: f.blend.clone(),
            effort: effort_of(v),
            flutter_speed: flutter_speed(v, built, r)?,
        },
        sweep,
    ))
}

/// The section's problem with every sweep constraint over `range`.
fn rebanded(
    p: &DesignProblem,
    model: crate::model::ModelKind,
    range: &str,
) -> Result<DesignProblem, Error> {
    let cons: Vec<OutputConstraint> = p
        .output_constraints()
        .iter()
        .map(|c| {
            let mut c = c.clone();
            if c.range.is_some() {
                c.range = Some(range.to_string());
            }
            c
        })
        .collect();
    DesignProblem::new(p.design().clone(), model, p.objective().clone(), cons)
        .and_then(|q| q.with_linear(p.linear_constraints().to_vec()))
        .map_err(OptimizeStudyError::analysis(Step::ScheduleBand {
            range: range.to_string(),
        }))
}

/// The options of the gain-schedule solves: the section's (tolerance,
/// iterations, Hessian) by SQP, no checkpoint.
pub fn schedule_options(built: &Built) -> Options {
    built.options().with_method(Method::Sqp)
}

/// [`schedule_options`] as the older [`SqpOptions`].
pub fn sqp_options(built: &Built) -> SqpOptions {
    SqpOptions::new(schedule_options(built).sqp_settings())
        .with_max_iterations(built.max_iterations)
}

/// The report of a solved section: `start` the file's design, `end` the optimum.
pub fn feedback_doc(
    built: &Built,
    plan: &FeedbackPlan,
    start: &Vehicle<f64>,
    end: &Vehicle<f64>,
) -> Result<FeedbackDoc, Error> {
    // the open loop: the start design with every gain 0
    let mut open = start.clone();
    for l in &mut open.feedback {
        l.gain = 0.0;
    }
    let (open_loop, open_sweep) = state(&open, built, plan)?;
    let (closed_loop, closed_sweep) = state(end, built, plan)?;
    let mut margins = Vec::new();
    for &s in &plan.margins {
        let mut at = end.clone();
        at.flight.speed = s;
        let m = loop_margins(&at, built.model, plan.loop_index, &plan.omegas)
            .map_err(OptimizeStudyError::analysis(Step::LoopMargins { speed: s }))?;
        margins.push(MarginRow {
            speed: s,
            open_loop_unstable: m.open_loop_unstable,
            gain_margin_db: m.gain_margin_db,
            phase_margin_deg: m.phase_margin_deg,
        });
    }
    let p = &built.problem;
    let mut schedule = Vec::new();
    for &s in &plan.schedule {
        let unit = start.units.speed();
        let kt = SpeedUnit::Kt.to_file(start.units);
        let k = |x: f64| crate::fmt::sig(x / kt, 8);
        let range = format!("{}kt..{}kt", k(s - plan.band), k(s + plan.band));
        let q = rebanded(p, built.model, &range)?;
        let z0 = q.z0();
        let opts = schedule_options(built);
        let sol = if built.effort {
            let e = EffortProblem::new(q.clone())
                .map_err(OptimizeStudyError::analysis(Step::Schedule))?;
            minimize(&e, &z0, &opts)
        } else {
            minimize(&q, &z0, &opts)
        }
        .map_err(OptimizeStudyError::optimizer(Step::ScheduleSolve {
            speed: s,
            unit,
        }))?;
        let x = q.to_physical(&sol.x);
        let mut d = q.design().clone();
        d.set_values(&x)
            .map_err(OptimizeStudyError::analysis(Step::Schedule))?;
        schedule.push(ScheduleRow {
            speed: s,
            range,
            status: sol.status.to_string(),
            iterations: sol.iterations,
            kkt_residual: sol.kkt_residual,
            variables: x,
            effort: effort_of(d.vehicle()),
        });
    }
    let f = &start.feedback[plan.loop_index];
    Ok(FeedbackDoc {
        loop_index: plan.loop_index,
        output: f.output.clone(),
        controls: f.control_names.clone(),
        speed_unit: start.units.speed(),
        flutter_range: plan.flutter_range.text.clone(),
        open_loop,
        closed_loop,
        margins,
        variable_names: p
            .design()
            .variables()
            .iter()
            .map(|v| v.name.clone())
            .collect(),
        schedule,
        sweeps: (open_sweep, closed_sweep),
        kt: SpeedUnit::Kt.to_file(start.units),
        effort: built.effort,
    })
}
