//! The numerical building blocks every layer above uses: integrators
//! ([`ode`]), bracketed root finding ([`roots`]), quadrature
//! ([`quadrature`]), the discrete Fourier transform ([`fft`]) and the
//! optimisers ([`lm`]: Levenberg–Marquardt for least squares; [`compass`]: a
//! derivative-free search over a box). Each says whether it converged.
//! Nothing here knows about the actuator.

pub mod compass;
pub mod fft;
pub mod lm;
pub mod ode;
pub mod quadrature;
pub mod roots;
