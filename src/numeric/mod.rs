//! Small numerical building blocks shared by the analyses.
//!
//! * [`maximize`]: the one 1-D maximiser of the crate (Brent's method),
//!   used by the growth peak search (`growth`) and the speed-mixture peak
//!   search (`optimize`).

pub(crate) mod maximize;
