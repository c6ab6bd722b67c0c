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

use crate::vehicle::{AeroMethod, RateConvention, Symmetry, Vehicle};
use crate::Scalar;
use induced_drag::Motion;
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
    /// `C_l_r` per `r b / 2V`: the yaw rate's change of the local speed
    /// on the trim loading (with [`Options::lateral`]).
    pub roll_r: Option<T>,
    /// `C_n_p` per `p b / 2V`: the yawing moment of induced drag and of
    /// the lift tilted by the roll rate (with [`Options::lateral`]).
    pub yaw_p: Option<T>,
}

/// Derivatives of one flap-defined control, deflected as it is declared
/// (symmetrically, or antisymmetrically with the right trailing edge
/// down: then `cl`, `cm`, `cd` are 0).
#[derive(Debug, Clone)]
pub struct ControlDerivatives<T> {
    pub name: String,
    /// Index in the vehicle's controls.
    pub control: usize,
    /// How the flap pair moves (the vehicle's declaration).
    pub symmetry: Symmetry,
    pub cl: T,
    pub cm: T,
    /// Induced drag at the rigid trim angle, `2 H[delta, alpha] alpha_0`.
    pub cd: T,
    /// Rolling moment per rad of antisymmetric deflection (right trailing
    /// edge down), with [`Options::lateral`].
    pub roll_antisymmetric: Option<T>,
    /// Yawing moment of induced drag per rad of antisymmetric deflection,
    /// at the rigid trim angle ([`induced_drag::YawForm`]), with
    /// [`Options::lateral`].
    pub yaw_antisymmetric: Option<T>,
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
    /// Over the flap-defined controls ([`AeroDerivatives::controls`] order),
    /// each deflected as declared (by `qbar S cbar`).
    pub cq_delta: Vec<T>,
    /// Rolling moment of `eta` and `etadot` (lateral-directional; zero for
    /// a symmetric shape).
    pub roll_eta: T,
    pub roll_etadot: T,
    /// `C_Q` per `p b / 2V` by `qbar S cbar` (with [`Options::lateral`]).
    pub cq_p: Option<T>,
    /// `C_Q` per `r b / 2V` by `qbar S cbar` (with [`Options::lateral`]).
    pub cq_r: Option<T>,
    /// Yawing moment of `eta` and `etadot` (induced drag about the trim
    /// loading; the rate also tilts the trim lift), with
    /// [`Options::lateral`]; `etadot` in the elastic-rate convention.
    pub yaw_eta: Option<T>,
    pub yaw_etadot: Option<T>,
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

/// `veh` without its elastic modes when one of them has no shape (a file
/// whose modal tables come from elsewhere, `derivatives = "tables"`): the
/// aero layer then derives the rigid and flap derivatives and the induced
/// drag over `[alpha, flaps]` only. `None` when every mode has a shape.
pub fn without_shapeless_modes<T: Clone>(veh: &Vehicle<T>) -> Option<Vehicle<T>> {
    if veh.modes.iter().all(|m| m.shape.is_some()) {
        return None;
    }
    let mut v = veh.clone();
    v.modes.clear();
    v.loads.clear();
    Some(v)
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
                    format!(
                        "no control named `{}`",
                        crate::fmt::printable(&f.control, 40)
                    ),
                )
            })?;
        if !flap_controls.contains(&j) {
            flap_controls.push(j);
        }
    }
    flap_controls.sort_unstable();
    // a flap is a left/right pair, moved symmetrically or antisymmetrically
    let symmetry: Vec<Symmetry> = flap_controls
        .iter()
        .map(|&j| veh.controls[j].symmetry)
        .collect();
    for (&j, s) in flap_controls.iter().zip(&symmetry) {
        if *s == Symmetry::Single {
            return Err(AeroError::field(
                format!("controls[{j}].symmetry"),
                "a flap of [geometry] is a left/right pair: declare its control `symmetric` or \
                 `antisymmetric` (a single surface needs derivative tables)",
            ));
        }
    }
    let anti_control = |c: usize| symmetry[c] == Symmetry::Antisymmetric;
    let lat = geometry::lattice(g)?;
    let anti = opts.lateral
        || symmetry.contains(&Symmetry::Antisymmetric)
        || shape_list.iter().any(|s| !s.is_half_span());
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
        .enumerate()
        .map(|(c, w)| {
            solved.loading(&Incidence::Panels {
                w: w.clone(),
                antisymmetric: anti_control(c),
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
    // the rate incidences (for the lift tilt of the yawing moments)
    let mut rate_incidence = Vec::with_capacity(if opts.lateral { at.len() } else { 0 });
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
        if opts.lateral {
            rate_incidence.push((a_r.clone(), b_r.clone(), a_l.clone(), b_l.clone()));
        }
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
    use virtual_work::{generalized_force as cq, lift, moment, roll};
    let cl_alpha = lift(&alpha, &norm);
    let v = veh.flight.speed.clone();
    let qbar = veh.density() * v.clone() * v * 0.5;
    let trim_alpha = veh.weight() / (qbar * r.area.clone()) / cl_alpha.clone();
    let lateral = opts.lateral.then(|| {
        lateral_inputs(
            &solved,
            &control_loads,
            &alpha,
            &trim_alpha,
            &r.area,
            &r.span,
        )
    });
    // coefficients
    let roll_of = |l: &Loading<T>| roll(l, &lat.strip_y, &norm);
    let rigid = RigidDerivatives {
        cm_alpha: moment(&alpha, &norm),
        cl_q: lift(&q, &norm) * qhat.clone(),
        cm_q: moment(&q, &norm) * qhat.clone(),
        roll_p: lateral.as_ref().map(|l| roll_of(&l.p)),
        roll_r: lateral.as_ref().map(|l| roll_of(&l.r)),
        yaw_p: lateral.as_ref().map(|l| {
            let (a_r, b_r, a_l, b_l) = &l.p_incidence;
            l.yaw.yaw(&l.p, Some(Motion { a_r, b_r, a_l, b_l }))
        }),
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
    let controls = flap_controls
        .iter()
        .enumerate()
        .map(|(c, &j)| {
            // an antisymmetric deflection neither lifts nor pitches, and
            // its induced drag is second order
            let long = |x: T| if anti_control(c) { T::zero() } else { x };
            ControlDerivatives {
                name: veh.controls[j].name.clone(),
                control: j,
                symmetry: symmetry[c],
                cl: long(lift(&controls_l[c], &norm)),
                cm: long(moment(&controls_l[c], &norm)),
                cd: long(induced_drag.h[(1 + c, 0)].clone() * trim_alpha.clone() * 2.0),
                roll_antisymmetric: lateral.as_ref().map(|l| roll_of(&l.anti_controls[c])),
                yaw_antisymmetric: lateral
                    .as_ref()
                    .map(|l| l.yaw.yaw(&l.anti_controls[c], None)),
            }
        })
        .collect();
    let modes = veh
        .modes
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let s = &at[i];
            // a half-span shape is symmetric: its antisymmetric generalized
            // forces vanish exactly (not to the rounding of the two sides)
            let half = shape_list[i].is_half_span();
            let sym0 = |x: T| if half { T::zero() } else { x };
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
                cq_delta: controls_l
                    .iter()
                    .enumerate()
                    .map(|(c, l)| {
                        let x = cq(l, s, &norm);
                        if anti_control(c) {
                            sym0(x)
                        } else {
                            x
                        }
                    })
                    .collect(),
                roll_eta: roll_of(&eta_l[i]),
                roll_etadot: roll_of(&etadot_l[i]) * rate.clone(),
                cq_p: lateral.as_ref().map(|l| sym0(cq(&l.p, s, &norm))),
                cq_r: lateral.as_ref().map(|l| sym0(cq(&l.r, s, &norm))),
                yaw_eta: lateral.as_ref().map(|l| l.yaw.yaw(&eta_l[i], None)),
                yaw_etadot: lateral.as_ref().map(|l| {
                    let (a_r, b_r, a_l, b_l) = &rate_incidence[i];
                    l.yaw.yaw(&etadot_l[i], Some(Motion { a_r, b_r, a_l, b_l })) * rate.clone()
                }),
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

/// The lateral unit inputs of the lattice.
struct LateralInputs<T> {
    /// Roll rate per `p b / 2V` and its incidence `(a_r, b_r, a_l, b_l)`.
    p: Loading<T>,
    p_incidence: (Vec<T>, Vec<T>, Vec<T>, Vec<T>),
    /// Yaw rate per `r b / 2V`.
    r: Loading<T>,
    /// Every flap control deflected antisymmetrically.
    anti_controls: Vec<Loading<T>>,
    /// Yawing moments about the trim loading.
    yaw: induced_drag::YawForm<T>,
}

fn lateral_inputs<T: Scalar>(
    solved: &loading::Solved<T>,
    control_loads: &[Vec<T>],
    alpha: &Loading<T>,
    trim_alpha: &T,
    area: &T,
    span: &T,
) -> LateralInputs<T> {
    let lat = &solved.lat;
    let ns = lat.ns;
    let zeros = || vec![T::zero(); ns];
    let neg = |v: &[T]| -> Vec<T> { v.iter().map(|x| -x.clone()).collect() };
    // 2 y / b: a roll rate `p b / 2V` meets the right strip at the
    // incidence `(p b / 2V) 2 y / b`, the left one at its negative
    let ar: Vec<T> = lat
        .strip_y
        .iter()
        .map(|y| y.clone() * 2.0 / span.clone())
        .collect();
    let al = neg(&ar);
    let p = solved.loading(&Incidence::Strips {
        a_r: ar.clone(),
        b_r: zeros(),
        a_l: al.clone(),
        b_l: zeros(),
    });
    let anti_controls = control_loads
        .iter()
        .map(|w| {
            solved.loading(&Incidence::Panels {
                w: w.clone(),
                antisymmetric: true,
            })
        })
        .collect();
    // the trim loading: the rigid trim angle on the flat lattice
    let mut trim = Loading::zeros(ns);
    trim.add_scaled(trim_alpha, alpha);
    // A yaw rate r slows the right wing to `V - r y` (`1 - (r b / 2V) 2 y
    // / b`): the trim incidence's normalwash scales with it, and so does
    // the Kutta-Joukowski force `rho (V - r y) Gamma` of the trim
    // circulation.
    let ta: Vec<T> = ar
        .iter()
        .map(|x| -(x.clone() * trim_alpha.clone()))
        .collect();
    let mut r = solved.loading(&Incidence::Strips {
        a_r: ta.clone(),
        b_r: zeros(),
        a_l: neg(&ta),
        b_l: zeros(),
    });
    for (k, s) in ar.iter().enumerate() {
        r.lift_r[k] -= s.clone() * trim.lift_r[k].clone();
        r.lift_l[k] += s.clone() * trim.lift_l[k].clone();
        r.moment_r[k] -= s.clone() * trim.moment_r[k].clone();
        r.moment_l[k] += s.clone() * trim.moment_l[k].clone();
    }
    let yaw = induced_drag::YawForm::new(lat, &trim, area, span);
    LateralInputs {
        p,
        p_incidence: (ar, zeros(), al, zeros()),
        r,
        anti_controls,
        yaw,
    }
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
    let lateral = veh.six_dof.is_some();
    let d = derivatives(veh, Options { lateral })?;
    Ok(apply(veh, &d))
}

/// Write derived derivatives into a copy of the vehicle. A six-DOF
/// vehicle also gets the lateral rows the lattice gives ([`lateral`] of
/// [`derivatives`] with [`Options::lateral`]): `Cl_p`, `Cl_r`, `Cn_p`; each
/// flap control's `Cl`, `Cn` (zero for a symmetric one; an antisymmetric
/// one has no `CL`, `CM`, `CD` and its `CQ_delta` by `qbar S b`); each
/// mode's `Cl_eta`, `Cl_etadot`, `Cn_eta`, `Cn_etadot`, `CQ_p`, `CQ_r`. A
/// mode declared symmetric keeps its lateral rows at zero, one declared
/// antisymmetric its longitudinal ones. Side forces and the sideslip and
/// `Cn_r` rows stay the file's: a planar lattice has no side force, and
/// `Cn_r` is mostly profile drag and fin.
pub fn apply<T: Scalar>(veh: &Vehicle<T>, d: &AeroDerivatives<T>) -> Vehicle<T> {
    use crate::vehicle::ModeSymmetry;
    let mut v = veh.clone();
    v.rigid.cl_alpha = d.rigid.cl_alpha.clone();
    v.rigid.cm_alpha = d.rigid.cm_alpha.clone();
    v.rigid.cl_q = d.rigid.cl_q.clone();
    v.rigid.cm_q = d.rigid.cm_q.clone();
    if let (Some(sd), Some(lp), Some(lr), Some(np)) = (
        v.six_dof.as_mut(),
        &d.rigid.roll_p,
        &d.rigid.roll_r,
        &d.rigid.yaw_p,
    ) {
        sd.lateral.croll_p = lp.clone();
        sd.lateral.croll_r = lr.clone();
        sd.lateral.cn_p = np.clone();
    }
    let (chord, span) = (veh.reference.chord.clone(), veh.reference.span.clone());
    for c in &d.controls {
        let vc = &mut v.controls[c.control];
        vc.cl = c.cl.clone();
        vc.cm = c.cm.clone();
        vc.cd = c.cd.clone();
        if let (Some(l), Some(roll), Some(yaw)) = (
            vc.lateral.as_mut(),
            &c.roll_antisymmetric,
            &c.yaw_antisymmetric,
        ) {
            let anti = c.symmetry == Symmetry::Antisymmetric;
            l.croll = if anti { roll.clone() } else { T::zero() };
            l.cn = if anti { yaw.clone() } else { T::zero() };
        }
    }
    // CQ_p, CQ_r by qbar S b per the elastic-rate convention (`p / V` or
    // `p cbar / 2V`) from the lattice's per `p b / 2V` by qbar S cbar
    let rate_lat = match veh.elastic_rates {
        RateConvention::PerV => chord.clone() * 0.5,
        RateConvention::PerQhat => T::one(),
    };
    for (m, dm) in v.modes.iter_mut().zip(&d.modes) {
        let antisymmetric = m.symmetry == Some(ModeSymmetry::Antisymmetric);
        let long = |x: &T| if antisymmetric { T::zero() } else { x.clone() };
        m.cl_eta = long(&dm.cl_eta);
        m.cl_etadot = long(&dm.cl_etadot);
        m.cm_eta = long(&dm.cm_eta);
        m.cm_etadot = long(&dm.cm_etadot);
        m.cq_alpha = long(&dm.cq_alpha);
        m.cq_q = long(&dm.cq_q);
        m.cq_eta = dm.cq_eta.clone();
        m.cq_etadot = dm.cq_etadot.clone();
        for (c, x) in d.controls.iter().zip(&dm.cq_delta) {
            if let Some(slot) = m.cq_delta.get_mut(c.control) {
                *slot = if c.symmetry == Symmetry::Antisymmetric && m.lateral.is_some() {
                    // a six-DOF file's antisymmetric columns are by qbar S b
                    x.clone() * chord.clone() / span.clone()
                } else {
                    x.clone()
                };
            }
        }
        if m.shape.as_ref().is_some_and(|s| s.pitch_from_shape) {
            m.pitch_slope = Some(dm.pitch_slope.clone());
        }
        let symmetric = m.symmetry == Some(ModeSymmetry::Symmetric);
        if let (Some(ml), Some(cq_p), Some(cq_r), Some(ne), Some(ned)) = (
            m.lateral.as_mut(),
            &dm.cq_p,
            &dm.cq_r,
            &dm.yaw_eta,
            &dm.yaw_etadot,
        ) {
            let lat = |x: T| if symmetric { T::zero() } else { x };
            ml.croll_eta = lat(dm.roll_eta.clone());
            ml.croll_etadot = lat(dm.roll_etadot.clone());
            ml.cn_eta = lat(ne.clone());
            ml.cn_etadot = lat(ned.clone());
            // per p b / 2V by qbar S cbar -> per (p / V) (b / 2) by qbar S b
            ml.cq_p = lat(cq_p.clone() * rate_lat.clone());
            ml.cq_r = lat(cq_r.clone() * rate_lat.clone());
        }
    }
    v
}
