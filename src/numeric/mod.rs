//! Small numerical building blocks shared by the analyses.
//!
//! * [`grid`]: linear and log-spaced grids with exact ends.
//! * [`maximize`]: the one 1-D maximiser of the crate (Brent's method),
//!   used by the growth peak search (`growth`) and the speed-mixture peak
//!   search (`optimize`).
//! * [`par`]: parallel maps whose closure is a trait object (rayon's
//!   machinery compiled once per result type, not once per call site).

pub(crate) mod grid;
pub(crate) mod maximize;
pub(crate) mod par;
