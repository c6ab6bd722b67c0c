//! Feedback effort as an objective (issue 14 part 4): minimize
//! `||K||_F^2 = sum_l gain_l^2 ||blend_l||^2` (the squared size of the
//! static output feedback matrix, rad of command per unit output) subject to
//! a [`DesignProblem`]'s output constraints, e.g. a KS damping margin over
//! a speed range of the closed loop. The design variables are the loops'
//! `feedback[l].gain` / `feedback[l].blend[k]` (and any other parameter);
//! the effort is computed here in closed form, every constraint through the
//! evaluation path.

use super::design_problem::DesignProblem;
use super::problem::{Constraint, Derivatives, EvalError, NlpProblem, Values, Variable};
use crate::analysis::AnalysisError;
use crate::vehicle::ParamPath;

/// Where a variable sits in the feedback loops.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Role {
    Gain(usize),
    Blend(usize, usize),
    Other,
}

/// `minimize ||K||_F^2` over a design problem's variables and constraints
/// (the inner problem's own objective is ignored). The objective is divided
/// by its value at the start (1 when that is 0).
#[derive(Debug, Clone)]
pub struct EffortProblem {
    inner: DesignProblem,
    roles: Vec<Role>,
    scale: f64,
}

impl EffortProblem {
    pub fn new(inner: DesignProblem) -> Result<Self, AnalysisError> {
        let v = inner.design().vehicle();
        if v.feedback.is_empty() {
            return Err(AnalysisError::InvalidArgument(
                "feedback effort: the vehicle has no [[feedback]] loop".into(),
            ));
        }
        let paths = v.param_paths();
        let roles = inner
            .design()
            .variables()
            .iter()
            .map(|var| match paths.get(var.registry_index).map(|p| p.0) {
                Some(ParamPath::Feedback(l, "gain")) => Role::Gain(l),
                Some(ParamPath::FeedbackEntry(l, "blend", k)) => Role::Blend(l, k),
                _ => Role::Other,
            })
            .collect();
        let mut p = EffortProblem {
            inner,
            roles,
            scale: 1.0,
        };
        let x0 = p.inner.x0().to_vec();
        let e0 = p.effort(&x0).0;
        p.scale = if e0 > 0.0 { e0 } else { 1.0 };
        Ok(p)
    }

    /// The objective's divisor: `||K||_F^2` at the start (1 when that is 0).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    pub fn inner(&self) -> &DesignProblem {
        &self.inner
    }

    /// `||K||_F^2` and its gradient w.r.t. the physical variables `x`.
    pub fn effort(&self, x: &[f64]) -> (f64, Vec<f64>) {
        let fb = &self.inner.design().vehicle().feedback;
        let mut gains: Vec<f64> = fb.iter().map(|f| f.gain).collect();
        let mut blends: Vec<Vec<f64>> = fb.iter().map(|f| f.blend.clone()).collect();
        for (r, &xj) in self.roles.iter().zip(x) {
            match *r {
                Role::Gain(l) => gains[l] = xj,
                Role::Blend(l, k) => blends[l][k] = xj,
                Role::Other => {}
            }
        }
        let norm2: Vec<f64> = blends
            .iter()
            .map(|b| b.iter().map(|w| w * w).sum())
            .collect();
        let e = gains.iter().zip(&norm2).map(|(g, n)| g * g * n).sum();
        let grad = self
            .roles
            .iter()
            .map(|r| match *r {
                Role::Gain(l) => 2.0 * gains[l] * norm2[l],
                Role::Blend(l, k) => 2.0 * gains[l] * gains[l] * blends[l][k],
                Role::Other => 0.0,
            })
            .collect();
        (e, grad)
    }

    fn scaled(&self, z: &[f64], d: &mut Derivatives, jac: bool) {
        let x = self.inner.to_physical(z);
        let (e, g) = self.effort(&x);
        d.values.objective = e / self.scale;
        if jac {
            d.gradient = g
                .iter()
                .zip(self.inner.design().variables())
                .map(|(g, v)| g * v.scale / self.scale)
                .collect();
        }
    }
}

impl NlpProblem for EffortProblem {
    fn variables(&self) -> Vec<Variable> {
        self.inner.variables()
    }
    fn constraints(&self) -> Vec<Constraint> {
        self.inner.constraints()
    }
    fn objective_name(&self) -> String {
        "feedback effort ||K||_F^2".into()
    }
    fn values(&self, z: &[f64]) -> Result<Values, EvalError> {
        let v = self.inner.values(z)?;
        let mut d = Derivatives {
            values: v,
            gradient: Vec::new(),
            jacobian: nalgebra::DMatrix::zeros(0, 0),
        };
        self.scaled(z, &mut d, false);
        Ok(d.values)
    }
    fn derivatives(&self, z: &[f64]) -> Result<Derivatives, EvalError> {
        let mut d = self.inner.derivatives(z)?;
        self.scaled(z, &mut d, true);
        Ok(d)
    }
}
