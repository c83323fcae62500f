//! The Burgess et al. reactive whole-body QP baseline (paper §V-B, Table I row 1).

pub mod controller;
pub mod manipulability;
pub mod params;
pub mod qp;

pub use controller::{BurgessController, BurgessFactory, Phase};
pub use params::BurgessParams;
