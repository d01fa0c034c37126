//! A voxel-grid smoke file (`ix,iy,iz,mass_concentration_mg_m3,temperature_c`) on a small grid.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(grid) = pipeline::GridSpec::new(pipeline::Point3::origin(), pipeline::Vector3::repeat(0.1), [8, 6, 4]) else {
        return;
    };
    let _ =
        sim::smoke::VoxelGridSmoke::parse_csv(text, "fuzz.csv", grid, 293.15, sim::Timeline::constant(1.0));
});
