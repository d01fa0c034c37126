//! Smoke: optical properties by wavelength, smoke fields (uniform layer, hallway two-zone
//! layer, heterogeneous voxel grid), exact optical depth, and the visibility relations of the
//! seed (eq. 1-2, 25-32).

mod axis_box;
mod field;
mod optics;
mod two_zone;
mod uniform_layer;
pub mod visibility;
mod voxel_grid;

pub use axis_box::AxisBox;
pub use field::{MediumSegment, NoSmoke, Smoke, SmokeField, SmokeSnapshot, SmokeState};
pub use optics::{SmokeKind, SmokeOptics, wavelengths};
pub use two_zone::TwoZoneLayer;
pub use uniform_layer::UniformLayer;
pub use voxel_grid::VoxelGridSmoke;
