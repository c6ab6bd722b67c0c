//! Aircraft geometry (the `[geometry]` section and each mode's `shape`):
//! the planform, the flap layout and the mode shapes from which the aero
//! layer ([`crate::aero`]) derives the derivative tables.
//!
//! Coordinates: `x` aft of the root leading edge, `y` to the right (the
//! sections describe the right half-wing; the left half is its mirror
//! image), `z` up, all in the file's length unit.

/// How the aeroelastic derivatives are computed from the geometry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AeroMethod {
    /// Vortex lattice for every input, mode inputs included.
    Vlm,
    /// The seed paper's way (Sec. III.A): rigid and control derivatives and
    /// their loadings from the vortex lattice; mode inputs (`eta`,
    /// `etadot`) by strip theory on the lattice's section lift slopes.
    Strip,
}

impl AeroMethod {
    pub fn name(self) -> &'static str {
        match self {
            AeroMethod::Vlm => "vlm",
            AeroMethod::Strip => "strip",
        }
    }
}

/// Which derivatives the models use when a file has geometry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DerivativeSource {
    /// Derived from the geometry (the tables, if any, are replaced).
    Geometry,
    /// The file's tables (the geometry is kept for `flexdyn aero`).
    Tables,
}

/// One planform station of the right half-wing.
#[derive(Debug, Clone, PartialEq)]
pub struct Section<T> {
    /// Spanwise station (0 at the centerline).
    pub y: T,
    /// Leading-edge position, aft of the root leading edge.
    pub x_le: T,
    /// Local chord.
    pub chord: T,
}

/// Vortex-lattice panel counts per half-wing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Panels {
    pub spanwise: usize,
    pub chordwise: usize,
}

/// Default lattice (README "Geometry": chosen from the convergence study of
/// `tests/aero_convergence.rs` and the benchmark `benches/aero.rs`).
pub const DEFAULT_PANELS: Panels = Panels {
    spanwise: 24,
    chordwise: 8,
};

/// The flap's chord: a fraction of the local chord, or a length.
#[derive(Debug, Clone, PartialEq)]
pub enum FlapChord<T> {
    /// Hinge at `(1 - fraction)` of the local chord.
    Fraction(T),
    /// Hinge this far ahead of the local trailing edge (file length unit).
    Length(T),
}

/// A symmetric flap pair (right flap on `[y_in, y_out]`, left flap its
/// mirror image), trailing edge down positive.
#[derive(Debug, Clone, PartialEq)]
pub struct Flap<T> {
    /// The control this flap pair defines.
    pub control: String,
    pub y_in: T,
    pub y_out: T,
    pub chord: FlapChord<T>,
}

/// Free-vibration mode shape along a reference axis, per unit `eta`.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeShape<T> {
    /// Stations, strictly increasing. All `>= 0`: a symmetric mode given on
    /// the right half-wing (mirrored); otherwise the whole span.
    pub y: Vec<f64>,
    /// Axis position (aft of the root leading edge) at each station.
    pub x_axis: Vec<T>,
    /// Displacement of the axis, up positive (length per unit eta).
    pub plunge: Vec<T>,
    /// Section rotation about the axis, leading edge up positive (rad per
    /// unit eta).
    pub twist: Vec<T>,
    /// The file gave no `pitch_slope`: it follows from the shape (the twist
    /// at the centerline).
    pub pitch_from_shape: bool,
}

impl<T> ModeShape<T> {
    /// Whether the shape is given on the right half-wing only (mirrored).
    pub fn is_half_span(&self) -> bool {
        self.y.first().is_some_and(|y| *y >= 0.0)
    }
}

/// The `[geometry]` section.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry<T> {
    pub method: AeroMethod,
    pub derivatives: DerivativeSource,
    /// Moment reference (the cg), aft of the root leading edge.
    pub x_ref: T,
    /// Freestream Mach number for the Prandtl-Glauert correction (0: none).
    pub mach: T,
    /// Right half-wing stations, root (y = 0) to tip.
    pub sections: Vec<Section<T>>,
    pub panels: Panels,
    pub flaps: Vec<Flap<T>>,
}

impl<T: Clone> Geometry<T> {
    /// Semi-span (the last section's `y`).
    pub fn semi_span(&self) -> Option<&T> {
        self.sections.last().map(|s| &s.y)
    }
}

/// Largest lattice (panels per half-wing) a file may ask for: the dense
/// influence matrices grow with its square (two of 4000^2 f64 = 256 MB).
pub const MAX_PANELS: usize = 4000;

/// Check a geometry's values (as the f64 parts of `T`): the offending
/// dotted path and what was expected. Used on load and by the aero layer,
/// so a perturbed or optimized layout is checked too.
/// Flaps of a file may not overlap along the span (two trailing-edge flaps
/// cannot share a stretch of the trailing edge), except the same surface
/// listed twice (equal edges and chord: its symmetric and antisymmetric
/// controls in a six-DOF file). Checked on load only: a design study's
/// iterates are kept apart by its own layout rules.
pub fn check_overlaps<T: crate::Scalar>(g: &Geometry<T>) -> Result<(), (String, String)> {
    for (k, f) in g.flaps.iter().enumerate() {
        for (j, e) in g.flaps.iter().enumerate().take(k) {
            let (a0, a1) = (f.y_in.re(), f.y_out.re());
            let (b0, b1) = (e.y_in.re(), e.y_out.re());
            let chord = |c: &FlapChord<T>| match c {
                FlapChord::Fraction(x) => (0, x.re()),
                FlapChord::Length(x) => (1, x.re()),
            };
            let same_surface = a0 == b0 && a1 == b1 && chord(&f.chord) == chord(&e.chord);
            let overlap = a0.max(b0) < a1.min(b1);
            if overlap && !same_surface {
                return Err((
                    format!("geometry.flaps[{k}].y_in"),
                    format!(
                        "flap {k} (`{}`, y {a0} to {a1}) overlaps flap {j} (`{}`, y {b0} to {b1}): \
                         flaps may share an edge, not a stretch of the span",
                        crate::fmt::printable(&f.control, 40),
                        crate::fmt::printable(&e.control, 40)
                    ),
                ));
            }
        }
    }
    Ok(())
}

pub fn check<T: crate::Scalar>(
    g: &Geometry<T>,
    shapes: &[Option<&ModeShape<T>>],
) -> Result<(), (String, String)> {
    let fail = |path: String, msg: String| Err((path, msg));
    let n = g.sections.len();
    if n < 2 {
        return fail(
            "geometry.sections".into(),
            format!("expected at least 2 stations (root and tip), found {n}"),
        );
    }
    if !(0.0..=0.8).contains(&g.mach.re()) {
        return fail(
            "geometry.mach".into(),
            format!(
                "expected a Mach number in [0, 0.8] (Prandtl-Glauert), found {}",
                g.mach.re()
            ),
        );
    }
    if !g.x_ref.re().is_finite() {
        return fail("geometry.x_ref".into(), "expected a finite number".into());
    }
    for (k, s) in g.sections.iter().enumerate() {
        for (name, v) in [("y", &s.y), ("x_le", &s.x_le), ("chord", &s.chord)] {
            if !v.re().is_finite() {
                return fail(
                    format!("geometry.sections[{k}].{name}"),
                    format!("expected a finite number, found {}", v.re()),
                );
            }
        }
        if s.chord.re() <= 0.0 {
            return fail(
                format!("geometry.sections[{k}].chord"),
                format!("expected a positive chord, found {}", s.chord.re()),
            );
        }
    }
    if g.sections[0].y.re() != 0.0 {
        return fail(
            "geometry.sections[0].y".into(),
            format!(
                "the first station must be the root, y = 0 (found {})",
                g.sections[0].y.re()
            ),
        );
    }
    for k in 1..n {
        let (a, b) = (g.sections[k - 1].y.re(), g.sections[k].y.re());
        if b <= a {
            return fail(
                format!("geometry.sections[{k}].y"),
                format!("stations must be strictly increasing in y: {b} follows {a}"),
            );
        }
    }
    let p = g.panels;
    if p.spanwise < n - 1 {
        return fail(
            "geometry.panels.spanwise".into(),
            format!(
                "expected at least one strip per planform segment ({}), found {}",
                n - 1,
                p.spanwise
            ),
        );
    }
    if p.chordwise == 0 {
        return fail(
            "geometry.panels.chordwise".into(),
            "expected at least 1".into(),
        );
    }
    if p.spanwise * p.chordwise > MAX_PANELS {
        return fail(
            "geometry.panels".into(),
            format!(
                "spanwise x chordwise = {} exceeds the limit of {MAX_PANELS} panels per half-wing",
                p.spanwise * p.chordwise
            ),
        );
    }
    let tip = g.sections[n - 1].y.re();
    for (k, f) in g.flaps.iter().enumerate() {
        let path = |field: &str| format!("geometry.flaps[{k}].{field}");
        if f.control.trim().is_empty() {
            return fail(path("control"), "must not be empty".into());
        }
        let (yi, yo) = (f.y_in.re(), f.y_out.re());
        if !(yi.is_finite() && yi >= 0.0) {
            return fail(
                path("y_in"),
                format!("expected a station on the right half-wing (>= 0), found {yi}"),
            );
        }
        if !(yo.is_finite() && yo > yi) {
            return fail(
                path("y_out"),
                format!("expected y_out > y_in = {yi}, found {yo}"),
            );
        }
        if yo > tip {
            return fail(
                path("y_out"),
                format!("the flap must lie inside the span: y_out = {yo} > semi-span {tip}"),
            );
        }
        match &f.chord {
            FlapChord::Fraction(c) => {
                let c = c.re();
                if !(c > 0.0 && c < 1.0) {
                    return fail(
                        path("chord_fraction"),
                        format!("expected a fraction in (0, 1), found {c}"),
                    );
                }
            }
            FlapChord::Length(c) => {
                let c = c.re();
                // the smallest local chord over the flap span (chords are
                // linear between stations: check the ends and the stations)
                let mut smallest = f64::INFINITY;
                for y in [yi, yo].into_iter().chain(
                    g.sections
                        .iter()
                        .map(|s| s.y.re())
                        .filter(|y| *y > yi && *y < yo),
                ) {
                    smallest = smallest.min(chord_at(g, y));
                }
                if !(c > 0.0 && c < smallest) {
                    return fail(
                        path("chord"),
                        format!(
                            "expected a flap chord in (0, {smallest}) (the smallest local chord over the flap), found {c}"
                        ),
                    );
                }
            }
        }
    }
    for (i, sh) in shapes.iter().enumerate() {
        let Some(sh) = sh else { continue };
        let path = |field: &str| format!("modes[{i}].shape.{field}");
        let m = sh.y.len();
        if m < 2 {
            return fail(
                path("y"),
                format!("expected at least 2 stations, found {m}"),
            );
        }
        for (name, len) in [
            ("x_axis", sh.x_axis.len()),
            ("plunge", sh.plunge.len()),
            ("twist", sh.twist.len()),
        ] {
            if len != m {
                return fail(
                    path(name),
                    format!("expected {m} values (one per shape.y station), found {len}"),
                );
            }
        }
        for k in 0..m {
            for (name, v) in [
                ("y", sh.y[k]),
                ("x_axis", sh.x_axis[k].re()),
                ("plunge", sh.plunge[k].re()),
                ("twist", sh.twist[k].re()),
            ] {
                if !v.is_finite() {
                    return fail(
                        format!("modes[{i}].shape.{name}[{k}]"),
                        format!("expected a finite number, found {v}"),
                    );
                }
            }
            if k > 0 && sh.y[k] <= sh.y[k - 1] {
                return fail(
                    format!("modes[{i}].shape.y[{k}]"),
                    format!(
                        "stations must be strictly increasing: {} follows {}",
                        sh.y[k],
                        sh.y[k - 1]
                    ),
                );
            }
        }
    }
    Ok(())
}

/// Local chord at station `y` (f64 parts; linear between stations).
fn chord_at<T: crate::Scalar>(g: &Geometry<T>, y: f64) -> f64 {
    let s = &g.sections;
    for w in s.windows(2) {
        let (a, b) = (w[0].y.re(), w[1].y.re());
        if y <= b {
            let t = ((y - a) / (b - a)).clamp(0.0, 1.0);
            return w[0].chord.re() * (1.0 - t) + w[1].chord.re() * t;
        }
    }
    s.last().map_or(0.0, |l| l.chord.re())
}

/// Piecewise-linear interpolation of `v` over the stations `ys` at `y`,
/// constant beyond the ends (a mode shape's value at a station).
pub fn interpolate<T: crate::Scalar>(ys: &[f64], v: &[T], y: &T) -> T {
    let n = ys.len();
    let yr = y.re();
    if yr <= ys[0] {
        return v[0].clone();
    }
    if yr >= ys[n - 1] {
        return v[n - 1].clone();
    }
    let k = ys.windows(2).position(|w| yr <= w[1]).unwrap_or(n - 2);
    let t = (y.clone() - ys[k]) / (ys[k + 1] - ys[k]);
    v[k].clone() + (v[k + 1].clone() - v[k].clone()) * t
}
