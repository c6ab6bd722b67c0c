//! State-space models of the paper (Section III.B): rigid, fully elastic and
//! static-elastically adjusted (SEA), assembled from a [`Vehicle<T>`](crate::vehicle::Vehicle) for any
//! [`Scalar`] `T`.
//!
//! States, in the paper's order (Eq. 24): `u` (speed unit), `alpha`, `theta`
//! (rad), `q` (rad/s), then `eta_1..n`, `etadot_1..n`. Inputs: one per
//! control, per rad of deflection, then the vertical gust `w_gust` (file
//! speed unit, [`gust`]). Outputs: `u`, `alpha`, `theta`, `q`; when
//! every mode has a `pitch_slope`, the centerbody pitch rate `q_cb` (Eq. 48)
//! and attitude `theta_cb`; for the elastic and SEA models `eta_i`; for the
//! elastic model each elastic contribution `q_cb_elastic_i` (Figure 15).

pub mod accelerometer;
pub mod adjoint;
pub mod adjoint_io;
pub mod assemble;
pub mod derivatives;
pub mod feedback;
pub mod gust;
pub mod loads;
pub mod six_dof;

pub use assemble::{
    assemble, elastic, enters_state_matrix, residualize, rigid, state_matrix, ModelError,
};
pub use derivatives::{sea_derivatives, NondimDerivatives};
pub use feedback::close_loop;

use crate::Scalar;
use nalgebra::DMatrix;
use serde::Serialize;

/// The state vector's layout (paper Eq. 24): `u, alpha, theta, q`, then
/// `eta_1..n`, then `etadot_1..n`. The one place for its index arithmetic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateLayout {
    pub n_modes: usize,
}

impl StateLayout {
    /// Number of rigid-body states (`u, alpha, theta, q`).
    pub const RIGID: usize = 4;
    pub const U: usize = 0;
    pub const ALPHA: usize = 1;
    pub const THETA: usize = 2;
    pub const Q: usize = 3;
    pub fn new(n_modes: usize) -> Self {
        StateLayout { n_modes }
    }
    /// Index of `eta_{i+1}`.
    pub fn eta(&self, i: usize) -> usize {
        Self::RIGID + i
    }
    /// Index of `etadot_{i+1}`.
    pub fn etadot(&self, i: usize) -> usize {
        Self::RIGID + self.n_modes + i
    }
    /// Number of states of the fully elastic model.
    pub fn len(&self) -> usize {
        Self::RIGID + 2 * self.n_modes
    }
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// The unit of a rigid-body state or output as the models name them
/// (`u`, `w` in the file's speed unit `speed`; `h` in its length unit
/// `length`; angles `alpha`, `theta`, `beta`, `phi`, `psi`, `theta_cb` in
/// rad; rates `q`, `p`, `r`, `q_cb`, `q_cb_elastic_i` in rad/s): the one
/// place that knows them (reports, responses, exports). `None` for the
/// modal coordinates and anything else.
pub fn signal_unit(name: &str, speed: &str, length: &str) -> Option<String> {
    match name {
        "u" | "w" | gust::GUST_INPUT => Some(speed.to_string()),
        "h" => Some(length.to_string()),
        "alpha" | "theta" | "theta_cb" | "beta" | "phi" | "psi" => Some("rad".into()),
        "q" | "p" | "r" => Some("rad/s".into()),
        n if n.starts_with("q_cb") || n == "p_cb" => Some("rad/s".into()),
        n if n.starts_with("nz(") || n == crate::vehicle::NZ_CG => Some(format!("{length}/s^2")),
        _ => None,
    }
}

/// Dynamic pressure `qbar = rho V^2 / 2` (paper Table 2): the one place it
/// is formed.
pub fn dynamic_pressure<T: Scalar>(rho: T, speed: T) -> T {
    rho * speed.clone() * speed * 0.5
}

/// Which of the paper's three models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// Rigid body: `u, alpha, theta, q`.
    Rigid,
    /// Fully elastic (nDOF), paper Eq. 24.
    Elastic,
    /// Static-elastically adjusted, paper Eqs. 28-41.
    Sea,
}

impl ModelKind {
    pub const ALL: [ModelKind; 3] = [ModelKind::Rigid, ModelKind::Elastic, ModelKind::Sea];
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Rigid => "rigid",
            ModelKind::Elastic => "elastic",
            ModelKind::Sea => "sea",
        }
    }
    pub fn title(self) -> &'static str {
        match self {
            ModelKind::Rigid => "Rigid",
            ModelKind::Elastic => "Fully elastic",
            ModelKind::Sea => "Static-elastically adjusted",
        }
    }
    /// The kind a name means (case-insensitive; `full`, `fully_elastic`
    /// and `static_elastic` are aliases), if any; [`str::parse`] gives the
    /// typed error.
    fn from_name(s: &str) -> Option<ModelKind> {
        match s.to_ascii_lowercase().as_str() {
            "rigid" => Some(ModelKind::Rigid),
            "elastic" | "full" | "fully_elastic" => Some(ModelKind::Elastic),
            "sea" | "static_elastic" => Some(ModelKind::Sea),
            _ => None,
        }
    }
}

/// Parses `rigid`, `elastic` and `sea` (case-insensitive; `full`,
/// `fully_elastic` and `static_elastic` too), with a typed error naming the
/// valid kinds.
impl std::str::FromStr for ModelKind {
    type Err = ModelError;
    fn from_str(s: &str) -> Result<Self, ModelError> {
        ModelKind::from_name(s.trim())
            .ok_or_else(|| ModelError::UnknownKind(crate::fmt::printable(s, 40)))
    }
}

/// A selection of model kinds as a list writes it (`rigid,sea`, `all`):
/// `all` selects every kind, it is not a kind. Duplicates are dropped, the
/// order of first mention kept.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Selection {
    pub kinds: Vec<ModelKind>,
    /// `all` was given: a caller skips, with a note, a kind that does not
    /// apply (the SEA model of a rigid-only aircraft) instead of failing.
    pub all: bool,
}

impl Selection {
    /// From list items, each a kind or `all`.
    pub fn from_items<S: AsRef<str>>(items: &[S]) -> Result<Self, ModelError> {
        let mut sel = Selection {
            kinds: Vec::new(),
            all: false,
        };
        for s in items {
            let s = s.as_ref().trim();
            let kinds = if s.eq_ignore_ascii_case("all") {
                sel.all = true;
                ModelKind::ALL.to_vec()
            } else {
                vec![ModelKind::from_name(s)
                    .ok_or_else(|| ModelError::UnknownKinds(crate::fmt::printable(s, 40)))?]
            };
            for k in kinds {
                if !sel.kinds.contains(&k) {
                    sel.kinds.push(k);
                }
            }
        }
        Ok(sel)
    }
}

/// A comma-separated list (`rigid,sea`, `all`).
impl std::str::FromStr for Selection {
    type Err = ModelError;
    fn from_str(s: &str) -> Result<Self, ModelError> {
        let items: Vec<&str> = s.split(',').filter(|t| !t.trim().is_empty()).collect();
        Selection::from_items(&items)
    }
}

/// Prints the canonical name (`rigid`, `elastic`, `sea`).
impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A linear time-invariant model `x' = A x + B u`, `y = C x + D u`
/// (paper Eqs. 18-19) with named states, inputs and outputs, and the flight
/// condition it was built at.
#[derive(Debug, Clone)]
pub struct StateSpace<T> {
    pub kind: ModelKind,
    pub a: DMatrix<T>,
    pub b: DMatrix<T>,
    pub c: DMatrix<T>,
    pub d: DMatrix<T>,
    pub states: Vec<String>,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    /// True airspeed of the flight condition.
    pub speed: T,
    /// Air density of the flight condition.
    pub density: T,
}

impl<T: Scalar> StateSpace<T> {
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|o| o == name)
    }
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|o| o == name)
    }
    pub fn state_index(&self, name: &str) -> Option<usize> {
        self.states.iter().position(|o| o == name)
    }
    /// The f64 part of the model.
    pub fn re(&self) -> StateSpace<f64> {
        let m = |x: &DMatrix<T>| x.map(|v| v.re());
        StateSpace {
            kind: self.kind,
            a: m(&self.a),
            b: m(&self.b),
            c: m(&self.c),
            d: m(&self.d),
            states: self.states.clone(),
            inputs: self.inputs.clone(),
            outputs: self.outputs.clone(),
            speed: self.speed.re(),
            density: self.density.re(),
        }
    }
}

#[cfg(test)]
mod kind_tests {
    use super::*;

    #[test]
    fn model_kinds_parse_and_print_their_names() {
        for k in ModelKind::ALL {
            assert_eq!(k.to_string().parse::<ModelKind>(), Ok(k));
            assert_eq!(k.name().to_uppercase().parse::<ModelKind>(), Ok(k));
        }
        assert_eq!("full".parse::<ModelKind>(), Ok(ModelKind::Elastic));
        let e = "all".parse::<ModelKind>().unwrap_err();
        assert_eq!(e, ModelError::UnknownKind("all".into()));
        assert!(e.to_string().contains("expected rigid, elastic or sea"));
    }

    #[test]
    fn all_is_a_selection_of_every_kind_not_a_kind() {
        let s: Selection = "sea, all,rigid".parse().unwrap();
        assert!(s.all);
        // first mention first, no duplicates
        assert_eq!(
            s.kinds,
            [ModelKind::Sea, ModelKind::Rigid, ModelKind::Elastic]
        );
        let s: Selection = "Rigid,sea,rigid".parse().unwrap();
        assert_eq!(
            (s.kinds, s.all),
            (vec![ModelKind::Rigid, ModelKind::Sea], false)
        );
        let e = "rigid,flexible".parse::<Selection>().unwrap_err();
        assert_eq!(e, ModelError::UnknownKinds("flexible".into()));
        assert!(e.to_string().contains("sea or all"));
    }
}
