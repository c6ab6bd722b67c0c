//! The aero layer: planform, flap layout and mode shapes -> derivative
//! tables, generic over [`Scalar`] so that the flap edges, the flap chord,
//! the planform and the mode shapes are differentiable.
//!
//! - [`geometry`]: the lattice (strips, panels, flap coverage weights);
//! - [`vlm`]: the vortex lattice (horseshoe influence, symmetric and
//!   antisymmetric systems, f64 LU, adjoint solutions lifted to `T`);
//! - [`loading`]: spanwise loadings of unit inputs;
//! - [`strip`]: strip theory for the mode inputs (the seed paper's method);
//! - [`virtual_work`]: coefficients and generalized forces (Eqs. 1-4);
//! - [`induced_drag`]: the Trefftz-plane quadratic form.
//!
//! Conventions are the crate's (README "Conventions"): per rad; rigid rate
//! derivatives per `q cbar / 2V`; elastic rates (`CL_etadot`, `CM_etadot`,
//! `CQ_etadot`, `CQ_q`) per the vehicle's `elastic_rates`; generalized forces
//! normalized by `qbar S cbar`, with `S`, `cbar`, `b` from `[reference]`.

pub mod geometry;
pub mod induced_drag;
pub mod loading;
pub mod strip;
pub mod virtual_work;
pub mod vlm;

pub use induced_drag::InducedDrag;
pub use virtual_work::Loading;

use crate::vehicle::{AeroMethod, RateConvention, Vehicle};
use crate::Scalar;
use loading::Incidence;
use thiserror::Error;
use virtual_work::{Norm, ShapeAtStrips};

/// Why derivatives could not be derived from a geometry.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum AeroError {
    #[error("field `{path}`: {message}")]
    Field { path: String, message: String },
    #[error(
        "the {which} vortex-lattice system is singular (smallest / largest pivot {ratio:.2e}): \
         degenerate panels (zero-width strips or chords?)"
    )]
    Singular { which: &'static str, ratio: f64 },
    #[error("the aircraft has no [geometry] section")]
    NoGeometry,
}

impl AeroError {
    pub(crate) fn field(path: impl Into<String>, message: impl Into<String>) -> Self {
        AeroError::Field {
            path: path.into(),
            message: message.into(),
        }
    }
    /// The dotted path of the offending field (`geometry` otherwise).
    pub fn path(&self) -> String {
        match self {
            AeroError::Field { path, .. } => path.clone(),
            _ => "geometry".into(),
        }
    }
}

/// What [`derivatives`] computes beyond the longitudinal tables.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Options {
    /// Lateral-directional outputs (roll-rate damping, antisymmetric flap
    /// and mode rolling moments): solves the antisymmetric system even for
    /// symmetric aircraft.
    pub lateral: bool,
}

/// Modeling choices of the mode inputs, for comparisons with other
/// methods; [`derivatives`] uses the default (the complete quasi-steady
/// model).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Modeling {
    /// The twist-rate incidence of the modes' rate inputs: a section
    /// twisting at `thetadot` about its axis `x_axis` meets the air at
    /// `thetadot (x - x_axis) / V` (the pitch-rate term of quasi-steady
    /// thin-airfoil theory, the same term that gives the rigid `CL_q`).
    /// `false` keeps the plunge velocity of the axis only, as Schmidt's
    /// strip theory (*Modern Flight Dynamics*, Ch. 7) and hence his Geri
    /// coefficient set do.
    pub twist_rate: bool,
}

impl Default for Modeling {
    fn default() -> Self {
        Modeling { twist_rate: true }
    }
}

/// Rigid-body derivatives.
#[derive(Debug, Clone)]
pub struct RigidDerivatives<T> {
    pub cl_alpha: T,
    pub cm_alpha: T,
    /// Per `q cbar / 2V`.
    pub cl_q: T,
    pub cm_q: T,
    /// Roll damping `C_l_p` per `p b / 2V` (with [`Options::lateral`]).
    pub roll_p: Option<T>,
}

/// Derivatives of one flap-defined control (symmetric deflection).
#[derive(Debug, Clone)]
pub struct ControlDerivatives<T> {
    pub name: String,
    /// Index in the vehicle's controls.
    pub control: usize,
    pub cl: T,
    pub cm: T,
    /// Induced drag at the rigid trim angle, `2 H[delta, alpha] alpha_0`.
    pub cd: T,
    /// Rolling moment per rad of antisymmetric deflection (right trailing
    /// edge down), with [`Options::lateral`].
    pub roll_antisymmetric: Option<T>,
}

/// Aeroelastic derivatives of one mode.
#[derive(Debug, Clone)]
pub struct ModeDerivatives<T> {
    pub name: String,
    pub cl_eta: T,
    pub cl_etadot: T,
    pub cm_eta: T,
    pub cm_etadot: T,
    pub cq_alpha: T,
    pub cq_q: T,
    pub cq_eta: Vec<T>,
    pub cq_etadot: Vec<T>,
    /// Over the flap-defined controls ([`AeroDerivatives::controls`] order).
    pub cq_delta: Vec<T>,
    /// Rolling moment of `eta` and `etadot` (lateral-directional; zero for
    /// a symmetric shape).
    pub roll_eta: T,
    pub roll_etadot: T,
    /// `C_Q` per `p b / 2V` (with [`Options::lateral`]).
    pub cq_p: Option<T>,
    /// Twist at the centerline: the mode's pitch slope at the centerbody.
    pub pitch_slope: T,
}

/// Everything the aero layer derives from a geometry.
#[derive(Debug, Clone)]
pub struct AeroDerivatives<T> {
    pub method: AeroMethod,
    pub rigid: RigidDerivatives<T>,
    pub controls: Vec<ControlDerivatives<T>>,
    pub modes: Vec<ModeDerivatives<T>>,
    /// Inputs `[alpha, <flap controls>, eta_1..]`.
    pub induced_drag: InducedDrag<T>,
    /// Rigid trim angle `C_L0 / C_L_alpha` (where control `CD` is taken).
    pub trim_alpha: T,
    /// Spanwise loadings of the unit inputs (`alpha`, `q` per `q/V`, each
    /// control, `eta_i`, `etadot_i` per `rate/V`).
    pub loadings: Vec<(String, Loading<T>)>,
    /// The lattice (for drawings).
    pub lattice: geometry::Lattice<T>,
}

/// Derive all derivatives of a vehicle's geometry.
pub fn derivatives<T: Scalar>(
    veh: &Vehicle<T>,
    opts: Options,
) -> Result<AeroDerivatives<T>, AeroError> {
    derivatives_with(veh, opts, Modeling::default())
}

/// [`derivatives`] under other modeling choices ([`Modeling`]).
pub fn derivatives_with<T: Scalar>(
    veh: &Vehicle<T>,
    opts: Options,
    modeling: Modeling,
) -> Result<AeroDerivatives<T>, AeroError> {
    let g = veh.geometry.as_ref().ok_or(AeroError::NoGeometry)?;
    let shapes: Vec<_> = veh.modes.iter().map(|m| m.shape.as_ref()).collect();
    crate::vehicle::geometry::check(g, &shapes).map_err(|(p, m)| AeroError::field(p, m))?;
    let mut shape_list = Vec::with_capacity(shapes.len());
    for (i, s) in shapes.iter().enumerate() {
        shape_list.push(s.ok_or_else(|| {
            AeroError::field(
                format!("modes[{i}].shape"),
                "missing (required with geometry-derived derivatives)",
            )
        })?);
    }
    // flap-defined controls, in vehicle order
    let mut flap_controls: Vec<usize> = Vec::new();
    for (k, f) in g.flaps.iter().enumerate() {
        let j = veh
            .controls
            .iter()
            .position(|c| c.name == f.control)
            .ok_or_else(|| {
                AeroError::field(
                    format!("geometry.flaps[{k}].control"),
                    format!("no control named `{}`", f.control),
                )
            })?;
        if !flap_controls.contains(&j) {
            flap_controls.push(j);
        }
    }
    flap_controls.sort_unstable();
    let lat = geometry::lattice(g)?;
    let anti = opts.lateral || shape_list.iter().any(|s| !s.is_half_span());
    let beta = (T::one() - g.mach.clone() * g.mach.clone()).sqrt();
    let solved = loading::solve(lat, &beta, anti)?;
    let lat = &solved.lat;
    let ns = lat.ns;
    let zeros = || vec![T::zero(); ns];
    let ones = || vec![T::one(); ns];
    let strips = |a_r: Vec<T>, b_r: Vec<T>, a_l: Vec<T>, b_l: Vec<T>| Incidence::Strips {
        a_r,
        b_r,
        a_l,
        b_l,
    };
    let r = &veh.reference;
    let norm = Norm {
        area: r.area.clone(),
        chord: r.chord.clone(),
        span: r.span.clone(),
        x_ref: g.x_ref.clone(),
    };
    let rate = match veh.elastic_rates {
        RateConvention::PerV => T::one(),
        RateConvention::PerQhat => T::cst(2.0) / r.chord.clone(),
    };
    let qhat = T::cst(2.0) / r.chord.clone();
    // rigid inputs (vortex lattice for every method)
    let alpha = solved.loading(&strips(ones(), zeros(), ones(), zeros()));
    let mxr = vec![-g.x_ref.clone(); ns];
    let q = solved.loading(&strips(mxr.clone(), ones(), mxr, ones()));
    let mut control_loads = Vec::with_capacity(flap_controls.len());
    for &j in &flap_controls {
        let mut w = vec![T::zero(); lat.n()];
        for (k, f) in g.flaps.iter().enumerate() {
            if f.control == veh.controls[j].name {
                for (a, b) in w.iter_mut().zip(geometry::flap_weights(g, lat, k)) {
                    *a += b;
                }
            }
        }
        control_loads.push(w);
    }
    let controls_l: Vec<Loading<T>> = control_loads
        .iter()
        .map(|w| {
            solved.loading(&Incidence::Panels {
                w: w.clone(),
                antisymmetric: false,
            })
        })
        .collect();
    // mode inputs
    let at: Vec<ShapeAtStrips<T>> = shape_list
        .iter()
        .map(|s| ShapeAtStrips::new(s, &lat.strip_y))
        .collect();
    // the response to a chordwise-linear incidence `x` on every strip (the
    // strip method's section pitch-rate response, Eq. 2's loading of a
    // twist rate)
    let x_inc = match g.method {
        AeroMethod::Strip => Some(solved.loading(&strips(zeros(), ones(), zeros(), ones()))),
        AeroMethod::Vlm => None,
    };
    let mut eta_l = Vec::with_capacity(at.len());
    let mut etadot_l = Vec::with_capacity(at.len());
    for s in &at {
        // the rate incidence per (etadot / V) at chordwise station x:
        // `-(plunge - twist (x - x_axis))` = `a + b x` with
        // `a = -(plunge + twist x_axis)`, `b = twist` (the section's
        // upward velocity `plunge - twist (x - x_axis)`, twist leading edge
        // up); without the twist rate, `a = -plunge`, `b = 0`: the axis
        // plunge velocity alone.
        let (a_r, b_r, a_l, b_l) = if modeling.twist_rate {
            let a = |h: &[T], th: &[T], xa: &[T]| -> Vec<T> {
                (0..ns)
                    .map(|k| -(h[k].clone() + th[k].clone() * xa[k].clone()))
                    .collect()
            };
            (
                a(&s.plunge_r, &s.twist_r, &s.axis_r),
                s.twist_r.clone(),
                a(&s.plunge_l, &s.twist_l, &s.axis_l),
                s.twist_l.clone(),
            )
        } else {
            let neg = |h: &[T]| -> Vec<T> { h.iter().map(|x| -x.clone()).collect() };
            (neg(&s.plunge_r), zeros(), neg(&s.plunge_l), zeros())
        };
        match &x_inc {
            None => {
                eta_l.push(solved.loading(&strips(
                    s.twist_r.clone(),
                    zeros(),
                    s.twist_l.clone(),
                    zeros(),
                )));
                etadot_l.push(solved.loading(&strips(a_r, b_r, a_l, b_l)));
            }
            Some(x_inc) => {
                let z = zeros();
                eta_l.push(strip::loading(
                    lat,
                    (&alpha, x_inc),
                    (&s.twist_r, &z),
                    (&s.twist_l, &z),
                ));
                etadot_l.push(strip::loading(
                    lat,
                    (&alpha, x_inc),
                    (&a_r, &b_r),
                    (&a_l, &b_l),
                ));
            }
        }
    }
    // lateral inputs
    let (roll_p_l, anti_controls) = if opts.lateral {
        let ar: Vec<T> = lat
            .strip_y
            .iter()
            .map(|y| y.clone() * 2.0 / r.span.clone())
            .collect();
        let al: Vec<T> = ar.iter().map(|x| -x.clone()).collect();
        let p = solved.loading(&strips(ar, zeros(), al, zeros()));
        let a: Vec<Loading<T>> = control_loads
            .iter()
            .map(|w| {
                solved.loading(&Incidence::Panels {
                    w: w.clone(),
                    antisymmetric: true,
                })
            })
            .collect();
        (Some(p), Some(a))
    } else {
        (None, None)
    };
    // coefficients
    use virtual_work::{generalized_force as cq, lift, moment, roll};
    let cl_alpha = lift(&alpha, &norm);
    let rigid = RigidDerivatives {
        cm_alpha: moment(&alpha, &norm),
        cl_q: lift(&q, &norm) * qhat.clone(),
        cm_q: moment(&q, &norm) * qhat.clone(),
        roll_p: roll_p_l.as_ref().map(|p| roll(p, &lat.strip_y, &norm)),
        cl_alpha: cl_alpha.clone(),
    };
    // induced drag and the rigid trim angle
    let mut names = vec!["alpha".to_string()];
    names.extend(flap_controls.iter().map(|&j| veh.controls[j].name.clone()));
    names.extend(veh.modes.iter().map(|m| m.name.clone()));
    let mut di_inputs: Vec<&Loading<T>> = vec![&alpha];
    di_inputs.extend(controls_l.iter());
    di_inputs.extend(eta_l.iter());
    let induced_drag = induced_drag::quadratic_form(lat, names, &di_inputs, &r.area);
    let v = veh.flight.speed.clone();
    let qbar = veh.density() * v.clone() * v * 0.5;
    let trim_alpha = veh.weight() / (qbar * r.area.clone()) / cl_alpha;
    let controls = flap_controls
        .iter()
        .enumerate()
        .map(|(c, &j)| ControlDerivatives {
            name: veh.controls[j].name.clone(),
            control: j,
            cl: lift(&controls_l[c], &norm),
            cm: moment(&controls_l[c], &norm),
            cd: induced_drag.h[(1 + c, 0)].clone() * trim_alpha.clone() * 2.0,
            roll_antisymmetric: anti_controls
                .as_ref()
                .map(|a| roll(&a[c], &lat.strip_y, &norm)),
        })
        .collect();
    let modes = veh
        .modes
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let s = &at[i];
            ModeDerivatives {
                name: m.name.clone(),
                cl_eta: lift(&eta_l[i], &norm),
                cl_etadot: lift(&etadot_l[i], &norm) * rate.clone(),
                cm_eta: moment(&eta_l[i], &norm),
                cm_etadot: moment(&etadot_l[i], &norm) * rate.clone(),
                cq_alpha: cq(&alpha, s, &norm),
                cq_q: cq(&q, s, &norm) * rate.clone(),
                cq_eta: eta_l.iter().map(|l| cq(l, s, &norm)).collect(),
                cq_etadot: etadot_l
                    .iter()
                    .map(|l| cq(l, s, &norm) * rate.clone())
                    .collect(),
                cq_delta: controls_l.iter().map(|l| cq(l, s, &norm)).collect(),
                roll_eta: roll(&eta_l[i], &lat.strip_y, &norm),
                roll_etadot: roll(&etadot_l[i], &lat.strip_y, &norm) * rate.clone(),
                cq_p: roll_p_l.as_ref().map(|p| cq(p, s, &norm)),
                pitch_slope: ShapeAtStrips::centerline_twist(shape_list[i]),
            }
        })
        .collect();
    let mut loadings = vec![("alpha".to_string(), alpha), ("q".to_string(), q)];
    for (c, l) in flap_controls.iter().zip(controls_l) {
        loadings.push((veh.controls[*c].name.clone(), l));
    }
    for ((m, e), ed) in veh.modes.iter().zip(eta_l).zip(etadot_l) {
        loadings.push((format!("eta:{}", m.name), e));
        loadings.push((format!("etadot:{}", m.name), ed));
    }
    Ok(AeroDerivatives {
        method: g.method,
        rigid,
        controls,
        modes,
        induced_drag,
        trim_alpha,
        loadings,
        lattice: solved.lat,
    })
}

/// The vehicle with its rigid `CL_alpha`, `CM_alpha`, `CL_q`, `CM_q`, the
/// flap-defined controls' `CL`, `CM`, `CD` and every mode's aeroelastic
/// derivatives (and the pitch slopes that follow from the shapes) replaced
/// by the geometry-derived ones; the vehicle itself when it has no geometry
/// or `geometry.derivatives = "tables"`.
///
/// Generic in the scalar: call it after lifting a vehicle to duals
/// ([`Vehicle::lift`] seeds the geometry and lifts the derived numbers as
/// constants) and the derived tables carry exact derivatives with respect
/// to the flap layout, the planform and the mode shapes.
pub fn derive<T: Scalar>(veh: &Vehicle<T>) -> Result<Vehicle<T>, AeroError> {
    if !veh.derives_from_geometry() {
        return Ok(veh.clone());
    }
    let d = derivatives(veh, Options::default())?;
    Ok(apply(veh, &d))
}

/// Write derived derivatives into a copy of the vehicle.
pub fn apply<T: Scalar>(veh: &Vehicle<T>, d: &AeroDerivatives<T>) -> Vehicle<T> {
    let mut v = veh.clone();
    v.rigid.cl_alpha = d.rigid.cl_alpha.clone();
    v.rigid.cm_alpha = d.rigid.cm_alpha.clone();
    v.rigid.cl_q = d.rigid.cl_q.clone();
    v.rigid.cm_q = d.rigid.cm_q.clone();
    for c in &d.controls {
        let vc = &mut v.controls[c.control];
        vc.cl = c.cl.clone();
        vc.cm = c.cm.clone();
        vc.cd = c.cd.clone();
    }
    for (m, dm) in v.modes.iter_mut().zip(&d.modes) {
        m.cl_eta = dm.cl_eta.clone();
        m.cl_etadot = dm.cl_etadot.clone();
        m.cm_eta = dm.cm_eta.clone();
        m.cm_etadot = dm.cm_etadot.clone();
        m.cq_alpha = dm.cq_alpha.clone();
        m.cq_q = dm.cq_q.clone();
        m.cq_eta = dm.cq_eta.clone();
        m.cq_etadot = dm.cq_etadot.clone();
        for (c, x) in d.controls.iter().zip(&dm.cq_delta) {
            if let Some(slot) = m.cq_delta.get_mut(c.control) {
                *slot = x.clone();
            }
        }
        if m.shape.as_ref().is_some_and(|s| s.pitch_from_shape) {
            m.pitch_slope = Some(dm.pitch_slope.clone());
        }
    }
    v
}
