//! Exact derivatives of geometry-derived tables against finite
//! differences, for every kind of geometry parameter, the declared
//! state-matrix sparsity on a geometry aircraft, and the sensitivity of an
//! impulse residue to a flap edge through `evaluate::sensitivity`.

use crate::common;
use common::*;
use flexdyn::vehicle::{ParamPath, Vehicle};
use nalgebra::{Dyn, U1};
use num_dual::DualDVec64;

/// A kinked, swept, tapered wing at Mach 0.3 with two flaps (one by chord
/// fraction, one by chord length), a symmetric (half-span) mode and an
/// asymmetric (full-span) one: every kind of geometry parameter.
fn aircraft(method: &str) -> Vehicle<f64> {
    let extra = r#"
[[geometry.flaps]]
control = "inboard"
y_in = 0.83
y_out = 2.37
chord_fraction = 0.27
[[geometry.flaps]]
control = "outboard"
y_in = 2.61
y_out = 3.77
chord = 0.23
[[modes]]
name = "bending"
frequency_hz = 6.0
damping = 0.02
generalized_mass = 0.1
shape = { y = [0.0, 1.3, 2.9, 4.0], x_axis = [0.9, 1.3, 1.9, 2.3], plunge = [-0.05, 0.08, 0.35, 0.7], twist = [0.02, -0.03, -0.08, -0.12] }
[[modes]]
name = "antisymmetric torsion"
frequency_hz = 11.0
damping = 0.02
generalized_mass = 0.1
shape = { y = [-4.0, -1.7, 0.0, 1.7, 4.0], x_axis = [2.3, 1.5, 0.9, 1.5, 2.3], plunge = [-0.4, -0.1, 0.02, 0.12, 0.45], twist = [0.2, 0.05, 0.01, -0.06, -0.25] }
"#;
    let text = wing_file(
        &[(0.0, 0.0, 2.2), (1.1, 0.6, 1.3), (4.0, 2.0, 0.6)],
        1.2,
        1.05,
        (14, 6),
        "",
    )
    .replace("method = \"vlm\"", &format!("method = \"{method}\""));
    // the Mach number belongs inside [geometry]: before `panels`
    let text = text.replacen("panels =", "mach = 0.3\npanels =", 1);
    vehicle(&format!("{text}{extra}"))
}

/// All derived numbers of a vehicle (the registry's derived entries).
fn derived<T: Clone>(v: &Vehicle<T>) -> Vec<(String, T)> {
    let mask = v.derived_mask();
    let mut out = Vec::new();
    v.map_fields(&mut |p, x| {
        if mask.is_derived(p) && p != ParamPath::Section(0, "y") {
            out.push((p.name(), x.clone()));
        }
    });
    out
}

/// Every geometry parameter (and a few others) of the registry: exact
/// derivatives of every derived table entry against central differences.
/// Step 1e-5 relative (truncation O(h^2) ~ 1e-10); tolerance 1e-6 of the
/// derivative's magnitude plus 1e-9 of the output's value (round-off of the
/// difference quotient, ~1e-16 |y| / h times the lattice's cancellation). Parameters sit away from strip edges and
/// shape stations, where the piecewise-linear interpolation has kinks.
#[test]
fn exact_gradients_match_finite_differences_for_every_geometry_parameter() {
    for method in ["vlm", "strip"] {
        let v = aircraft(method);
        let paths = v.param_paths();
        let np = paths.len();
        let vd: Vehicle<DualDVec64> =
            v.lift(&mut |k, _, x| DualDVec64::from_re(x).derivative(np, k));
        let vd = flexdyn::aero::derive(&vd).unwrap();
        let exact = derived(&vd);
        let mut kinds = std::collections::BTreeSet::new();
        for (k, (path, x)) in paths.iter().enumerate() {
            let name = path.name();
            let geometric = name.starts_with("geometry.") || name.contains(".shape.");
            if !geometric
                && !["reference.chord", "reference.area", "flight.speed"].contains(&name.as_str())
            {
                continue;
            }
            kinds.insert(
                name.split('[').next().unwrap_or("").to_string()
                    + name.rsplit('.').next().unwrap_or(""),
            );
            let h = 1e-5 * x.abs().max(0.1);
            let f = |s: f64| {
                let w = v.with_param(&name, x + s * h).unwrap();
                derived(&flexdyn::aero::derive(&w).unwrap())
            };
            let (plus, minus) = (f(1.0), f(-1.0));
            for (i, (out, e)) in exact.iter().enumerate() {
                let g = e.eps.clone().unwrap_generic(Dyn(np), U1)[k];
                let fd = (plus[i].1 - minus[i].1) / (2.0 * h);
                let tol = 1e-6 * g.abs().max(fd.abs()) + 1e-9 * e.re.abs() + 1e-13;
                assert!(
                    (g - fd).abs() <= tol,
                    "{method}: d {out} / d {name}: exact {g}, finite difference {fd}"
                );
            }
        }
        // sections (y, x_le, chord), x_ref, mach, flaps (y_in, y_out,
        // chord_fraction, chord), shapes (x_axis, plunge, twist)
        assert!(kinds.len() >= 12, "{kinds:?}");
    }
}

/// `model::enters_state_matrix` on a geometry aircraft: parameters declared
/// outside `A` (the flap layout among them) have exactly zero derivative in
/// every model's `A`; planform, moment reference and mode shapes reach it.
#[test]
fn declared_state_matrix_sparsity_is_exact_for_a_geometry_aircraft() {
    use flexdyn::model::{enters_state_matrix, state_matrix, ModelKind};
    let v = aircraft("vlm");
    let paths = v.param_paths();
    let np = paths.len();
    let vd: Vehicle<DualDVec64> = v.lift(&mut |k, _, x| DualDVec64::from_re(x).derivative(np, k));
    let vd = flexdyn::aero::derive(&vd).unwrap();
    for kind in [ModelKind::Rigid, ModelKind::Elastic, ModelKind::Sea] {
        let a = state_matrix(&vd, kind).unwrap();
        let grads: Vec<_> = a
            .iter()
            .map(|x| x.eps.clone().unwrap_generic(Dyn(np), U1))
            .collect();
        let (mut flaps_out, mut planform_in) = (0, 0);
        for (k, (path, _)) in paths.iter().enumerate() {
            let touches = grads.iter().any(|g| g[k] != 0.0);
            if enters_state_matrix(*path) {
                planform_in += usize::from(
                    touches && (path.is_planform() || matches!(path, ParamPath::Shape(..))),
                );
            } else {
                assert!(
                    !touches,
                    "{kind:?}: {path} is declared outside A but reaches it"
                );
                flaps_out += usize::from(path.is_flap_layout());
            }
        }
        assert_eq!(
            flaps_out, 6,
            "{kind:?}: the six flap-layout parameters are outside A"
        );
        // rigid: the 8 free section numbers and the Mach number; the
        // elastic models also see the mode shapes
        let want = if kind == ModelKind::Rigid { 9 } else { 30 };
        assert!(
            planform_in >= want,
            "{kind:?}: {planform_in} planform/shape parameters reach A"
        );
    }
}

/// `flexdyn sensitivity FILE --of 'residue(q_cb,delta_3,aeroelastic_1)'
/// --params geometry.flaps[0].y_in` on Geri: the exact derivative (aero
/// hook in `evaluate::design`) against a central difference of f64
/// analyses of re-derived vehicles; tolerance 1e-5 relative (step 1e-5 ft).
#[test]
fn residue_gradient_with_respect_to_a_flap_edge_is_exact() {
    use flexdyn::model::ModelKind;
    let v = flexdyn::load(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/geri.toml")).unwrap();
    let out = vec!["residue(q_cb,delta_3,aeroelastic_1)".to_string()];
    // flap layout (B only) and a mode-shape value (A, through the derived
    // aeroelastic tables)
    for p in [
        "geometry.flaps[2].y_in",
        "geometry.flaps[2].chord",
        "modes[0].shape.twist[20]",
    ] {
        let params = vec![p.to_string()];
        let j =
            flexdyn::evaluate::sensitivity::jacobian(&v, ModelKind::Elastic, &out, Some(&params))
                .unwrap();
        let x = v.param(p).unwrap();
        let h = 1e-5;
        let f = |s: f64| {
            let w = flexdyn::aero::derive(&v.with_param(p, x + s * h).unwrap()).unwrap();
            flexdyn::evaluate::sensitivity::jacobian(&w, ModelKind::Elastic, &out, Some(&[]))
                .unwrap()
                .values[0]
        };
        let fd = (f(1.0) - f(-1.0)) / (2.0 * h);
        let g = j.jac[(0, 0)];
        assert!(g != 0.0);
        assert!(
            (g - fd).abs() <= 1e-5 * g.abs(),
            "{p}: exact {g}, finite difference {fd}"
        );
    }
}
