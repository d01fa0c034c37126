//! A separation curve file (`distance_m,intensity`), then a threshold lookup.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(curve) = pipeline::fusion::ThresholdCurve::parse(text, "fuzz.csv".as_ref())
    {
        let _ = curve.threshold(2.0);
    }
});
