//! Disparity fill-in by diamond morphology (section 3.2.5).

use crate::{Image, PipelineError};

/// Fills holes of a disparity map (section 3.2.5): around every pixel, the most prevalent
/// valid disparity in the diamond of radius `diamond_radius` (the pixels with
/// `|du| + |dv| <= radius`) is found; if it covers at least `threshold` of the diamond's
/// pixels, the diamond's invalid pixels take that disparity. Votes are counted on the input
/// map, so filling does not cascade; valid matches are never changed. Invalid pixels are
/// non-finite.
///
/// ```
/// use pipeline::{Image, stereo::fill_in_diamond};
/// let mut d = Image::filled(9, 9, 12.0_f32);
/// d.set(4, 4, f32::INFINITY);
/// let filled = fill_in_diamond(&d, 2, 0.5).unwrap();
/// assert_eq!(filled.get(4, 4), 12.0);
/// ```
pub fn fill_in_diamond(
    disparity: &Image<f32>,
    diamond_radius: usize,
    threshold: f64,
) -> Result<Image<f32>, PipelineError> {
    if diamond_radius == 0 {
        return Err(PipelineError::invalid(
            "diamond_radius",
            diamond_radius,
            "must be at least 1",
        ));
    }
    if !(threshold > 0.0 && threshold <= 1.0) {
        return Err(PipelineError::invalid(
            "threshold",
            threshold,
            "must lie in (0, 1]",
        ));
    }
    let (w, h) = (disparity.width() as isize, disparity.height() as isize);
    let r = diamond_radius as isize;
    let offsets: Vec<(isize, isize)> = (-r..=r)
        .flat_map(|du| (-r..=r).map(move |dv| (du, dv)))
        .filter(|(du, dv)| du.abs() + dv.abs() <= r)
        .collect();
    let need = (threshold * offsets.len() as f64).ceil() as usize;
    let mut out = disparity.clone();
    let mut votes: Vec<(u32, usize)> = Vec::with_capacity(offsets.len());
    for u in 0..h {
        for v in 0..w {
            votes.clear();
            let mut holes = false;
            for &(du, dv) in &offsets {
                let (uu, vv) = (u + du, v + dv);
                if uu < 0 || vv < 0 || uu >= h || vv >= w {
                    continue;
                }
                let d = disparity.get(uu as usize, vv as usize);
                if !d.is_finite() {
                    holes = true;
                    continue;
                }
                let key = d.to_bits();
                match votes.iter_mut().find(|e| e.0 == key) {
                    Some(e) => e.1 += 1,
                    None => votes.push((key, 1)),
                }
            }
            if !holes {
                continue;
            }
            let Some(&(key, count)) = votes.iter().max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0))) else {
                continue;
            };
            if count < need {
                continue;
            }
            let value = f32::from_bits(key);
            for &(du, dv) in &offsets {
                let (uu, vv) = (u + du, v + dv);
                if uu >= 0
                    && vv >= 0
                    && uu < h
                    && vv < w
                    && !disparity.get(uu as usize, vv as usize).is_finite()
                {
                    out.set(uu as usize, vv as usize, value);
                }
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: isolated holes inside a region are filled with its disparity; a region too
    /// sparse for the threshold is left alone; valid pixels never change.
    #[test]
    fn fills_dense_regions_only() {
        let mut d = Image::filled(12, 12, f32::INFINITY);
        for u in 0..6 {
            for v in 0..12 {
                if (u + v) % 5 != 0 {
                    d.set(u, v, 9.0);
                }
            }
        }
        d.set(9, 9, 3.0);
        let out = fill_in_diamond(&d, 1, 0.6).unwrap();
        assert_eq!(out.get(2, 3), 9.0); // (2 + 3) % 5 == 0 was a hole
        assert!(out.get(9, 8).is_infinite()); // the lone 3 cannot reach 60% of a diamond
        assert_eq!(out.get(9, 9), 3.0);
        for u in 0..12 {
            for v in 0..12 {
                if d.get(u, v).is_finite() {
                    assert_eq!(out.get(u, v), d.get(u, v));
                }
            }
        }
        assert!(fill_in_diamond(&d, 0, 0.5).is_err());
        assert!(fill_in_diamond(&d, 2, 1.5).is_err());
    }
}
