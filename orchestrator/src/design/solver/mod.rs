//! The solver: Algorithm 1 of seed 002 (progress function, tangent convex program, Armijo
//! line search) over any [`DesignFunction`]. It sees designs, values and tangent pieces,
//! never an FMU, a simulation or a problem file.

mod bfgs;
pub mod error;
pub mod feasible_set;
pub mod function;
pub mod optimizer;
pub mod qp;
pub mod solution;
pub mod tangent;
