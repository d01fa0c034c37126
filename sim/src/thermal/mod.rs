//! Surfaces that heat: the scene's surfaces cut into patches, each with one-dimensional
//! transient conduction through its material, driven by convection from the local gas and
//! radiation from the smoke, the other surfaces and the openings, integrated from the start of
//! the experiment.

mod compartment;
mod conduction;
mod heating;
mod patches;
mod properties;
mod radiation;
mod texture;

pub use compartment::{Room, alpert_ceiling_jet_excess_k, mqh_lining_coefficient_kw_m2k};
pub use conduction::{FaceFlux, Slab, SlabGrid, SlabScratch, erfc};
pub use heating::{
    HeatAt, HeatHistory, HeatingConfig, MAX_HEAT_RECORD_VALUES, MAX_SOURCE_PAIRS, SurfaceHeating,
    natural_convection_h,
};
pub use patches::{MAX_PATCHES, Patch, SurfacePatches};
pub use properties::{BackFace, PRESETS, ThermalPreset, ThermalProperties};
pub use radiation::{
    PlanckMeanTable, REFLECTION_BAND, STEFAN_BOLTZMANN, SurfaceRadiance, hemisphere_directions,
    incident_along, planck_mean_mass_absorption, through_smoke, transmittance,
};
pub use texture::{PatchTexture, TextureSpec};
