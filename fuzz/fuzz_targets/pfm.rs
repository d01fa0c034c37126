//! A PFM float image, then the intensity-image check.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(image) = pipeline::io::parse_pfm(data, "fuzz.pfm".as_ref()) {
        let _ = image.require_finite("fuzz.pfm".as_ref());
    }
});
