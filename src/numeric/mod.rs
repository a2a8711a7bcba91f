//! Small numerical building blocks shared by the analyses.
//!
//! * [`grid`]: linear and log-spaced grids with exact ends.
//! * [`maximize`]: the one 1-D maximiser of the crate (Brent's method),
//!   used by the growth peak search (`growth`) and the speed-mixture peak
//!   search (`optimize`).
//! * [`par`]: parallel maps whose closure is a trait object (rayon's
//!   machinery compiled once per result type, not once per call site).
//! * `linalg`: small dense real linear algebra (least squares by
//!   Householder QR with column pivoting, the eigenvalues of a general
//!   real matrix), for the vector fit (`fit`) and the causal ring's
//!   relaxation fit (`track::moving`).

pub(crate) mod grid;
pub(crate) mod linalg;
pub(crate) mod maximize;
pub(crate) mod par;
