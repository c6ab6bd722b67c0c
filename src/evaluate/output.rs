//! Typed outputs of the evaluation path, and their one string syntax.
//!
//! | syntax | output |
//! |---|---|
//! | `<mode>.<q>`, q in `re, im, wn, zeta, frequency_hz` | a pole of an identified mode (`short_period.zeta`) |
//! | `A[row,col]`, `B[state,input]`, `C[output,state]`, `D[output,input]` | a model-matrix entry |
//! | `CL_alpha`, `CL_q`, `CM_alpha`, `CM_q`, `CL_<control>`, `CM_<control>` | a rigid / SEA non-dimensional derivative (paper Tables 6, 12) |
//! | `residue(<output>,<input>,<mode>)` | impulse-residue magnitude (paper Eq. 46) |
//! | `zero(<output>,<input>,<k>).<q>` | the k-th transmission zero (0-based, in `flexdyn tf` order) |
//! | `dc_gain(<output>,<input>)` | `D - C A^-1 B` |
//! | `flutter.speed`, `flutter.frequency_hz`, `flutter[k].speed` | the first (k-th, 0-based) destabilizing flutter crossing of a sweep |
//! | `divergence.speed`, `divergence[k].speed` | the first (k-th) destabilizing real-root crossing |
//! | `ks_damping`, `ks_damping(zeta_min=0.02,rho=100,points=41)` | KS aggregate of `zeta_min - zeta` over a speed grid |
//!
//! Crossing and KS outputs need a speed range (`--range 30kt..150kt`, a
//! study's `range = "30kt..150kt"`).

use crate::analysis::{AnalysisError, PoleQuantity};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// A model matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MatrixName {
    A,
    B,
    C,
    D,
}

/// Flutter (oscillatory) or divergence (real) crossings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CrossingKind {
    Flutter,
    Divergence,
}

/// Speed or frequency of a crossing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CrossingQuantity {
    Speed,
    FrequencyHz,
}

/// KS aggregation settings (see [`crate::analysis::flutter::ks`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KsSpec {
    pub zeta_min: f64,
    pub rho: f64,
    /// Grid speeds over the range (evenly spaced, ends included).
    pub points: usize,
}

impl Default for KsSpec {
    fn default() -> Self {
        KsSpec {
            zeta_min: 0.0,
            rho: 100.0,
            points: 41,
        }
    }
}

/// One form of the output grammar: the pattern with its arguments, an
/// example and what it means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Syntax {
    pub pattern: &'static str,
    pub example: &'static str,
    pub meaning: &'static str,
}

/// The output grammar, declared once: [`Output::syntax`] maps every output
/// to its form (an exhaustive match, so a new variant needs a row), the
/// server's `outputs` op lists the patterns, and a test parses every
/// example back to its row.
pub const SYNTAX: &[Syntax] = &[
    Syntax {
        pattern: "<mode>.<re|im|wn|zeta|frequency_hz>",
        example: "short_period.zeta",
        meaning: "a pole of an identified mode",
    },
    Syntax {
        pattern: "A[<state>,<state>]",
        example: "A[q,alpha]",
        meaning: "a state-matrix entry",
    },
    Syntax {
        pattern: "B[<state>,<input>]",
        example: "B[q,delta_1]",
        meaning: "an input-matrix entry",
    },
    Syntax {
        pattern: "C[<output>,<state>]",
        example: "C[q_cb,q]",
        meaning: "an output-matrix entry",
    },
    Syntax {
        pattern: "D[<output>,<input>]",
        example: "D[q_cb,delta_1]",
        meaning: "a feedthrough entry",
    },
    Syntax {
        pattern: "<CL|CM>_<alpha|q|control>",
        example: "CM_q",
        meaning: "a rigid / SEA non-dimensional derivative (paper Tables 6, 12)",
    },
    Syntax {
        pattern: "residue(<output>,<input>,<mode>)",
        example: "residue(q_cb,delta_1,aeroelastic_1)",
        meaning: "impulse-residue magnitude (paper Eq. 46); `<output>` any model output, or an accelerometer `nz(x=<length>,y=<length>)` (also in `C`, `D`, `zero`, `dc_gain`); `<input>` a control or the gust `w_gust`",
    },
    Syntax {
        pattern: "zero(<output>,<input>,<k>).<re|im|wn|zeta|frequency_hz>",
        example: "zero(q,delta_1,0).wn",
        meaning: "the k-th transmission zero (0-based, in `flexdyn tf` order)",
    },
    Syntax {
        pattern: "dc_gain(<output>,<input>)",
        example: "dc_gain(q,delta_1)",
        meaning: "D - C A^-1 B",
    },
    Syntax {
        pattern: "flutter.<speed|frequency_hz>",
        example: "flutter.speed",
        meaning: "the first destabilizing flutter crossing of a sweep",
    },
    Syntax {
        pattern: "flutter[<k>].<speed|frequency_hz>",
        example: "flutter[1].frequency_hz",
        meaning: "the k-th (0-based) destabilizing flutter crossing",
    },
    Syntax {
        pattern: "divergence.speed",
        example: "divergence.speed",
        meaning: "the first destabilizing real-root crossing",
    },
    Syntax {
        pattern: "divergence[<k>].speed",
        example: "divergence[1].speed",
        meaning: "the k-th (0-based) destabilizing real-root crossing",
    },
    Syntax {
        pattern: "ks_damping(zeta_min=<z>,rho=<r>,points=<n>)",
        example: "ks_damping(zeta_min=0.02,rho=100,points=41)",
        meaning:
            "KS aggregate of zeta_min - zeta over a speed grid (plain `ks_damping`: the defaults)",
    },
    Syntax {
        pattern: "roll_power(<control>)",
        example: "roll_power(delta_a4)",
        meaning: "steady roll `p b / 2V` per rad of a control: `-Cl_delta / Cl_p`, both static-elastically adjusted (six-DOF)",
    },
    Syntax {
        pattern: "reversal[<control>].speed",
        example: "reversal[delta_a4].speed",
        meaning: "the speed where the adjusted `Cl_delta` of a control crosses zero (six-DOF; needs a range)",
    },
    Syntax {
        pattern: "rms(<output>,spectrum=<dryden|von_karman>,sigma=<speed>,L=<length>)",
        example: "rms(nz(x=0,y=0),spectrum=dryden,sigma=3,L=2500)",
        meaning: "RMS of an output in continuous vertical turbulence of RMS gust velocity `sigma` and scale length `L` (file units; defaults von_karman, sigma 1, L 2500 ft / 762 m), by the Lyapunov equation",
    },
    Syntax {
        pattern: "n0(<output>,spectrum=..,sigma=..,L=..)",
        example: "n0(q,spectrum=dryden,sigma=1)",
        meaning: "mean zero-crossing rate (Hz, Rice) of an output in that turbulence (an output with direct gust feedthrough has none)",
    },
    Syntax {
        pattern: "gust_peak(<output>,H=<length>,U=<speed>,Fg=<factor>)",
        example: "gust_peak(q,H=100,U=10)",
        meaning: "largest absolute value of an output's response to the 1-cos gust of gradient distance `H` and design velocity `U` (file units); without `H` the largest over H = 30 to 350 ft; without `U` the 14 CFR 25.341 velocity at the file's altitude times `Fg` (default 1)",
    },
];

/// [`SYNTAX`] as a Markdown table (the reference in
/// `docs/commands/sensitivity.md`, kept equal by a test).
pub fn markdown_table() -> String {
    let mut md = String::from("| output | example | meaning |\n|---|---|---|\n");
    for s in SYNTAX {
        md.push_str(&format!(
            "| `{}` | `{}` | {} |\n",
            // a `|` inside a table cell is escaped, code span or not
            s.pattern.replace('|', "\\|"),
            s.example,
            s.meaning
        ));
    }
    md
}

/// One quantity the evaluation path can compute and differentiate.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Output {
    Pole {
        mode: String,
        quantity: PoleQuantity,
    },
    Matrix {
        matrix: MatrixName,
        row: String,
        col: String,
    },
    /// `CL_alpha`, `CL_q`, `CM_alpha`, `CM_q`, `CL_<control>`, `CM_<control>`.
    Derivative(String),
    Residue {
        output: String,
        input: String,
        mode: String,
    },
    Zero {
        output: String,
        input: String,
        index: usize,
        quantity: PoleQuantity,
    },
    DcGain {
        output: String,
        input: String,
    },
    Crossing {
        kind: CrossingKind,
        index: usize,
        quantity: CrossingQuantity,
    },
    KsDamping(KsSpec),
    /// `roll_power(<control>)`: steady roll power (six-DOF).
    RollPower {
        control: String,
    },
    /// `reversal[<control>].speed`: control reversal speed (six-DOF).
    Reversal {
        control: String,
    },
    /// `gust_peak(<output>, ..)`: peak response to a 1-cos gust.
    GustPeak {
        output: String,
        /// Gradient distance (file length); `None`: the tuning sweep.
        h: Option<f64>,
        /// Design velocity (file speed); `None`: the rule's.
        u: Option<f64>,
        /// Flight-profile alleviation factor of the rule.
        f_g: f64,
    },
    /// `rms(<output>, ..)` or `n0(<output>, ..)` in continuous turbulence.
    Turbulence {
        output: String,
        /// `n0(..)`: the zero-crossing rate; else the RMS.
        zero_crossings: bool,
        spectrum: crate::analysis::turbulence::Spectrum,
        /// File speed unit.
        sigma: f64,
        /// File length unit (`None`: 2,500 ft or 762 m).
        scale: Option<f64>,
    },
}

/// What computing an output takes, from the cheapest up: the evaluation
/// path groups outputs by it and does shared work once.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Need {
    /// The state matrix at the flight condition (`A[..]`).
    StateMatrix,
    /// Eigenvalues of `A` (poles: first-order formula, `A` only).
    Eigenvalues,
    /// The full model `A, B, C, D` (B/C/D entries, SEA derivatives, zeros, DC gains).
    FullModel,
    /// Eigenvectors lifted to the scalar (residues).
    Eigenvectors,
    /// A speed sweep over the request's range (crossings, KS).
    Sweep,
}

impl Output {
    /// The model output an output reads, if any (`residue(K, ..)`,
    /// `C[K, ..]`, ...): what decides whether the models need an
    /// accelerometer row ([`crate::model::accelerometer`]).
    pub fn signal(&self) -> Option<&str> {
        match self {
            Output::Matrix {
                matrix: MatrixName::C | MatrixName::D,
                row,
                ..
            } => Some(row),
            Output::Residue { output, .. }
            | Output::Zero { output, .. }
            | Output::DcGain { output, .. }
            | Output::Turbulence { output, .. }
            | Output::GustPeak { output, .. } => Some(output),
            _ => None,
        }
    }

    /// This output's form in [`SYNTAX`].
    pub fn syntax(&self) -> &'static Syntax {
        let row = match self {
            Output::Pole { .. } => 0,
            Output::Matrix { matrix, .. } => match matrix {
                MatrixName::A => 1,
                MatrixName::B => 2,
                MatrixName::C => 3,
                MatrixName::D => 4,
            },
            Output::Derivative(_) => 5,
            Output::Residue { .. } => 6,
            Output::Zero { .. } => 7,
            Output::DcGain { .. } => 8,
            Output::Crossing { kind, index, .. } => match (kind, *index == 0) {
                (CrossingKind::Flutter, true) => 9,
                (CrossingKind::Flutter, false) => 10,
                (CrossingKind::Divergence, true) => 11,
                (CrossingKind::Divergence, false) => 12,
            },
            Output::KsDamping(_) => 13,
            Output::RollPower { .. } => 14,
            Output::Reversal { .. } => 15,
            Output::Turbulence { zero_crossings, .. } => 16 + usize::from(*zero_crossings),
            Output::GustPeak { .. } => 18,
        };
        &SYNTAX[row]
    }

    /// What this output needs (replaces string matching on names).
    pub fn need(&self) -> Need {
        match self {
            Output::Matrix {
                matrix: MatrixName::A,
                ..
            } => Need::StateMatrix,
            Output::Pole { .. } => Need::Eigenvalues,
            Output::Matrix { .. }
            | Output::Derivative(_)
            | Output::Zero { .. }
            | Output::DcGain { .. }
            | Output::RollPower { .. }
            | Output::Reversal { .. }
            | Output::Turbulence { .. }
            | Output::GustPeak { .. } => Need::FullModel,
            Output::Residue { .. } => Need::Eigenvectors,
            Output::Crossing { .. } | Output::KsDamping(_) => Need::Sweep,
        }
    }

    /// True when the output depends on the state matrix `A` alone, so that
    /// parameters that cannot reach `A` have exactly zero derivatives.
    pub fn depends_on_a_only(&self) -> bool {
        matches!(
            self.need(),
            Need::StateMatrix | Need::Eigenvalues | Need::Sweep
        )
    }

    /// True for outputs that need a speed range.
    pub fn needs_range(&self) -> bool {
        self.need() == Need::Sweep || matches!(self, Output::Reversal { .. })
    }

    /// Whether exact second derivatives exist for this kind of output
    /// (crossings, KS and zeros are first-order only).
    pub fn has_hessian(&self) -> bool {
        !matches!(
            self,
            Output::Crossing { .. }
                | Output::KsDamping(_)
                | Output::Zero { .. }
                | Output::Reversal { .. }
                | Output::Turbulence { .. }
                | Output::GustPeak { .. }
        )
    }

    /// Parse a comma-separated list (top-level commas only, so that
    /// `A[q,alpha]` and `residue(q_cb,delta_4,aeroelastic_1)` stay whole).
    pub fn parse_list(s: &str) -> Result<Vec<Output>, AnalysisError> {
        split_top_level(s).iter().map(|x| x.parse()).collect()
    }
}

/// Split at top-level commas (not inside `[..]` or `(..)`), trimming and
/// dropping empty items: the one list syntax of the command line.
pub fn split_top_level(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let (mut depth, mut start) = (0i32, 0);
    for (i, ch) in s.char_indices() {
        match ch {
            '[' | '(' => depth += 1,
            ']' | ')' => depth -= 1,
            ',' if depth == 0 => {
                out.push(s[start..i].trim().to_string());
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(s[start..].trim().to_string());
    out.retain(|x| !x.is_empty());
    out
}

fn bad(text: &str, reason: impl Into<String>) -> AnalysisError {
    AnalysisError::BadOutput {
        text: text.to_string(),
        reason: reason.into(),
    }
}

/// `name(args)` -> the comma-separated, trimmed args.
fn call<'a>(text: &'a str, name: &str) -> Option<Vec<&'a str>> {
    let inner = text
        .strip_prefix(name)?
        .strip_prefix('(')?
        .strip_suffix(')')?;
    // the arguments at top-level commas (an accelerometer output
    // `nz(x=..,y=..)` is one argument)
    let mut args = Vec::new();
    let (mut depth, mut start) = (0usize, 0usize);
    for (k, ch) in inner.char_indices() {
        match ch {
            '(' | '[' => depth += 1,
            ')' | ']' => depth = depth.saturating_sub(1),
            ',' if depth == 0 => {
                args.push(inner[start..k].trim());
                start = k + 1;
            }
            _ => {}
        }
    }
    args.push(inner[start..].trim());
    Some(args)
}

fn quantity(text: &str, q: &str) -> Result<PoleQuantity, AnalysisError> {
    PoleQuantity::parse(q).ok_or_else(|| {
        bad(
            text,
            format!("unknown quantity `{q}` (expected re, im, wn, zeta or frequency_hz)"),
        )
    })
}

fn parse_crossing(text: &str, kind: CrossingKind, rest: &str) -> Result<Output, AnalysisError> {
    let (index, rest) = match rest.strip_prefix('[') {
        Some(r) => {
            let (k, r) = r
                .split_once(']')
                .ok_or_else(|| bad(text, "expected `[k]` with a 0-based crossing number"))?;
            let k = k
                .trim()
                .parse::<usize>()
                .map_err(|_| bad(text, "expected `[k]` with a 0-based crossing number"))?;
            (k, r)
        }
        None => (0, rest),
    };
    let quantity = match rest {
        ".speed" => CrossingQuantity::Speed,
        ".frequency_hz" if kind == CrossingKind::Flutter => CrossingQuantity::FrequencyHz,
        _ => {
            return Err(bad(
                text,
                match kind {
                    CrossingKind::Flutter => {
                        "expected flutter.speed, flutter.frequency_hz or flutter[k].speed"
                    }
                    CrossingKind::Divergence => "expected divergence.speed or divergence[k].speed",
                },
            ))
        }
    };
    Ok(Output::Crossing {
        kind,
        index,
        quantity,
    })
}

fn parse_ks(text: &str) -> Result<Output, AnalysisError> {
    let mut spec = KsSpec::default();
    if text == "ks_damping" {
        return Ok(Output::KsDamping(spec));
    }
    let args = call(text, "ks_damping").ok_or_else(|| {
        bad(
            text,
            "expected ks_damping or ks_damping(zeta_min=..,rho=..,points=..)",
        )
    })?;
    for a in args.into_iter().filter(|a| !a.is_empty()) {
        let (k, v) = a
            .split_once('=')
            .ok_or_else(|| bad(text, format!("`{a}`: expected key=value")))?;
        let num = |v: &str| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(text, format!("`{a}`: expected a finite number")))
        };
        match k.trim() {
            "zeta_min" => spec.zeta_min = num(v)?,
            "rho" => {
                spec.rho = num(v)?;
                if spec.rho <= 0.0 {
                    return Err(bad(text, "rho must be positive"));
                }
            }
            "points" => {
                spec.points = v
                    .trim()
                    .parse::<usize>()
                    .ok()
                    .filter(|&p| (2..=100_000).contains(&p))
                    .ok_or_else(|| bad(text, "points: expected an integer in 2..=100000"))?
            }
            other => {
                return Err(bad(
                    text,
                    format!("unknown setting `{other}` (expected zeta_min, rho or points)"),
                ))
            }
        }
    }
    Ok(Output::KsDamping(spec))
}

fn parse_turbulence(text: &str, name: &str) -> Option<Result<Output, AnalysisError>> {
    use crate::analysis::turbulence::Spectrum;
    let args = call(text, name)?;
    let usage = format!("expected {name}(<output>,spectrum=..,sigma=..,L=..)");
    Some((|| {
        let (output, settings) = output_and_settings(text, &args, &usage)?;
        let (mut spectrum, mut sigma, mut scale) = (Spectrum::VonKarman, 1.0, None);
        for (k, v) in settings {
            match k {
                "spectrum" => {
                    spectrum = Spectrum::parse(v).ok_or_else(|| {
                        bad(
                            text,
                            format!("spectrum: expected dryden or von_karman, found `{v}`"),
                        )
                    })?
                }
                "sigma" => sigma = positive(text, "sigma (RMS gust velocity)", v)?,
                "L" => scale = Some(positive(text, "L (scale length)", v)?),
                other => {
                    return Err(bad(
                        text,
                        format!("unknown setting `{other}` (expected spectrum, sigma or L)"),
                    ))
                }
            }
        }
        Ok(Output::Turbulence {
            output: output.to_string(),
            zero_crossings: name == "n0",
            spectrum,
            sigma,
            scale,
        })
    })())
}

/// `key=value` settings, trimmed.
type Settings<'a> = Vec<(&'a str, &'a str)>;

/// The `<output>` and `key=value` settings of `name(<output>, k=v, ..)`
/// (`nz(x=..,y=..)` is an output, not a setting).
fn output_and_settings<'a>(
    text: &str,
    args: &[&'a str],
    usage: &str,
) -> Result<(&'a str, Settings<'a>), AnalysisError> {
    let (output, rest) = args
        .split_first()
        .filter(|(o, _)| !o.is_empty() && o.split_once('=').is_none_or(|(k, _)| k.contains('(')))
        .ok_or_else(|| bad(text, usage))?;
    let settings = rest
        .iter()
        .map(|a| {
            a.split_once('=')
                .map(|(k, v)| (k.trim(), v.trim()))
                .ok_or_else(|| bad(text, format!("`{a}`: expected key=value ({usage})")))
        })
        .collect::<Result<_, _>>()?;
    Ok((output, settings))
}

/// A setting that must be a positive number.
fn positive(text: &str, key: &str, v: &str) -> Result<f64, AnalysisError> {
    v.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite() && *x > 0.0)
        .ok_or_else(|| {
            bad(
                text,
                format!("{key}: expected a positive number, found `{v}`"),
            )
        })
}

fn parse_gust_peak(text: &str) -> Option<Result<Output, AnalysisError>> {
    let args = call(text, "gust_peak")?;
    let usage = "expected gust_peak(<output>,H=<length>,U=<speed>,Fg=<factor>)";
    Some((|| {
        let (output, settings) = output_and_settings(text, &args, usage)?;
        let (mut h, mut u, mut f_g) = (None, None, 1.0);
        for (k, v) in settings {
            match k {
                "H" => h = Some(positive(text, k, v)?),
                "U" => u = Some(positive(text, k, v)?),
                "Fg" => f_g = positive(text, k, v)?,
                other => {
                    return Err(bad(
                        text,
                        format!("unknown setting `{other}` (expected H, U or Fg)"),
                    ))
                }
            }
        }
        Ok(Output::GustPeak {
            output: output.to_string(),
            h,
            u,
            f_g,
        })
    })())
}

impl FromStr for Output {
    type Err = AnalysisError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let text = s.trim();
        if text.is_empty() {
            return Err(bad(text, "empty output name"));
        }
        if let Some(args) = call(text, "residue") {
            let [output, input, mode] = args[..] else {
                return Err(bad(text, "expected residue(<output>,<input>,<mode>)"));
            };
            return Ok(Output::Residue {
                output: output.into(),
                input: input.into(),
                mode: mode.into(),
            });
        }
        if let Some(args) = call(text, "dc_gain") {
            let [output, input] = args[..] else {
                return Err(bad(text, "expected dc_gain(<output>,<input>)"));
            };
            return Ok(Output::DcGain {
                output: output.into(),
                input: input.into(),
            });
        }
        if let Some(rest) = text.strip_prefix("zero(") {
            let (inner, q) = rest
                .split_once(")")
                .ok_or_else(|| bad(text, "expected zero(<output>,<input>,<k>).<quantity>"))?;
            let args: Vec<&str> = inner.split(',').map(str::trim).collect();
            let ([output, input, k], Some(q)) = (&args[..], q.strip_prefix('.')) else {
                return Err(bad(text, "expected zero(<output>,<input>,<k>).<quantity>"));
            };
            let index = k
                .parse::<usize>()
                .map_err(|_| bad(text, "zero number: expected a 0-based integer"))?;
            return Ok(Output::Zero {
                output: output.to_string(),
                input: input.to_string(),
                index,
                quantity: quantity(text, q)?,
            });
        }
        if text.starts_with("ks_damping") {
            return parse_ks(text);
        }
        if let Some(o) = parse_gust_peak(text) {
            return o;
        }
        for name in ["rms", "n0"] {
            if let Some(o) = parse_turbulence(text, name) {
                return o;
            }
        }
        if let Some(args) = call(text, "roll_power") {
            let [control] = args[..] else {
                return Err(bad(text, "expected roll_power(<control>)"));
            };
            return Ok(Output::RollPower {
                control: control.into(),
            });
        }
        if let Some(rest) = text.strip_prefix("reversal[") {
            let Some((control, q)) = rest.split_once("].") else {
                return Err(bad(text, "expected reversal[<control>].speed"));
            };
            if q != "speed" || control.trim().is_empty() {
                return Err(bad(text, "expected reversal[<control>].speed"));
            }
            return Ok(Output::Reversal {
                control: control.trim().into(),
            });
        }
        if let Some(rest) = text.strip_prefix("flutter") {
            if rest.starts_with('.') || rest.starts_with('[') {
                return parse_crossing(text, CrossingKind::Flutter, rest);
            }
        }
        if let Some(rest) = text.strip_prefix("divergence") {
            if rest.starts_with('.') || rest.starts_with('[') {
                return parse_crossing(text, CrossingKind::Divergence, rest);
            }
        }
        for (prefix, matrix) in [
            ("A[", MatrixName::A),
            ("B[", MatrixName::B),
            ("C[", MatrixName::C),
            ("D[", MatrixName::D),
        ] {
            if let Some(rest) = text.strip_prefix(prefix) {
                let inner = rest
                    .strip_suffix(']')
                    .ok_or_else(|| bad(text, "expected <matrix>[row,column]"))?;
                // the column (a state or input) has no comma; the row may
                // (`nz(x=..,y=..)`)
                let (row, col) = inner
                    .rsplit_once(',')
                    .ok_or_else(|| bad(text, "expected <matrix>[row,column]"))?;
                return Ok(Output::Matrix {
                    matrix,
                    row: row.trim().into(),
                    col: col.trim().into(),
                });
            }
        }
        if let Some((mode, q)) = text.rsplit_once('.') {
            if mode.is_empty() {
                return Err(bad(text, "expected <mode>.<quantity>"));
            }
            return Ok(Output::Pole {
                mode: mode.into(),
                quantity: quantity(text, q)?,
            });
        }
        if text.starts_with("CL_") || text.starts_with("CM_") {
            return Ok(Output::Derivative(text.into()));
        }
        Err(bad(
            text,
            "expected <mode>.<quantity>, A/B/C/D[row,col], CL_/CM_<x>, residue(..), zero(..).<q>, \
             dc_gain(..), flutter.speed, divergence.speed, ks_damping, roll_power(..), \
             reversal[..].speed, rms(..), n0(..) or gust_peak(..)",
        ))
    }
}

impl fmt::Display for Output {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Output::Pole { mode, quantity } => write!(f, "{mode}.{}", quantity.name()),
            Output::Matrix { matrix, row, col } => {
                let m = match matrix {
                    MatrixName::A => "A",
                    MatrixName::B => "B",
                    MatrixName::C => "C",
                    MatrixName::D => "D",
                };
                write!(f, "{m}[{row},{col}]")
            }
            Output::Derivative(name) => f.write_str(name),
            Output::Residue {
                output,
                input,
                mode,
            } => write!(f, "residue({output},{input},{mode})"),
            Output::Zero {
                output,
                input,
                index,
                quantity,
            } => write!(f, "zero({output},{input},{index}).{}", quantity.name()),
            Output::DcGain { output, input } => write!(f, "dc_gain({output},{input})"),
            Output::RollPower { control } => write!(f, "roll_power({control})"),
            Output::Reversal { control } => write!(f, "reversal[{control}].speed"),
            Output::GustPeak { output, h, u, f_g } => {
                write!(f, "gust_peak({output}")?;
                if let Some(h) = h {
                    write!(f, ",H={h}")?;
                }
                if let Some(u) = u {
                    write!(f, ",U={u}")?;
                }
                if *f_g != 1.0 {
                    write!(f, ",Fg={f_g}")?;
                }
                f.write_str(")")
            }
            Output::Turbulence {
                output,
                zero_crossings,
                spectrum,
                sigma,
                scale,
            } => {
                let name = if *zero_crossings { "n0" } else { "rms" };
                write!(
                    f,
                    "{name}({output},spectrum={},sigma={sigma}",
                    spectrum.name()
                )?;
                if let Some(l) = scale {
                    write!(f, ",L={l}")?;
                }
                f.write_str(")")
            }
            Output::Crossing {
                kind,
                index,
                quantity,
            } => {
                let k = match kind {
                    CrossingKind::Flutter => "flutter",
                    CrossingKind::Divergence => "divergence",
                };
                let q = match quantity {
                    CrossingQuantity::Speed => "speed",
                    CrossingQuantity::FrequencyHz => "frequency_hz",
                };
                if *index == 0 {
                    write!(f, "{k}.{q}")
                } else {
                    write!(f, "{k}[{index}].{q}")
                }
            }
            Output::KsDamping(spec) => {
                if *spec == KsSpec::default() {
                    f.write_str("ks_damping")
                } else {
                    write!(
                        f,
                        "ks_damping(zeta_min={},rho={},points={})",
                        spec.zeta_min, spec.rho, spec.points
                    )
                }
            }
        }
    }
}

impl Serialize for Output {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Output {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every row of the grammar parses from its example, back to itself,
    /// and prints as the example; the rows are distinct.
    #[test]
    fn every_syntax_row_parses_from_its_example() {
        for (i, row) in SYNTAX.iter().enumerate() {
            let o: Output = row.example.parse().unwrap();
            assert_eq!(o.syntax(), row, "{}", row.example);
            assert_eq!(o.to_string(), row.example);
            assert!(SYNTAX[..i].iter().all(|r| r.pattern != row.pattern));
        }
        assert_eq!(
            "ks_damping".parse::<Output>().unwrap().syntax(),
            &SYNTAX[13]
        );
    }

    #[test]
    fn every_syntax_round_trips_through_display() {
        for s in [
            "short_period.zeta",
            "aeroelastic_1.frequency_hz",
            "A[q,alpha]",
            "B[q,delta_4]",
            "C[q_cb,etadot_1]",
            "D[q_cb,delta_1]",
            "CL_alpha",
            "CM_delta_3",
            "residue(q_cb,delta_3,aeroelastic_1)",
            "zero(theta,delta_4,1).wn",
            "dc_gain(theta,delta_4)",
            "flutter.speed",
            "flutter.frequency_hz",
            "flutter[2].speed",
            "divergence.speed",
            "divergence[1].speed",
            "ks_damping",
            "ks_damping(zeta_min=0.02,rho=50,points=21)",
        ] {
            let o: Output = s.parse().unwrap();
            assert_eq!(o.to_string(), s);
            let j = serde_json::to_string(&o).unwrap();
            let back: Output = serde_json::from_str(&j).unwrap();
            assert_eq!(back, o);
        }
        // spaces are tolerated, Display is canonical
        let o: Output = " residue( q_cb , delta_3 , aeroelastic_1 ) "
            .parse()
            .unwrap();
        assert_eq!(o.to_string(), "residue(q_cb,delta_3,aeroelastic_1)");
        let o: Output = "flutter[0].speed".parse().unwrap();
        assert_eq!(o.to_string(), "flutter.speed");
    }

    #[test]
    fn needs_and_errors() {
        let n = |s: &str| s.parse::<Output>().unwrap().need();
        assert_eq!(n("A[q,q]"), Need::StateMatrix);
        assert_eq!(n("short_period.wn"), Need::Eigenvalues);
        assert_eq!(n("B[q,delta_1]"), Need::FullModel);
        assert_eq!(n("CL_q"), Need::FullModel);
        assert_eq!(n("residue(q,delta_1,phugoid)"), Need::Eigenvectors);
        assert_eq!(n("flutter.speed"), Need::Sweep);
        assert!("ks_damping".parse::<Output>().unwrap().needs_range());
        for bad in [
            "",
            "short_period.damping",
            "residue(q,delta_1)",
            "flutter.wn",
            "divergence.frequency_hz",
            "flutter[x].speed",
            "ks_damping(rho=-1)",
            "ks_damping(points=1)",
            "ks_damping(foo=1)",
            "A[q]",
            "zero(theta,delta_4).wn",
            "nonsense",
        ] {
            let e = bad.parse::<Output>().unwrap_err();
            assert!(matches!(e, AnalysisError::BadOutput { .. }), "{bad}: {e}");
        }
        let list =
            Output::parse_list("A[q,alpha], residue(q_cb,delta_4,aeroelastic_1),short_period.zeta")
                .unwrap();
        assert_eq!(list.len(), 3);
    }
}
