//! Smoke: optical properties by wavelength from the particles (soot's refractive index and
//! fractal-aggregate optics), smoke fields (uniform layer, hallway two-zone layer,
//! heterogeneous voxel grid), exact optical depth, and the visibility relations of the seed
//! (eq. 1-2, 25-32).

mod aggregate;
mod axis_box;
mod field;
mod optics;
mod refractive_index;
mod superposed;
mod turbulence;
mod two_zone;
mod uniform_layer;
pub mod visibility;
mod voxel_grid;

pub use aggregate::{FractalAggregates, MassCrossSections};
pub use axis_box::AxisBox;
pub use field::{MediumSegment, NoSmoke, Smoke, SmokeField, SmokeSnapshot, SmokeState};
pub use optics::{SmokeKind, SmokeOptics, SubBand, wavelengths};
pub use refractive_index::{RefractiveIndex, SootIndexSet};
pub use superposed::SuperposedField;
pub use turbulence::{MAX_TURBULENCE_VOXELS, Turbulence, TurbulenceAt, TurbulenceSpec};
pub use two_zone::TwoZoneLayer;
pub use uniform_layer::UniformLayer;
pub use voxel_grid::VoxelGridSmoke;
