//! Thermal radiometry: Planck's law (seed eq. 24) and its integral over a camera band, exact
//! by converging series and fast by table.

mod band;
mod planck;

pub use band::{Band, BandTable};
pub use planck::{C1_W_UM4_PER_M2_SR, C2_UM_K, spectral_radiance};
