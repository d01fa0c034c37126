//! A 4x4 matrix given on the command line (`--world-from-lidar`), then the rigid-transform
//! check.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(m) = pipeline::fusion::parse_matrix(text)
    {
        let _ = pipeline::fusion::isometry_from_matrix(m);
    }
});
