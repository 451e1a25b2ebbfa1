//! Wheel-rail contact: the contact geometry of the wheel and rail profiles, the Hertz normal
//! law, Kalker's creep coefficients, FASTSIM, the creep band of rail modes, the roughness
//! profiles read at the contact, and the wear they cause.

pub mod creep_band;
pub mod fastsim;
pub mod geometry;
pub mod hertz;
pub mod kalker;
pub mod profile;
pub mod wear;
