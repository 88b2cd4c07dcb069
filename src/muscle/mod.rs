//! Hill-type musculotendon units: the curve sets and the fibre–tendon equilibrium.

pub mod curves;
pub mod equilibrium;
pub mod sensitivity;
pub mod table;

pub use curves::Curves;
pub use equilibrium::{EquilibriumError, State, Unit};
pub use sensitivity::{FibreAtForce, ForceDerivatives};

use crate::format::document::TendonModel;
use crate::model::Muscle;

impl Unit {
    /// The unit of a compiled muscle, with its current parameters.
    pub fn of(m: &Muscle) -> Unit {
        Unit {
            optimal_fiber_length: m.optimal_fiber_length.value,
            tendon_slack_length: m.tendon_slack_length.value,
            max_isometric_force: m.max_isometric_force(),
            pennation_angle: m.pennation_angle,
            curves: Curves {
                set: m.curves,
                tendon_strain_at_fom: m.tendon_strain_at_fom,
            },
            rigid_tendon: m.tendon == TendonModel::Rigid,
        }
    }
}
