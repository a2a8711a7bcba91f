//! The lumped layers of a rail chain: the data of
//! `m_w --k_c-- m_1 --k_1-- m_2 --k_2-- ... m_N --k_N-- ground`
//! (docs/model.md; the chain's modes are `physical::lumped`, its receptance
//! on a real track `pass::receptance`).
//!
//! A leaf of the library: the physical derivation and the pass on
//! receptances both read layers; [`crate::physical::Layer`] and
//! [`crate::physical::lumped::Layer`] are the same type at its old paths.

/// One lumped layer of the rail chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layer {
    /// Mass of the layer, kg.
    pub mass: f64,
    /// Stiffness of the spring beneath it (to the next layer or to the
    /// ground), N/m.
    pub stiffness: f64,
}
