//! The SQP iteration state: an argmin [`State`], fully serializable so that
//! argmin checkpoints capture everything the next iteration needs (iterate,
//! derivatives, multipliers, Hessian model, merit penalty, history, counts).

use crate::optimize::kkt::KktResidual;
use crate::optimize::problem::{Constraint, Derivatives, Variable};
use crate::optimize::solution::{BestPoint, Evaluations, IterationRecord, Status};
use argmin::core::{Problem, State, TerminationReason, TerminationStatus};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::time::Duration;

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct SqpState {
    /// Variables and constraints as declared by the problem at start.
    pub variables: Vec<Variable>,
    pub constraints: Vec<Constraint>,
    /// Start point (after projection into the bounds).
    pub x0: Vec<f64>,
    /// Current iterate and its values and first derivatives.
    pub x: Vec<f64>,
    pub objective: f64,
    pub constraint_values: Vec<f64>,
    pub gradient: Vec<f64>,
    /// Constraint Jacobian, row-major `m x n`.
    pub jacobian: Vec<f64>,
    /// Multipliers of the last QP (constraints, bounds).
    pub lambda: Vec<f64>,
    pub nu: Vec<f64>,
    /// Damped-BFGS Hessian model, row-major `n x n` (unused with the exact Hessian).
    pub hessian: Vec<f64>,
    /// The BFGS model has been scaled once (Shanno-Phua initial scaling).
    pub hessian_scaled: bool,
    /// l1 merit penalty parameter.
    pub penalty: f64,
    /// Constraint and bound rows active in the last QP (exact-Hessian convexification).
    pub active_constraints: Vec<bool>,
    pub active_bounds: Vec<bool>,
    /// Scaled KKT residual at `x` with `lambda`, `nu`.
    pub kkt: KktResidual,
    pub objective_initial: f64,
    pub violation: f64,
    pub iter: u64,
    pub max_iters: u64,
    pub evaluations: Evaluations,
    counts: HashMap<String, u64>,
    /// Set when the solver decides to stop (converged or failed).
    pub status: Option<Status>,
    pub message: String,
    pub best: Option<BestPoint>,
    pub history: Vec<IterationRecord>,
    /// Consecutive line-search failures (BFGS reset in between).
    pub line_search_failures: u32,
    #[serde(skip)]
    time: Option<Duration>,
    #[serde(skip)]
    termination: TerminationStatus,
}

impl SqpState {
    pub fn n(&self) -> usize {
        self.x.len()
    }
    pub fn m(&self) -> usize {
        self.constraint_values.len()
    }
    pub fn jacobian_matrix(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(self.m(), self.n(), &self.jacobian)
    }
    pub fn hessian_matrix(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(self.n(), self.n(), &self.hessian)
    }
    pub(crate) fn set_hessian(&mut self, b: &DMatrix<f64>) {
        self.hessian = b.transpose().iter().copied().collect();
    }
    /// Sets `x` and its derivatives.
    pub(crate) fn set_point(&mut self, x: Vec<f64>, d: Derivatives) {
        self.x = x;
        self.objective = d.values.objective;
        self.constraint_values = d.values.constraints;
        self.gradient = d.gradient;
        self.jacobian = d.jacobian.transpose().iter().copied().collect();
    }
    /// Maximum number of iterations (the argmin `Executor` reads it).
    #[must_use]
    pub fn max_iters(mut self, iters: u64) -> Self {
        self.max_iters = iters;
        self
    }
    /// Records a stop decided by the solver.
    pub(crate) fn stop(&mut self, status: Status, message: impl Into<String>) {
        self.status = Some(status);
        self.message = message.into();
    }
    pub(crate) fn count(&mut self, key: &str) {
        *self.counts.entry(key.to_string()).or_insert(0) += 1;
    }
}

impl State for SqpState {
    type Param = Vec<f64>;
    type Float = f64;

    fn new() -> Self {
        SqpState {
            max_iters: u64::MAX,
            penalty: 1.0,
            ..Default::default()
        }
    }
    /// Best-point bookkeeping is done by the solver (it knows feasibility).
    fn update(&mut self) {}
    fn get_param(&self) -> Option<&Vec<f64>> {
        Some(&self.x)
    }
    fn get_best_param(&self) -> Option<&Vec<f64>> {
        self.best.as_ref().map(|b| &b.x)
    }
    fn get_max_iters(&self) -> u64 {
        self.max_iters
    }
    fn increment_iter(&mut self) {
        self.iter += 1;
    }
    fn get_iter(&self) -> u64 {
        self.iter
    }
    fn get_cost(&self) -> f64 {
        self.objective
    }
    /// Best *feasible* objective (`+inf` while none is known).
    fn get_best_cost(&self) -> f64 {
        self.best.as_ref().map_or(f64::INFINITY, |b| b.objective)
    }
    fn get_target_cost(&self) -> f64 {
        f64::NEG_INFINITY
    }
    /// Counts are kept in the state itself (they survive a resume).
    fn func_counts<O>(&mut self, _problem: &Problem<O>) {}
    fn get_func_counts(&self) -> &HashMap<String, u64> {
        &self.counts
    }
    fn time(&mut self, time: Option<Duration>) -> &mut Self {
        self.time = time;
        self
    }
    fn get_time(&self) -> Option<Duration> {
        self.time
    }
    fn get_last_best_iter(&self) -> u64 {
        self.best.as_ref().map_or(0, |b| b.iteration)
    }
    fn is_best(&self) -> bool {
        self.best.as_ref().is_some_and(|b| b.iteration == self.iter)
    }
    fn terminate_with(mut self, reason: TerminationReason) -> Self {
        self.termination = TerminationStatus::Terminated(reason);
        self
    }
    fn get_termination_status(&self) -> &TerminationStatus {
        &self.termination
    }
    fn get_termination_reason(&self) -> Option<&TerminationReason> {
        match &self.termination {
            TerminationStatus::Terminated(r) => Some(r),
            TerminationStatus::NotTerminated => None,
        }
    }
}
