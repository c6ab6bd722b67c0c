//! Flap placement (issue 14 part 2): the linear constraints that keep a
//! flap layout physical when its edges `geometry.flaps[k].y_in / .y_out`
//! are design variables: flaps ordered along the span and apart by a gap,
//! inside the span, and at least a minimum size. [`placement_problem`]
//! turns them into linear constraints of a
//! [`DesignProblem`]
//! ([`DesignProblem::with_linear`]) whose objective and constraints are
//! residues of the paper's Eq. 46 (`residue(q_cb,delta_3,short_period)`).

use super::design_problem::{DesignObjective, DesignProblem, LinearConstraint, OutputConstraint};
use crate::analysis::AnalysisError;
use crate::evaluate::Design;
use crate::model::ModelKind;
use crate::vehicle::Vehicle;

/// The rules of a flap layout (file length unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlapLayoutRules {
    /// Smallest spanwise gap between neighbouring flaps (0: they may touch).
    pub gap: f64,
    /// Smallest spanwise size `y_out - y_in` of a flap.
    pub min_size: f64,
    /// Largest spanwise size of a flap (`None`: unlimited), e.g. an
    /// actuator's limit; with it the placement chooses a position.
    pub max_size: Option<f64>,
    /// Innermost allowed `y_in` (default 0, the centerline).
    pub inboard_limit: f64,
    /// Outermost allowed `y_out` (`None`: the semi-span).
    pub outboard_limit: Option<f64>,
}

impl Default for FlapLayoutRules {
    fn default() -> Self {
        FlapLayoutRules {
            gap: 0.0,
            min_size: 0.0,
            max_size: None,
            inboard_limit: 0.0,
            outboard_limit: None,
        }
    }
}

/// One layout rule as a linear constraint over registry parameters
/// (flap edges, moving or not): `lower <= sum coef * param <= upper`.
#[derive(Debug, Clone, PartialEq)]
pub struct LayoutConstraint {
    /// `size geometry.flaps[3]`, `gap geometry.flaps[2]..[3]`, `root`, `tip`.
    pub name: String,
    pub terms: Vec<(String, f64)>,
    pub lower: f64,
    pub upper: f64,
}

impl LayoutConstraint {
    fn new(name: impl Into<String>, terms: Vec<(String, f64)>, lower: f64, upper: f64) -> Self {
        LayoutConstraint {
            name: name.into(),
            terms,
            lower,
            upper,
        }
    }
    /// `sum coef * param` at a vehicle.
    pub fn value(&self, v: &Vehicle<f64>) -> Result<f64, AnalysisError> {
        let mut s = 0.0;
        for (name, a) in &self.terms {
            let x = v.param(name).ok_or_else(|| AnalysisError::UnknownName {
                what: "parameter",
                name: name.clone(),
                expected: format!("a registry parameter (layout rule `{}`)", self.name),
            })?;
            s += a * x;
        }
        Ok(s)
    }
}

fn edge(k: usize, e: &str) -> String {
    format!("geometry.flaps[{k}].{e}")
}

/// The layout constraints of every flap of `v`'s geometry, flaps taken in
/// their current spanwise order (by `y_in`; the constraints keep that
/// order):
/// - `size[k]`: `min_size <= y_out_k - y_in_k (<= max_size)`;
/// - `gap[a,b]`: `y_in_b - y_out_a >= gap` for neighbours `a` inboard of `b`;
/// - `root`: `y_in >= inboard_limit` for the innermost flap;
/// - `tip`: `y_out <= outboard_limit` (semi-span) for the outermost flap.
///
/// Edges that are not design variables enter as constants
/// ([`placement_problem`] folds them into the bounds).
pub fn flap_layout_constraints(
    v: &Vehicle<f64>,
    rules: &FlapLayoutRules,
) -> Result<Vec<LayoutConstraint>, AnalysisError> {
    layout_constraints(v, rules, &|_| true)
}

/// [`flap_layout_constraints`] for the flaps `moving` selects: their
/// sizes, the gaps next to them, root and tip when they are the end flaps
/// (the other flaps keep the file layout, which need not follow the rules).
fn layout_constraints(
    v: &Vehicle<f64>,
    rules: &FlapLayoutRules,
    moving: &dyn Fn(usize) -> bool,
) -> Result<Vec<LayoutConstraint>, AnalysisError> {
    let bad = |m: String| Err(AnalysisError::InvalidArgument(m));
    let Some(g) = &v.geometry else {
        return bad("flap placement needs a [geometry] section with [[geometry.flaps]]".into());
    };
    if g.flaps.is_empty() {
        return bad("flap placement: the geometry has no [[geometry.flaps]]".into());
    }
    let semi = g.semi_span().copied().unwrap_or(0.0);
    let tip = rules.outboard_limit.unwrap_or(semi);
    for (name, x) in [
        ("gap", rules.gap),
        ("min_size", rules.min_size),
        ("inboard_limit", rules.inboard_limit),
    ] {
        if !(x.is_finite() && x >= 0.0) {
            return bad(format!(
                "flap layout rule `{name}`: expected a finite number >= 0, found {x}"
            ));
        }
    }
    if let Some(m) = rules.max_size {
        if !(m.is_finite() && m > rules.min_size) {
            return bad(format!(
                "flap layout rule `max_size`: expected a finite number above min_size = {}, found {m}",
                rules.min_size
            ));
        }
    }
    if !(tip.is_finite() && tip > rules.inboard_limit && tip <= semi) {
        return bad(format!(
            "flap layout rule `outboard_limit`: expected a station in ({}, {semi}] (the semi-span), found {tip}",
            rules.inboard_limit
        ));
    }
    let mut order: Vec<usize> = (0..g.flaps.len()).collect();
    order.sort_by(|&a, &b| g.flaps[a].y_in.total_cmp(&g.flaps[b].y_in));
    let mut out = Vec::new();
    for &k in order.iter().filter(|&&k| moving(k)) {
        out.push(LayoutConstraint::new(
            format!("size geometry.flaps[{k}]"),
            vec![(edge(k, "y_out"), 1.0), (edge(k, "y_in"), -1.0)],
            rules.min_size,
            rules.max_size.unwrap_or(f64::INFINITY),
        ));
    }
    for w in order.windows(2).filter(|w| moving(w[0]) || moving(w[1])) {
        let (a, b) = (w[0], w[1]);
        out.push(LayoutConstraint::new(
            format!("gap geometry.flaps[{a}]..[{b}]"),
            vec![(edge(b, "y_in"), 1.0), (edge(a, "y_out"), -1.0)],
            rules.gap,
            f64::INFINITY,
        ));
    }
    if let Some(&first) = order.first().filter(|&&k| moving(k)) {
        out.push(LayoutConstraint::new(
            "root",
            vec![(edge(first, "y_in"), 1.0)],
            rules.inboard_limit,
            f64::INFINITY,
        ));
    }
    if let Some(&last) = order.last().filter(|&&k| moving(k)) {
        out.push(LayoutConstraint::new(
            "tip",
            vec![(edge(last, "y_out"), 1.0)],
            f64::NEG_INFINITY,
            tip,
        ));
    }
    Ok(out)
}

/// A flap-placement problem: the spanwise edges of some flaps move.
#[derive(Debug, Clone)]
pub struct PlacementSpec {
    /// Indices into `geometry.flaps` whose `y_in` and `y_out` are the
    /// design variables (in this order), bounded by the rules' span limits.
    pub flaps: Vec<usize>,
    pub model: ModelKind,
    pub objective: DesignObjective,
    /// Output constraints (e.g. a residue bound for modal isolation).
    pub constraints: Vec<OutputConstraint>,
    pub rules: FlapLayoutRules,
}

/// The placement problem over the evaluation path: a [`DesignProblem`]
/// with the flap edges as variables and the layout constraints of
/// [`flap_layout_constraints`] appended for the moving flaps (their sizes,
/// the gaps next to them, root or tip when they are the end flaps).
pub fn placement_problem(
    v: Vehicle<f64>,
    spec: &PlacementSpec,
) -> Result<DesignProblem, AnalysisError> {
    // the rules bind the moving flaps only
    let layout = layout_constraints(&v, &spec.rules, &|k| spec.flaps.contains(&k))?;
    let semi = v
        .geometry
        .as_ref()
        .and_then(|g| g.semi_span().copied())
        .unwrap_or(0.0);
    let tip = spec.rules.outboard_limit.unwrap_or(semi);
    let mut d = Design::new(v);
    for &k in &spec.flaps {
        for e in ["y_in", "y_out"] {
            d.add(&edge(k, e), spec.rules.inboard_limit, tip, None)?;
        }
    }
    let names = d.names();
    // fixed edges (flaps that do not move) are constants: to the bounds
    let mut linear = Vec::with_capacity(layout.len());
    for c in &layout {
        let (mut terms, mut fixed) = (Vec::new(), 0.0);
        for (name, a) in &c.terms {
            if names.contains(name) {
                terms.push((name.clone(), *a));
            } else {
                let lc = LayoutConstraint::new(c.name.clone(), vec![(name.clone(), *a)], 0.0, 0.0);
                fixed += lc.value(d.vehicle())?;
            }
        }
        if !terms.is_empty() {
            linear.push(LinearConstraint {
                terms,
                lower: c.lower - fixed,
                upper: c.upper - fixed,
            });
        }
    }
    DesignProblem::new(
        d,
        spec.model,
        spec.objective.clone(),
        spec.constraints.clone(),
    )?
    .with_linear(linear)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geri_layout_constraints_hold_at_the_file_layout() {
        let v = crate::load(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/geri.toml")).unwrap();
        let rules = FlapLayoutRules {
            min_size: 0.2,
            ..Default::default()
        };
        let cons = flap_layout_constraints(&v, &rules).unwrap();
        // 4 sizes, 3 gaps, root, tip
        assert_eq!(cons.len(), 9);
        for c in &cons {
            let x = c.value(&v).unwrap();
            assert!(x >= c.lower && x <= c.upper, "{} = {x}", c.name);
        }
        // Geri's wing flaps touch: the gap between flaps 1 and 2 is 0 (file).
        let gap = cons.iter().find(|c| c.name.contains("[1]..[2]")).unwrap();
        assert!(gap.value(&v).unwrap().abs() < 1e-12);
        let bad = FlapLayoutRules {
            outboard_limit: Some(99.0),
            ..rules
        };
        let e = flap_layout_constraints(&v, &bad).unwrap_err().to_string();
        assert!(e.contains("outboard_limit"), "{e}");
    }
}
