//! A scenario file: TOML, then every field's validation and the scene's construction.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = scenarios::Scenario::from_toml(text, "fuzz.toml", &scenarios::EmbeddedSource);
    }
});
