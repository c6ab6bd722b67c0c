//! Registry paths: where a parameter lives in a [`Vehicle`](super::Vehicle), which
//! paths are derived rather than free inputs, and one registry entry.

/// Where a registry parameter lives in a [`Vehicle`](super::Vehicle); displays as its
/// dotted name (`mass.iyy`, `controls[3].CL`, `modes[1].CQ_eta[2]`) and
/// compares equal to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamPath {
    /// A top-level group's field: `reference.area`, `rigid.CL_alpha`, ...
    Field(&'static str),
    /// `controls[j].<field>`.
    Control(usize, &'static str),
    /// `modes[i].<field>`.
    Mode(usize, &'static str),
    /// `modes[i].<field>[j]`.
    ModeEntry(usize, &'static str, usize),
    /// `geometry.sections[k].<field>` (`y`, `x_le`, `chord`).
    Section(usize, &'static str),
    /// `geometry.flaps[k].<field>` (`y_in`, `y_out`, `chord_fraction` or `chord`).
    Flap(usize, &'static str),
    /// `modes[i].shape.<field>[k]` (`x_axis`, `plunge`, `twist`).
    Shape(usize, &'static str, usize),
    /// `feedback[l].<field>` (`gain`).
    Feedback(usize, &'static str),
    /// `gust.<field>`: a coefficient of the file's `[gust]` table (`CL`,
    /// `CM`, `lateral.Cl`, ...).
    Gust(&'static str),
    /// `feedback[l].<field>[k]` (`blend`).
    FeedbackEntry(usize, &'static str, usize),
}

impl std::fmt::Display for ParamPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            ParamPath::Field(name) => f.write_str(name),
            ParamPath::Control(j, field) => write!(f, "controls[{j}].{field}"),
            ParamPath::Mode(i, field) => write!(f, "modes[{i}].{field}"),
            ParamPath::ModeEntry(i, field, j) => write!(f, "modes[{i}].{field}[{j}]"),
            ParamPath::Section(k, field) => write!(f, "geometry.sections[{k}].{field}"),
            ParamPath::Flap(k, field) => write!(f, "geometry.flaps[{k}].{field}"),
            ParamPath::Shape(i, field, k) => write!(f, "modes[{i}].shape.{field}[{k}]"),
            ParamPath::Feedback(l, field) => write!(f, "feedback[{l}].{field}"),
            ParamPath::FeedbackEntry(l, field, k) => write!(f, "feedback[{l}].{field}[{k}]"),
            ParamPath::Gust(field) => write!(f, "gust.{field}"),
        }
    }
}

impl ParamPath {
    /// The dotted name, as `to_string` gives it (built directly: gradient
    /// calls name every parameter, and the formatting machinery was a
    /// tenth of a Jacobian).
    pub fn name(&self) -> String {
        fn index(s: &mut String, i: usize) {
            if i >= 10 {
                index(s, i / 10);
            }
            s.push(char::from(b'0' + (i % 10) as u8));
        }
        let mut s = String::with_capacity(32);
        match *self {
            ParamPath::Field(name) => s.push_str(name),
            ParamPath::Control(j, field) => {
                s.push_str("controls[");
                index(&mut s, j);
                s.push_str("].");
                s.push_str(field);
            }
            ParamPath::Mode(i, field) | ParamPath::ModeEntry(i, field, _) => {
                s.push_str("modes[");
                index(&mut s, i);
                s.push_str("].");
                s.push_str(field);
                if let ParamPath::ModeEntry(_, _, j) = *self {
                    s.push('[');
                    index(&mut s, j);
                    s.push(']');
                }
            }
            ParamPath::Section(k, field) | ParamPath::Flap(k, field) => {
                s.push_str(if matches!(self, ParamPath::Section(..)) {
                    "geometry.sections["
                } else {
                    "geometry.flaps["
                });
                index(&mut s, k);
                s.push_str("].");
                s.push_str(field);
            }
            ParamPath::Shape(i, field, k) => {
                s.push_str("modes[");
                index(&mut s, i);
                s.push_str("].shape.");
                s.push_str(field);
                s.push('[');
                index(&mut s, k);
                s.push(']');
            }
            ParamPath::Gust(field) => {
                s.push_str("gust.");
                s.push_str(field);
            }
            ParamPath::Feedback(..) | ParamPath::FeedbackEntry(..) => {
                use std::fmt::Write;
                // cannot fail: writing to a String
                let _ = write!(s, "{self}");
            }
        }
        s
    }

    /// The last component of the dotted name (`CL_etadot` of
    /// `modes[1].CL_etadot`, `iyy` of `mass.iyy`, `CQ_eta` of
    /// `modes[0].CQ_eta[2]`).
    pub fn field(&self) -> &'static str {
        match *self {
            ParamPath::Field(f) => f.rsplit('.').next().unwrap_or(f),
            ParamPath::Control(_, f)
            | ParamPath::Mode(_, f)
            | ParamPath::ModeEntry(_, f, _)
            | ParamPath::Section(_, f)
            | ParamPath::Flap(_, f)
            | ParamPath::Shape(_, f, _)
            | ParamPath::Feedback(_, f)
            | ParamPath::FeedbackEntry(_, f, _)
            | ParamPath::Gust(f) => f,
        }
    }

    /// Whether the parameter belongs to the planform or the lattice (the
    /// sections, the Mach number): what the influence matrix depends on.
    pub fn is_planform(&self) -> bool {
        matches!(
            self,
            ParamPath::Section(..) | ParamPath::Field("geometry.mach")
        )
    }

    /// Whether the parameter is part of the flap layout.
    pub fn is_flap_layout(&self) -> bool {
        matches!(self, ParamPath::Flap(..))
    }
}

impl PartialEq<&str> for ParamPath {
    fn eq(&self, name: &&str) -> bool {
        // `<prefix>[<i>]<rest>` with `i` written as Display writes it
        fn index<'a>(s: &'a str, prefix: &str, i: usize) -> Option<&'a str> {
            let (num, rest) = s.strip_prefix(prefix)?.strip_prefix('[')?.split_once(']')?;
            let canonical =
                num == "0" || (!num.starts_with('0') && num.bytes().all(|b| b.is_ascii_digit()));
            (canonical && num.parse::<usize>().ok()? == i).then_some(rest)
        }
        let field = |rest: Option<&str>, f: &str| rest.and_then(|r| r.strip_prefix('.')) == Some(f);
        match *self {
            ParamPath::Field(f) => f == *name,
            ParamPath::Control(j, f) => field(index(name, "controls", j), f),
            ParamPath::Mode(i, f) => field(index(name, "modes", i), f),
            ParamPath::ModeEntry(i, f, j) => {
                index(name, "modes", i)
                    .and_then(|r| r.strip_prefix('.'))
                    .and_then(|r| index(r, f, j))
                    == Some("")
            }
            ParamPath::Section(k, f) => field(index(name, "geometry.sections", k), f),
            ParamPath::Flap(k, f) => field(index(name, "geometry.flaps", k), f),
            ParamPath::Shape(i, f, k) => {
                index(name, "modes", i)
                    .and_then(|r| r.strip_prefix(".shape."))
                    .and_then(|r| index(r, f, k))
                    == Some("")
            }
            ParamPath::Feedback(l, f) => field(index(name, "feedback", l), f),
            ParamPath::Gust(f) => name.strip_prefix("gust.") == Some(f),
            ParamPath::FeedbackEntry(l, f, k) => {
                index(name, "feedback", l)
                    .and_then(|r| r.strip_prefix('.'))
                    .and_then(|r| index(r, f, k))
                    == Some("")
            }
        }
    }
}

/// Which registry paths of a vehicle are not free inputs: the derivative
/// tables that the aero layer derives from the geometry (when
/// `geometry.derivatives = "geometry"`) and the root station `y = 0`.
#[derive(Debug, Clone, Default)]
pub struct DerivedMask {
    pub(super) geometry: bool,
    pub(super) has_sections: bool,
    pub(super) flap_control: Vec<bool>,
    pub(super) pitch_from_shape: Vec<bool>,
    /// The vehicle has no `[gust]` table: the modes' gust rows
    /// ([`super::names::Presence::Gust`]) are not parameters.
    pub(super) no_gust: bool,
    /// `derivatives = "tables"` with a geometry: the planform and flap
    /// layout reach no model (only the trim's induced drag and `flexdyn
    /// aero`), so they are not parameters; nor is `x_ref` unless it is the
    /// centre of gravity of mode-shape accelerometer terms.
    pub(super) tables_geometry: bool,
    pub(super) x_ref_unused: bool,
}

impl DerivedMask {
    /// Whether `path` is derived (or fixed), hence not in the registry.
    pub fn is_derived(&self, path: ParamPath) -> bool {
        use ParamPath::*;
        if self.has_sections && path == Section(0, "y") {
            return true;
        }
        if self.no_gust
            && matches!(path, Mode(..))
            && super::names::coefficient(path)
                .is_some_and(|c| c.presence == super::names::Presence::Gust)
        {
            return true;
        }
        if self.tables_geometry && matches!(path, Section(..) | Flap(..) | Field("geometry.mach")) {
            return true;
        }
        if self.x_ref_unused && path == Field("geometry.x_ref") {
            return true;
        }
        if !self.geometry {
            return false;
        }
        let flap = |j: usize| self.flap_control.get(j).copied().unwrap_or(false);
        // the table rows the aero layer derives ([`Presence::derivable`]);
        // those of a control, or over the controls, only for a flap's
        // control (every longitudinal row of a flap's control; of its
        // lateral table the moments, not the side force)
        let table = || super::names::coefficient(path).is_some_and(|c| c.presence.derivable());
        match path {
            Control(j, f) if f.starts_with(super::names::LATERAL_PREFIX) => flap(j) && table(),
            Control(j, _) => flap(j),
            Mode(i, "pitch_slope") => self.pitch_from_shape.get(i).copied().unwrap_or(false),
            ModeEntry(_, _, j) if super::names::over_controls(path) => table() && flap(j),
            Field(_) | Mode(..) | ModeEntry(..) => table(),
            _ => false,
        }
    }
}

/// One entry of the parameter registry.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Stable dotted name, e.g. `modes[1].CQ_eta[2]`.
    pub name: String,
    pub value: f64,
    /// Unit of the value in the vehicle's unit system.
    pub unit: String,
}
