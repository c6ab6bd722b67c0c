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
mod param_path;
mod parse;
pub mod plausible;
pub mod units;
pub mod write;

pub use feedback::Feedback;
pub use file::{load, parse, FileFormat, InputError};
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
}

/// Rigid non-dimensional stability derivatives, per rad; rate derivatives
/// per `q cbar / 2V` (paper Table 1).
#[derive(Debug, Clone, PartialEq)]
pub struct Rigid<T> {
    pub cl_alpha: T,
    pub cl_q: T,
    pub cm_alpha: T,
    pub cm_q: T,
    pub cd_0: T,
    pub cd_alpha: T,
    pub cd_q: T,
    /// Lift coefficient at `alpha = 0`, zero deflections and `eta = 0`
    /// (absolute; trim only: the linear models are perturbation models).
    pub cl_0: T,
    /// Pitching-moment coefficient at `alpha = 0`, zero deflections and `eta = 0`.
    pub cm_0: T,
}

/// One (symmetric) control input: derivatives per rad of deflection.
#[derive(Debug, Clone, PartialEq)]
pub struct Control<T> {
    pub name: String,
    pub description: Option<String>,
    pub cl: T,
    pub cd: T,
    pub cm: T,
    /// Deflection limits in degrees (trim and blending; not registry
    /// parameters: they are bounds, not model inputs).
    pub min_deg: f64,
    pub max_deg: f64,
}

/// Default deflection limits, deg (README "Aircraft file").
pub const DEFAULT_MIN_DEG: f64 = -20.0;
pub const DEFAULT_MAX_DEG: f64 = 20.0;

/// One elastic mode with its aeroelastic derivatives (paper Table 1, Table C).
#[derive(Debug, Clone, PartialEq)]
pub struct Mode<T> {
    pub name: String,
    pub frequency_hz: T,
    pub damping: T,
    pub generalized_mass: T,
    pub cl_eta: T,
    pub cl_etadot: T,
    pub cm_eta: T,
    pub cm_etadot: T,
    pub cq_alpha: T,
    pub cq_q: T,
    /// Generalized force coefficient at `alpha = 0`, zero deflections and
    /// `eta = 0` (absolute; trim only).
    pub cq_0: T,
    /// `CQ_{i,eta_j}` over modes j.
    pub cq_eta: Vec<T>,
    /// `CQ_{i,etadot_j}` over modes j.
    pub cq_etadot: Vec<T>,
    /// `CQ_{i,delta_j}` over controls j.
    pub cq_delta: Vec<T>,
    /// Pitch rotation of the mode at the centerbody sensor, rad per unit eta.
    pub pitch_slope: Option<T>,
    /// Mode shape along the reference axis (for the aero layer).
    pub shape: Option<ModeShape<T>>,
}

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
}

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
        use ParamPath::{Control as C, Field as F, Mode as M, ModeEntry as E};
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
        };
        let flight = Flight {
            speed: f(F("flight.speed"), &self.flight.speed),
            air: match &self.flight.air {
                Air::Altitude(h) => Air::Altitude(f(F("flight.altitude"), h)),
                Air::Density(d) => Air::Density(f(F("flight.density"), d)),
            },
        };
        let g = &self.rigid;
        let rigid = Rigid {
            cl_alpha: f(F("rigid.CL_alpha"), &g.cl_alpha),
            cl_q: f(F("rigid.CL_q"), &g.cl_q),
            cm_alpha: f(F("rigid.CM_alpha"), &g.cm_alpha),
            cm_q: f(F("rigid.CM_q"), &g.cm_q),
            cd_0: f(F("rigid.CD_0"), &g.cd_0),
            cd_alpha: f(F("rigid.CD_alpha"), &g.cd_alpha),
            cd_q: f(F("rigid.CD_q"), &g.cd_q),
            cl_0: f(F("rigid.CL_0"), &g.cl_0),
            cm_0: f(F("rigid.CM_0"), &g.cm_0),
        };
        let controls = self
            .controls
            .iter()
            .enumerate()
            .map(|(j, c)| Control {
                name: c.name.clone(),
                description: c.description.clone(),
                cl: f(C(j, "CL"), &c.cl),
                cd: f(C(j, "CD"), &c.cd),
                cm: f(C(j, "CM"), &c.cm),
                min_deg: c.min_deg,
                max_deg: c.max_deg,
            })
            .collect();
        let modes = self
            .modes
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let mut s = |field: &'static str, v: &T| f(M(i, field), v);
                let frequency_hz = s("frequency_hz", &m.frequency_hz);
                let damping = s("damping", &m.damping);
                let generalized_mass = s("generalized_mass", &m.generalized_mass);
                let cl_eta = s("CL_eta", &m.cl_eta);
                let cl_etadot = s("CL_etadot", &m.cl_etadot);
                let cm_eta = s("CM_eta", &m.cm_eta);
                let cm_etadot = s("CM_etadot", &m.cm_etadot);
                let cq_alpha = s("CQ_alpha", &m.cq_alpha);
                let cq_q = s("CQ_q", &m.cq_q);
                let cq_0 = s("CQ_0", &m.cq_0);
                let mut arr = |field: &'static str, v: &[T]| -> Vec<U> {
                    v.iter()
                        .enumerate()
                        .map(|(j, x)| f(E(i, field, j), x))
                        .collect()
                };
                let cq_eta = arr("CQ_eta", &m.cq_eta);
                let cq_etadot = arr("CQ_etadot", &m.cq_etadot);
                let cq_delta = arr("CQ_delta", &m.cq_delta);
                let pitch_slope = m.pitch_slope.as_ref().map(|p| f(M(i, "pitch_slope"), p));
                let shape = m.shape.as_ref().map(|sh| {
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
                });
                Mode {
                    name: m.name.clone(),
                    frequency_hz,
                    damping,
                    generalized_mass,
                    cl_eta,
                    cl_etadot,
                    cm_eta,
                    cm_etadot,
                    cq_alpha,
                    cq_q,
                    cq_0,
                    cq_eta,
                    cq_etadot,
                    cq_delta,
                    pitch_slope,
                    shape,
                }
            })
            .collect();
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
        }
    }

    /// Which registry paths are derived from the geometry (or fixed), and
    /// so are not free inputs: [`Vehicle::params`], [`Vehicle::param_paths`]
    /// and [`Vehicle::lift`] skip them (lifted as constants; the aero layer
    /// recomputes them from the lifted geometry).
    pub fn derived_mask(&self) -> DerivedMask {
        let Some(g) = &self.geometry else {
            return DerivedMask::default();
        };
        DerivedMask {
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
                unit: param_unit(&name, units, self.elastic_rates),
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

impl<T: Scalar> Vehicle<T> {
    /// Vehicle mass.
    pub fn mass(&self) -> T {
        match &self.mass.mass {
            MassSpec::Mass(m) => m.clone(),
            MassSpec::Weight(w) => w.clone() / self.units.gravity(),
        }
    }
    /// Vehicle weight.
    pub fn weight(&self) -> T {
        match &self.mass.mass {
            MassSpec::Mass(m) => m.clone() * self.units.gravity(),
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

/// The unit of a registry parameter, from its name.
pub fn param_unit(name: &str, units: Units, rates: RateConvention) -> String {
    let field = name.rsplit('.').next().unwrap_or(name);
    let field = field.split('[').next().unwrap_or(field);
    let rate_unit = || match rates {
        RateConvention::PerV => "per (rate/V)".to_string(),
        RateConvention::PerQhat => "per (rate cbar/2V)".to_string(),
    };
    match field {
        "area" => units.area().into(),
        "chord" | "span" | "altitude" | "y" | "x_le" | "x_ref" | "y_in" | "y_out" | "x_axis" => {
            units.length().into()
        }
        "plunge" => format!("{} per unit eta", units.length()),
        "twist" => "rad per unit eta".into(),
        "chord_fraction" | "mach" => "-".into(),
        "weight" => units.force().into(),
        "mass" => units.mass().into(),
        "iyy" | "generalized_mass" => units.inertia().into(),
        "speed" => units.speed().into(),
        "density" => units.density().into(),
        "frequency_hz" => "Hz".into(),
        "damping" => "-".into(),
        "CL_q" | "CM_q" | "CD_q" => "per (q cbar/2V)".into(),
        "CL_etadot" | "CM_etadot" | "CQ_etadot" | "CQ_q" => rate_unit(),
        "pitch_slope" => "rad per unit eta".into(),
        "CL" | "CD" | "CM" | "CQ_delta" | "CL_alpha" | "CM_alpha" | "CD_alpha" | "CQ_alpha" => {
            "per rad".into()
        }
        "CL_eta" | "CM_eta" | "CQ_eta" => "per unit eta".into(),
        "gain" => "rad per unit of the output".into(),
        _ => "-".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_display_as_the_registry_names_in_registry_order() {
        let v = load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/studies/maewing1.toml"
        ))
        .unwrap();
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
