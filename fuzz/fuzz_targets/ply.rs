//! A PLY file, ASCII or binary little-endian.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = pipeline::io::parse_ply(data, "fuzz.ply".as_ref());
});
