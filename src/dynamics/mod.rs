//! Layer `dynamics`: inverse dynamics (generalized forces from q, q', q'',
//! gravity and external loads) and the equilibrium system C f = r that the
//! recruitment solves.

mod equilibrium;
mod inverse;

pub use equilibrium::{equilibrium, equilibrium_kept, equilibrium_over, Equilibrium, RowNames};
pub use inverse::{inverse_dynamics, MotionState};
