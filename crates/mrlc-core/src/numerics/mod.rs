//! The numerical building blocks every layer above uses: integrators
//! ([`ode`]), bracketed root finding ([`roots`]), quadrature
//! ([`quadrature`]) and the discrete Fourier transform ([`fft`]). Nothing
//! here knows about the actuator.

pub mod fft;
pub mod ode;
pub mod quadrature;
pub mod roots;
