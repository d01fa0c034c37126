//! A constants table (`scenarios/data/constants.toml`'s format).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = scenarios::constants::parse(text, "fuzz.toml");
    }
});
