//! An experiment configuration (`--config FILE`): the first byte picks the chapter's format.
#![no_main]
use libfuzzer_sys::fuzz_target;
use scenarios::experiments::{AppASmoke, Ch2, Ch3, Ch4};

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    match which % 4 {
        0 => drop(AppASmoke::from_toml(text, "fuzz.toml")),
        1 => drop(Ch2::from_toml(text, "fuzz.toml")),
        2 => drop(Ch3::from_toml(text, "fuzz.toml")),
        _ => drop(Ch4::from_toml(text, "fuzz.toml")),
    }
});
