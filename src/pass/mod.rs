//! One pass of a wheel over the rail: stages I-III of figure 1 for a single
//! pass at speed ratio `a` (pass speed a V).
//!
//! * [`transfer`]: the pass transfer function A(s; a) of eq (7)-(9), its
//!   frequency response and the n-pass product of eq (10).
//! * [`receptance`]: the same A written on wheel and rail receptances, with
//!   no modes (a real track).
//! * [`filter`]: the contact filter H(k) of the Hertz patch.
//! * [`convolution`]: the same filter along x, as a convolution (direct or
//!   by FFT, whichever costs less).
//! * [`train`]: the pass of a train, its wheels coupled through the rail's
//!   transfer receptance.
//! * [`time_domain`]: the same pass integrated along the rail (eq 1, eq 4),
//!   exactly for a piecewise-linear profile.
//! * [`moving`]: a wheel rolling over a modelled track (the ring of
//!   [`crate::track::moving`]) in the time domain, on the same mode steps.
pub mod convolution;
pub mod moving;
pub mod receptance;
pub mod time_domain;
pub mod train;
pub mod transfer;

/// The contact filter, a leaf of the library ([`crate::contact_filter`]),
/// at its old path.
pub use crate::contact_filter as filter;
pub use crate::contact_filter::ContactFilter;
pub use receptance::ReceptanceTransfer;
pub use transfer::PassTransfer;
