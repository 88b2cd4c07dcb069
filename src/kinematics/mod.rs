//! Kinematics: forward kinematics of the joint tree, the ellipsoid constraint solve, markers and
//! the angle measures.

pub mod angles;
pub mod constraint;
pub mod forward;

pub use constraint::{ConstraintError, ConstraintSolver};
pub use forward::{Chains, Frames};
