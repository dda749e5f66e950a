//! The physics of the actuator, floor by floor as in the paper: the MR
//! fluid ([`fluid`], eqs. 1–2), one multi-disk clutch ([`clutch`], eqs.
//! 3–6), the antagonistic pair ([`actuator`], eq. 7) and the coils'
//! magnetic circuits ([`magnetic`], eq. 8).

pub mod actuator;
pub mod clutch;
pub mod fluid;
pub mod magnetic;
