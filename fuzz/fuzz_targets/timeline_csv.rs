//! A timeline CSV (`t_s,<value>` rows), under each value bound the scenarios use.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sim::{Timeline, ValueBound};

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        for bound in [
            ValueBound::Any,
            ValueBound::AtLeast(0.0),
            ValueBound::Above(-273.15),
        ] {
            if let Ok((t, _)) = Timeline::parse_csv_within(text, "fuzz.csv", bound) {
                let _ = t.value_at(1.0);
            }
        }
    }
});
