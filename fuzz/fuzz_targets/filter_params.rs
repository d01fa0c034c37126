//! A filter name and its `key=value` parameters (one a line after the name), then the filter
//! on a small image (and a stream of three for temporal filters).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut lines = text.lines();
    let Some(name) = lines.next() else {
        return;
    };
    let params: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once('='))
        .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
        .collect();
    let Ok(filter) = pipeline::filter::build(name.trim(), &params) else {
        return;
    };
    let frames: Vec<pipeline::Image<f32>> = (0..filter.frames_needed().min(4))
        .map(|k| {
            let mut image = pipeline::Image::filled(24, 16, 100.0_f32);
            for (i, x) in image.as_mut_slice().iter_mut().enumerate() {
                *x += ((i * 7 + k * 13) % 17) as f32;
            }
            image
        })
        .collect();
    let refs: Vec<&pipeline::Image<f32>> = frames.iter().collect();
    let _ = filter.apply(&refs);
});
