//! A PNG image read as a grayscale intensity image.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = pipeline::io::decode_gray(data, "fuzz.png".as_ref());
});
