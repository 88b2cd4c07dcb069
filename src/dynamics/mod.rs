//! Rigid-body dynamics at rest (q̇ = 0): the mass matrix of the chain, and the exercise force as
//! the apparatus constraint's multiplier of the KKT system (docs/method.md §5)
//!
//! ```text
//! [ M  Gᵀ ] [ q̈ ]   [ τ ]
//! [ G  0  ] [ λ  ] = [ 0 ]
//! ```
//!
//! with G the ellipsoid contacts, the held coordinates, the apparatus (no acceleration of the
//! apparatus point along the humeral axis) and the humerus' spin about its own axis.

pub mod apparatus;
pub mod mass_matrix;

pub use apparatus::{Apparatus, ApparatusError};
pub use mass_matrix::{gravity_forces, mass_matrix};
