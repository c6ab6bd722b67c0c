//! Aircraft inputs: the [`Vehicle`] type (generic over the scalar), its file
//! format, the ISA atmosphere, units and the parameter registry.
//!
//! Every differentiable number of a vehicle has a stable dotted name
//! (`modes[0].frequency_hz`, `controls[3].CL`, `mass.iyy`, ...), given by
//! [`Vehicle::map_named`], the one place that walks all of them. Sensitivity
//! reports, design variables and dual seeding all go through it.

pub mod atmosphere;
pub mod feedback;
pub mod file;
mod file_geometry;
pub mod geometry;
pub mod input;
pub mod loads;
pub mod names;
mod param_path;
mod parse;
pub mod plausible;
pub mod units;
pub mod write;

pub use feedback::Feedback;
pub use file::{load_tabulated, parse_tabulated, FileFormat, InputError, Tabulated};
pub use geometry::{
    AeroMethod, DerivativeSource, Flap, FlapChord, Geometry, ModeShape, Panels, Section,
};
pub use param_path::{DerivedMask, Param, ParamPath};
pub use units::{RateConvention, Units};

use crate::Scalar;

/// Reference geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference<T> {
    /// Wing reference area S.
    pub area: T,
    /// Mean aerodynamic chord cbar.
    pub chord: T,
    /// Span b.
    pub span: T,
}

/// How the file gives the vehicle's mass.
#[derive(Debug, Clone, PartialEq)]
pub enum MassSpec<T> {
    Weight(T),
    Mass(T),
}

/// Mass properties.
#[derive(Debug, Clone, PartialEq)]
pub struct MassProps<T> {
    pub mass: MassSpec<T>,
    /// Pitch moment of inertia Iyy.
    pub iyy: T,
    /// The centre of gravity, aft of the root leading edge (the mode
    /// shapes' frame), file length unit; optional (accelerometers on a
    /// flexible aircraft need it, or `geometry.x_ref`). Not a parameter.
    pub x_cg: Option<f64>,
}

/// One accelerometer output `nz(x=..,y=..)` (or the mean-axis `nz_cg`) of the models
/// ([`crate::model::accelerometer`]): its output name and its point.
#[derive(Debug, Clone, PartialEq)]
pub struct Accelerometer {
    /// The output name, as written (`nz(x=1.5,y=0)`).
    pub name: String,
    /// Aft of the centre of gravity, file length unit.
    pub x: f64,
    /// To the right, file length unit.
    pub y: f64,
    /// `nz_cg`: the acceleration of the mean axes' origin (the centre of
    /// gravity), without any modal displacement term.
    pub mean_axis: bool,
}

/// The output name of the mean-axis load factor.
pub const NZ_CG: &str = "nz_cg";

impl Accelerometer {
    /// The accelerometer an output name asks for: `None` when the name is
    /// not of the form `nz(..)`, the reason when it is but does not read as
    /// `nz(x=<number>,y=<number>)`.
    pub fn parse(name: &str) -> Option<Result<Accelerometer, String>> {
        if name.trim() == NZ_CG {
            return Some(Ok(Accelerometer {
                name: NZ_CG.to_string(),
                x: 0.0,
                y: 0.0,
                mean_axis: true,
            }));
        }
        let inner = name.trim().strip_prefix("nz(")?.strip_suffix(')');
        let bad = || {
            Err(
                "expected nz(x=<length>,y=<length>): x aft of the centre of gravity, y to the \
                 right, in the file's length unit"
                    .to_string(),
            )
        };
        let Some(inner) = inner else {
            return Some(bad());
        };
        let (mut x, mut y) = (None, None);
        for part in inner.split(',') {
            let Some((key, value)) = part.split_once('=') else {
                return Some(bad());
            };
            let Ok(v) = value.trim().parse::<f64>() else {
                return Some(bad());
            };
            if !v.is_finite() {
                return Some(bad());
            }
            match key.trim() {
                "x" if x.is_none() => x = Some(v),
                "y" if y.is_none() => y = Some(v),
                _ => return Some(bad()),
            }
        }
        match (x, y) {
            (Some(x), Some(y)) => Some(Ok(Accelerometer {
                name: name.to_string(),
                x,
                y,
                mean_axis: false,
            })),
            _ => Some(bad()),
        }
    }
}

/// How the file gives the air density.
#[derive(Debug, Clone, PartialEq)]
pub enum Air<T> {
    /// ISA altitude (ft or m).
    Altitude(T),
    /// Density (slug/ft^3 or kg/m^3).
    Density(T),
}

/// Flight condition: level flight, stability axes, Theta0 = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Flight<T> {
    pub speed: T,
    pub air: Air<T>,
    /// Gravity in the file's acceleration unit, when the file sets it
    /// (`flight.gravity`; else the unit system's standard gravity).
    pub gravity: Option<f64>,
}

/// The axes of a six-DOF model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Axes {
    /// Stability axes (x along the trim velocity; states `u, alpha`): the
    /// longitudinal block is exactly the longitudinal model's.
    #[default]
    Stability,
    /// Body axes at a trim angle of attack `alpha0` (states `u, w`;
    /// `U0 = V cos alpha0`, `W0 = V sin alpha0`); the file's `CL`, `CD`
    /// are then the body-axis `-C_Z`, `-C_X`.
    Body,
}

/// How a control moves (six-DOF files): a symmetric pair (longitudinal
/// derivatives only), an antisymmetric pair (lateral derivatives only) or
/// one surface (both).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Symmetry {
    #[default]
    Symmetric,
    Antisymmetric,
    /// One surface, or any control whose derivatives are both longitudinal
    /// and lateral.
    Single,
}

/// The declared symmetry of an elastic mode (six-DOF files; optional).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModeSymmetry {
    /// Symmetric about the plane of symmetry: no lateral coefficients.
    Symmetric,
    /// Antisymmetric: no longitudinal aerodynamic coefficients.
    Antisymmetric,
}

/// The six-degree-of-freedom part of a vehicle (`[six_dof]`, the roll and
/// yaw inertias of `[mass]` and `[lateral]`): with it the models carry the
/// lateral-directional states `beta, phi, p, r` (paper Eqs. 5-17).
#[derive(Debug, Clone, PartialEq)]
pub struct SixDof<T> {
    pub axes: Axes,
    /// Trim angle of attack, degrees (body axes; 0 in stability axes).
    pub alpha0_deg: T,
    /// Reference pitch attitude `Theta0`, degrees.
    pub theta0_deg: T,
    /// The altitude state `h` (adds a zero eigenvalue).
    pub altitude: bool,
    /// The heading state `psi` (adds a zero eigenvalue).
    pub heading: bool,
    pub ixx: T,
    pub izz: T,
    pub ixz: T,
    pub lateral: Lateral<T>,
}

macro_rules! lateral_struct {
    ($name:ident, $(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        #[derive(Debug, Clone, PartialEq)]
        pub struct $name<T> {
            $(#[doc = concat!("`", stringify!($key), "`: ", $doc, ".")] pub $field: T,)*
        }

        impl<T> $name<T> {
            pub fn coefficients(&self) -> Vec<&T> {
                vec![$(&self.$field),*]
            }

            /// The same table with every value mapped; `path` makes the
            /// registry path of a key.
            fn map_keys<U>(
                &self,
                path: &mut impl FnMut(&'static str) -> ParamPath,
                f: &mut impl FnMut(ParamPath, &T) -> U,
            ) -> $name<U> {
                $name {
                    $($field: f(path(stringify!($key)), &self.$field),)*
                }
            }
        }

        impl<T: Scalar> $name<T> {
            /// Every coefficient zero.
            pub fn zero() -> Self {
                $name { $($field: T::zero(),)* }
            }
        }
    };
}
macro_rules! lateral_rigid_struct {
    ($($row:tt),* $(,)?) => { lateral_struct!(Lateral, $($row),*); };
}
macro_rules! lateral_control_struct {
    ($($row:tt),* $(,)?) => { lateral_struct!(ControlLateral, $($row),*); };
}
macro_rules! lateral_mode_struct {
    ($($row:tt),* $(,)?) => { lateral_struct!(ModeLateral, $($row),*); };
}
names::lateral_table!(lateral_rigid_struct);
names::control_lateral_table!(lateral_control_struct);
names::mode_lateral_table!(lateral_mode_struct);

/// The registry path of `modes[i].lateral.<key>`.
fn mode_lateral_path(i: usize) -> impl FnMut(&'static str) -> ParamPath {
    move |key| ParamPath::Mode(i, names::lateral_field(key))
}

macro_rules! rigid_struct {
    ($(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        /// Rigid non-dimensional stability derivatives, per rad; rate
        /// derivatives per `q cbar / 2V` (paper Table 1). The fields are the
        /// rows of [`names::RIGID`].
        #[derive(Debug, Clone, PartialEq)]
        pub struct Rigid<T> {
            $(#[doc = concat!("`", stringify!($key), "`: ", $doc, ".")] pub $field: T,)*
        }

        impl<T> Rigid<T> {
            /// The coefficients in the order of [`names::RIGID`].
            pub fn coefficients(&self) -> Vec<&T> {
                vec![$(&self.$field),*]
            }

            /// Map every coefficient with its registry path, in table order.
            fn map_fields<U>(&self, f: &mut impl FnMut(ParamPath, &T) -> U) -> Rigid<U> {
                Rigid {
                    $($field: f(ParamPath::Field(concat!("rigid.", stringify!($key))), &self.$field),)*
                }
            }
        }
    };
}
names::rigid_table!(rigid_struct);

macro_rules! control_struct {
    ($(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?) => {
        /// One (symmetric) control input: derivatives per rad of deflection
        /// (the rows of [`names::CONTROL`]).
        #[derive(Debug, Clone, PartialEq)]
        pub struct Control<T> {
            pub name: String,
            pub description: Option<String>,
            $(#[doc = concat!("`", stringify!($key), "`: ", $doc, ".")] pub $field: T,)*
            /// Deflection limits in degrees (trim and blending; not registry
            /// parameters: they are bounds, not model inputs).
            pub min_deg: f64,
            pub max_deg: f64,
            /// How the control moves (six-DOF files; symmetric otherwise).
            pub symmetry: Symmetry,
            /// Its lateral derivatives (six-DOF files only).
            pub lateral: Option<ControlLateral<T>>,
        }

        impl<T> Control<T> {
            /// The coefficients in the order of [`names::CONTROL`].
            pub fn coefficients(&self) -> Vec<&T> {
                vec![$(&self.$field),*]
            }

            /// Map every coefficient of control `j` with its registry path.
            fn map_fields<U>(&self, j: usize, f: &mut impl FnMut(ParamPath, &T) -> U) -> Control<U> {
                self.map_at(&mut |field| ParamPath::Control(j, field), f)
            }

            /// Map every coefficient with the registry path `path(field)`
            /// (`field` the key, or `lateral.<key>` for a lateral row).
            fn map_at<U>(
                &self,
                path: &mut impl FnMut(&'static str) -> ParamPath,
                f: &mut impl FnMut(ParamPath, &T) -> U,
            ) -> Control<U> {
                Control {
                    name: self.name.clone(),
                    description: self.description.clone(),
                    $($field: f(path(stringify!($key)), &self.$field),)*
                    min_deg: self.min_deg,
                    max_deg: self.max_deg,
                    symmetry: self.symmetry,
                    lateral: self
                        .lateral
                        .as_ref()
                        .map(|l| l.map_keys(&mut |key| path(names::lateral_field(key)), f)),
                }
            }
        }
    };
}
names::control_table!(control_struct);

/// Default deflection limits, deg (README "Aircraft file").
pub const DEFAULT_MIN_DEG: f64 = -20.0;
pub const DEFAULT_MAX_DEG: f64 = 20.0;

macro_rules! mode_struct {
    (
        [$(($field:ident, $key:ident, $unit:ident, $presence:ident, $reach:ident, $doc:literal)),* $(,)?]
        [$(($afield:ident, $akey:ident, $over:ident, $aunit:ident, $apresence:ident, $areach:ident, $adoc:literal)),* $(,)?]
    ) => {
        /// One elastic mode with its aeroelastic derivatives (paper Table 1,
        /// Table C): the rows of [`names::MODE`] and [`names::MODE_ARRAYS`].
        #[derive(Debug, Clone, PartialEq)]
        pub struct Mode<T> {
            pub name: String,
            $(#[doc = concat!("`", stringify!($key), "`: ", $doc, ".")] pub $field: T,)*
            $(#[doc = concat!("`", stringify!($akey), "[j]`: ", $adoc, ".")] pub $afield: Vec<T>,)*
            /// Pitch rotation of the mode at the centerbody sensor, rad per unit eta.
            pub pitch_slope: Option<T>,
            /// Mode shape along the reference axis (for the aero layer).
            pub shape: Option<ModeShape<T>>,
            /// The declared symmetry (six-DOF files; optional).
            pub symmetry: Option<ModeSymmetry>,
            /// Its lateral coefficients (six-DOF files only).
            pub lateral: Option<ModeLateral<T>>,
        }

        impl<T: Clone> Mode<T> {
            /// The scalar coefficients in the order of [`names::MODE`].
            pub fn coefficients(&self) -> Vec<&T> {
                vec![$(&self.$field),*]
            }

            /// The array coefficients in the order of [`names::MODE_ARRAYS`].
            pub fn arrays(&self) -> Vec<&[T]> {
                vec![$(&self.$afield[..]),*]
            }

            /// Map every coefficient of mode `i` with its registry path, in
            /// table order, then the pitch slope and the shape.
            fn map_fields<U>(&self, i: usize, f: &mut impl FnMut(ParamPath, &T) -> U) -> Mode<U> {
                Mode {
                    name: self.name.clone(),
                    $($field: f(ParamPath::Mode(i, stringify!($key)), &self.$field),)*
                    $($afield: self
                        .$afield
                        .iter()
                        .enumerate()
                        .map(|(j, x)| f(ParamPath::ModeEntry(i, stringify!($akey), j), x))
                        .collect(),)*
                    pitch_slope: self
                        .pitch_slope
                        .as_ref()
                        .map(|p| f(ParamPath::Mode(i, "pitch_slope"), p)),
                    symmetry: self.symmetry,
                    lateral: self
                        .lateral
                        .as_ref()
                        .map(|l| l.map_keys(&mut mode_lateral_path(i), f)),
                    shape: self.shape.as_ref().map(|sh| {
                        let mut arr = |field: &'static str, v: &[T]| -> Vec<U> {
                            v.iter()
                                .enumerate()
                                .map(|(k, x)| f(ParamPath::Shape(i, field, k), x))
                                .collect()
                        };
                        ModeShape {
                            y: sh.y.clone(),
                            x_axis: arr("x_axis", &sh.x_axis),
                            plunge: arr("plunge", &sh.plunge),
                            twist: arr("twist", &sh.twist),
                            pitch_from_shape: sh.pitch_from_shape,
                        }
                    }),
                }
            }
        }
    };
}
names::mode_table!(mode_struct);

/// A flexible aircraft described by non-dimensional stability and
/// aeroelastic derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle<T> {
    pub name: String,
    pub units: Units,
    pub elastic_rates: RateConvention,
    pub reference: Reference<T>,
    pub mass: MassProps<T>,
    pub flight: Flight<T>,
    pub rigid: Rigid<T>,
    pub controls: Vec<Control<T>>,
    pub modes: Vec<Mode<T>>,
    /// Planform, flap layout and lattice (`[geometry]`), if the file has one.
    pub geometry: Option<Geometry<T>>,
    /// Static output feedback loops (`[[feedback]]`): when present, every
    /// model is the closed loop ([`crate::model::feedback`]).
    pub feedback: Vec<Feedback<T>>,
    /// The six-DOF part (`[six_dof]`); `None`: the longitudinal models.
    pub six_dof: Option<SixDof<T>>,
    /// The coefficients of the gust input [`GUST_INPUT`] (`[gust]`, per rad
    /// of gust angle `w_gust / V`, with the modes' `CQ_gust`), which replace
    /// its default column; `None`: the default (the aerodynamic part of
    /// the angle-of-attack column, [`crate::model::gust`]).
    pub gust: Option<Control<T>>,
    /// Accelerometer outputs the models carry (asked for by output name,
    /// [`crate::model::accelerometer::with_requested`]; none from a file).
    pub accelerometers: Vec<Accelerometer>,
    /// Station loads by the mode-displacement method (`[[loads]]`): outputs
    /// of the elastic and SEA models ([`crate::model::loads`]).
    pub loads: Vec<StationLoad>,
}

/// One `[[loads]]` station: a load (bending moment, torque, shear) by the
/// mode-displacement method, `L = sum_i per_mode[i] eta_i`.
#[derive(Debug, Clone, PartialEq)]
pub struct StationLoad {
    /// The output name.
    pub name: String,
    pub description: Option<String>,
    /// Unit label of the load (free text, e.g. `ft lbf`).
    pub unit: String,
    /// Load per unit modal displacement, one per mode (from the structural
    /// model: the station's internal load in mode `i` at `eta_i = 1`).
    pub per_mode: Vec<f64>,
}

/// The name of the vertical gust input of every model: a gust velocity in
/// the file's speed unit, positive for an upward gust (it acts as a
/// positive `w`).
pub const GUST_INPUT: &str = "w_gust";

impl<T: Clone> Vehicle<T> {
    /// Map every differentiable number, with its dotted name, to a new
    /// scalar type. The one walk over all parameters (the registry).
    pub fn map_named<U>(&self, f: &mut impl FnMut(&str, &T) -> U) -> Vehicle<U> {
        self.map_fields(&mut |path, x| f(&path.to_string(), x))
    }

    /// Map every differentiable number to a new scalar type, with its
    /// [`ParamPath`] (the registry walk of [`Vehicle::map_named`] without
    /// formatting the names: what dual seeding uses).
    pub fn map_fields<U>(&self, f: &mut impl FnMut(ParamPath, &T) -> U) -> Vehicle<U> {
        use ParamPath::Field as F;
        let r = &self.reference;
        let reference = Reference {
            area: f(F("reference.area"), &r.area),
            chord: f(F("reference.chord"), &r.chord),
            span: f(F("reference.span"), &r.span),
        };
        let mass = MassProps {
            mass: match &self.mass.mass {
                MassSpec::Weight(w) => MassSpec::Weight(f(F("mass.weight"), w)),
                MassSpec::Mass(m) => MassSpec::Mass(f(F("mass.mass"), m)),
            },
            iyy: f(F("mass.iyy"), &self.mass.iyy),
            x_cg: self.mass.x_cg,
        };
        let flight = Flight {
            speed: f(F("flight.speed"), &self.flight.speed),
            air: match &self.flight.air {
                Air::Altitude(h) => Air::Altitude(f(F("flight.altitude"), h)),
                Air::Density(d) => Air::Density(f(F("flight.density"), d)),
            },
            gravity: self.flight.gravity,
        };
        // six-DOF parameters: after the flight condition, before [rigid]
        let six_dof = self.six_dof.as_ref().map(|sd| SixDof {
            axes: sd.axes,
            alpha0_deg: f(F("six_dof.alpha0_deg"), &sd.alpha0_deg),
            theta0_deg: f(F("six_dof.theta0_deg"), &sd.theta0_deg),
            altitude: sd.altitude,
            heading: sd.heading,
            ixx: f(F("mass.ixx"), &sd.ixx),
            izz: f(F("mass.izz"), &sd.izz),
            ixz: f(F("mass.ixz"), &sd.ixz),
            lateral: sd.lateral.map_keys(&mut names::lateral_path, f),
        });
        let rigid = self.rigid.map_fields(f);
        let controls = self
            .controls
            .iter()
            .enumerate()
            .map(|(j, c)| c.map_fields(j, f))
            .collect();
        let modes = self
            .modes
            .iter()
            .enumerate()
            .map(|(i, m)| m.map_fields(i, f))
            .collect();
        let gust = self
            .gust
            .as_ref()
            .map(|g| g.map_at(&mut ParamPath::Gust, f));
        let geometry = self.geometry.as_ref().map(|g| Geometry {
            method: g.method,
            derivatives: g.derivatives,
            x_ref: f(F("geometry.x_ref"), &g.x_ref),
            mach: f(F("geometry.mach"), &g.mach),
            sections: g
                .sections
                .iter()
                .enumerate()
                .map(|(k, s)| Section {
                    y: f(ParamPath::Section(k, "y"), &s.y),
                    x_le: f(ParamPath::Section(k, "x_le"), &s.x_le),
                    chord: f(ParamPath::Section(k, "chord"), &s.chord),
                })
                .collect(),
            panels: g.panels,
            flaps: g
                .flaps
                .iter()
                .enumerate()
                .map(|(k, fl)| Flap {
                    control: fl.control.clone(),
                    y_in: f(ParamPath::Flap(k, "y_in"), &fl.y_in),
                    y_out: f(ParamPath::Flap(k, "y_out"), &fl.y_out),
                    chord: match &fl.chord {
                        FlapChord::Fraction(c) => {
                            FlapChord::Fraction(f(ParamPath::Flap(k, "chord_fraction"), c))
                        }
                        FlapChord::Length(c) => {
                            FlapChord::Length(f(ParamPath::Flap(k, "chord"), c))
                        }
                    },
                })
                .collect(),
        });
        let feedback = self
            .feedback
            .iter()
            .enumerate()
            .map(|(l, fb)| Feedback {
                output: fb.output.clone(),
                controls: fb.controls.clone(),
                control_names: fb.control_names.clone(),
                blend: fb
                    .blend
                    .iter()
                    .enumerate()
                    .map(|(k, b)| f(ParamPath::FeedbackEntry(l, "blend", k), b))
                    .collect(),
                gain: f(ParamPath::Feedback(l, "gain"), &fb.gain),
            })
            .collect();
        Vehicle {
            name: self.name.clone(),
            units: self.units,
            elastic_rates: self.elastic_rates,
            reference,
            mass,
            flight,
            rigid,
            controls,
            modes,
            geometry,
            feedback,
            six_dof,
            gust,
            accelerometers: self.accelerometers.clone(),
            loads: self.loads.clone(),
        }
    }

    /// Which registry paths are derived from the geometry (or fixed), and
    /// so are not free inputs: [`Vehicle::params`], [`Vehicle::param_paths`]
    /// and [`Vehicle::lift`] skip them (lifted as constants; the aero layer
    /// recomputes them from the lifted geometry).
    pub fn derived_mask(&self) -> DerivedMask {
        let Some(g) = &self.geometry else {
            return DerivedMask {
                no_gust: self.gust.is_none(),
                ..DerivedMask::default()
            };
        };
        let tables = g.derivatives == DerivativeSource::Tables;
        DerivedMask {
            no_gust: self.gust.is_none(),
            tables_geometry: tables,
            x_ref_unused: tables
                && (self.mass.x_cg.is_some() || self.modes.iter().all(|m| m.shape.is_none())),
            geometry: g.derivatives == DerivativeSource::Geometry,
            has_sections: !g.sections.is_empty(),
            flap_control: self
                .controls
                .iter()
                .map(|c| g.flaps.iter().any(|f| f.control == c.name))
                .collect(),
            pitch_from_shape: self
                .modes
                .iter()
                .map(|m| m.shape.as_ref().is_some_and(|s| s.pitch_from_shape))
                .collect(),
        }
    }

    /// Whether the vehicle's models use geometry-derived derivatives.
    pub fn derives_from_geometry(&self) -> bool {
        self.geometry
            .as_ref()
            .is_some_and(|g| g.derivatives == DerivativeSource::Geometry)
    }

    /// Number of elastic modes.
    pub fn n_modes(&self) -> usize {
        self.modes.len()
    }
    /// Number of control inputs.
    pub fn n_controls(&self) -> usize {
        self.controls.len()
    }
    /// Index of a control by name (or by 1-based number `"3"`).
    pub fn control_index(&self, name: &str) -> Option<usize> {
        self.controls
            .iter()
            .position(|c| c.name == name)
            .or_else(|| match name.parse::<usize>() {
                Ok(k) if k >= 1 && k <= self.controls.len() => Some(k - 1),
                _ => None,
            })
    }
}

impl Vehicle<f64> {
    /// The parameter registry: every differentiable number with its name,
    /// value and unit, in a stable order.
    pub fn params(&self) -> Vec<Param> {
        let units = self.units;
        let mask = self.derived_mask();
        let mut out = Vec::new();
        self.map_fields(&mut |path, v| {
            if mask.is_derived(path) {
                return;
            }
            let name = path.name();
            out.push(Param {
                unit: names::unit_of(path.field(), units, self.elastic_rates),
                name,
                value: *v,
            });
        });
        out
    }

    /// The registry's paths and values, in [`Vehicle::params`] order, without
    /// formatting names or units (cheap: what gradient evaluation uses).
    pub fn param_paths(&self) -> Vec<(ParamPath, f64)> {
        let mask = self.derived_mask();
        let mut out = Vec::with_capacity(64);
        self.map_fields(&mut |path, v| {
            if !mask.is_derived(path) {
                out.push((path, *v))
            }
        });
        out
    }

    /// Lift to scalar type `T`, each parameter through `seed(index, name,
    /// value)` where `index` is its position in [`Vehicle::params`]. Derived
    /// numbers ([`Vehicle::derived_mask`]) are lifted as constants: call
    /// [`crate::aero::derive`] on the result to recompute them in `T`.
    pub fn lift<T: Scalar>(&self, seed: &mut impl FnMut(usize, ParamPath, f64) -> T) -> Vehicle<T> {
        let mask = self.derived_mask();
        let mut k = 0;
        self.map_fields(&mut |path, v| {
            if mask.is_derived(path) {
                return T::cst(*v);
            }
            let t = seed(k, path, *v);
            k += 1;
            t
        })
    }

    /// Lift to `T` with no derivative parts.
    pub fn constant<T: Scalar>(&self) -> Vehicle<T> {
        self.map_fields(&mut |_, v| T::cst(*v))
    }

    /// A copy with one named parameter replaced; `None` if no such name
    /// (or the name is a derived number). The derived numbers are not
    /// recomputed here: geometry-derived vehicles need
    /// [`crate::aero::derive`] after this.
    pub fn with_param(&self, name: &str, value: f64) -> Option<Vehicle<f64>> {
        let mask = self.derived_mask();
        let mut found = false;
        let v = self.map_fields(&mut |path, v| {
            if !mask.is_derived(path) && path == name {
                found = true;
                value
            } else {
                *v
            }
        });
        found.then_some(v)
    }

    /// Value of one named parameter.
    pub fn param(&self, name: &str) -> Option<f64> {
        self.params()
            .into_iter()
            .find(|p| p.name == name)
            .map(|p| p.value)
    }
}

impl<T> Vehicle<T> {
    /// Gravity in the file's unit: `flight.gravity` when the file sets it,
    /// else the unit system's standard gravity.
    pub fn gravity(&self) -> f64 {
        self.flight.gravity.unwrap_or_else(|| self.units.gravity())
    }
    /// Whether the models are six-DOF (`[six_dof]`).
    pub fn is_six_dof(&self) -> bool {
        self.six_dof.is_some()
    }

    /// Turn off the six-DOF altitude and heading states: pure integrators
    /// (their columns of `A` are zero), each adding one structurally zero
    /// eigenvalue and changing no other. Flutter sweeps, crossings and KS
    /// aggregates use the model without them, so that a zero that round-off
    /// puts at +-1e-16 is never reported as a crossing.
    pub fn drop_neutral_states(&mut self) {
        if let Some(sd) = &mut self.six_dof {
            sd.altitude = false;
            sd.heading = false;
        }
    }
}

impl<T: Scalar> Vehicle<T> {
    /// The centre of gravity in the mode shapes' frame (aft of the root
    /// leading edge): `mass.x_cg`, else the moment reference
    /// `geometry.x_ref`, else unknown.
    pub fn x_cg(&self) -> Option<T> {
        match (&self.mass.x_cg, &self.geometry) {
            (Some(x), _) => Some(T::cst(*x)),
            (None, Some(g)) => Some(g.x_ref.clone()),
            (None, None) => None,
        }
    }
    /// Vehicle mass.
    pub fn mass(&self) -> T {
        match &self.mass.mass {
            MassSpec::Mass(m) => m.clone(),
            MassSpec::Weight(w) => w.clone() / self.gravity(),
        }
    }
    /// Vehicle weight.
    pub fn weight(&self) -> T {
        match &self.mass.mass {
            MassSpec::Mass(m) => m.clone() * self.gravity(),
            MassSpec::Weight(w) => w.clone(),
        }
    }
    /// Air density at the flight condition.
    pub fn density(&self) -> T {
        match &self.flight.air {
            Air::Density(d) => d.clone(),
            Air::Altitude(h) => atmosphere::density(
                h.clone(),
                self.units.length_to_m(),
                self.units.density_from_si(),
            ),
        }
    }
    /// The same vehicle at another speed (the derivatives held constant).
    pub fn at_speed(&self, speed: T) -> Vehicle<T> {
        let mut v = self.clone();
        v.flight.speed = speed;
        v
    }
}

/// The unit of a registry parameter, from its dotted name (the unit of
/// its last component: [`names::unit_of`]).
pub fn param_unit(name: &str, units: Units, rates: RateConvention) -> String {
    let field = name.rsplit('.').next().unwrap_or(name);
    let field = field.split('[').next().unwrap_or(field);
    names::unit_of(field, units, rates)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_display_as_the_registry_names_in_registry_order() {
        let v = load_tabulated(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/studies/maewing1.toml"
        ))
        .unwrap()
        .vehicle;
        let names: Vec<String> = v.params().into_iter().map(|p| p.name).collect();
        let paths = v.param_paths();
        assert_eq!(names.len(), paths.len());
        for (name, (path, _)) in names.iter().zip(&paths) {
            assert_eq!(&path.to_string(), name);
            assert_eq!(&path.name(), name);
            assert!(*path == name.as_str());
        }
        assert_eq!(
            ParamPath::ModeEntry(1, "CQ_eta", 2).name(),
            "modes[1].CQ_eta[2]"
        );
        assert_eq!(ParamPath::Control(3, "CL").name(), "controls[3].CL");
        assert_eq!(
            ParamPath::ModeEntry(12, "CQ_delta", 105).name(),
            "modes[12].CQ_delta[105]"
        );
        assert_eq!(
            ParamPath::ModeEntry(12, "CQ_delta", 105).to_string(),
            "modes[12].CQ_delta[105]"
        );
        assert!(ParamPath::Field("mass.iyy") != "mass.ixx");
        assert!(ParamPath::Mode(1, "damping") != "modes[01].damping");
        assert!(ParamPath::Mode(1, "damping") != "modes[1].dampingx");
        assert!(ParamPath::ModeEntry(1, "CQ_eta", 2) != "modes[1].CQ_eta[2]x");
        assert!(ParamPath::Control(0, "CL") != "modes[0].CL");
    }
}
