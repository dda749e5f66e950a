//! The numerical building blocks every layer above uses: integrators
//! ([`ode`]), bracketed root finding ([`roots`]) and quadrature
//! ([`quadrature`]). Nothing here knows about the actuator.

pub mod ode;
pub mod quadrature;
pub mod roots;
