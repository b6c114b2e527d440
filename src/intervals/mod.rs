//! Interval assignment (placeholder while the solver is being built).
pub mod exact;
pub mod milp;
pub mod objective;
pub mod problem;
#[cfg(test)]
pub(crate) mod testing;
