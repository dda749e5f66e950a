//! The closed loop, floor 2 of the core: the plant ([`plant`]: link, clutch
//! pair, magnetic circuits; paper eqs. 7–8), the control law
//! ([`controller`]: the PD of eq. 9 / Fig. 7), how the loop is clocked
//! ([`clock`]: continuous, model.md §4, or the rig's sampled loop, §11),
//! what loads the link ([`load`]: gravity, a wall; §13),
//! what drives it ([`excitation`]: a position reference of [`reference`],
//! a current pulse), and the three together ([`Model`]).
//!
//! The right-hand side is continuous but not smooth: |i| and S switch at
//! i = 0 and the clutch law has kinks at the yield boundaries. It jumps only
//! at the excitation's breakpoints (a step, a ramp's ends, a linear table's
//! knots, pulse edges), where the simulator restarts the integrator.

pub mod clock;
mod closed;
pub mod controller;
pub mod equilibrium;
pub mod excitation;
pub mod load;
pub mod plant;
pub mod realisation;
pub mod reference;
pub mod reference_table;

pub use closed::{Driven, DrivenWithStates, Model, MAX_GAIN};
pub use plant::{Plant, State, FIELD1, FIELD2, POSITION, VELOCITY};
