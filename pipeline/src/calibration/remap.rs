//! Image remapping: every output pixel samples the input at given coordinates (bilinear).

use crate::Image;
use rayon::prelude::*;

/// For every output pixel, where to sample the input (row, column); NaN = outside.
#[derive(Clone, Debug, PartialEq)]
pub struct Remap {
    width: usize,
    height: usize,
    coords: Vec<(f32, f32)>,
}

impl Remap {
    /// A map of `width` x `height` output pixels from a function of (row, column).
    pub fn from_fn(width: usize, height: usize, f: impl Fn(f64, f64) -> Option<(f64, f64)>) -> Self {
        let coords = (0..height)
            .flat_map(|u| (0..width).map(move |v| (u, v)))
            .map(|(u, v)| f(u as f64, v as f64).map_or((f32::NAN, f32::NAN), |(a, b)| (a as f32, b as f32)))
            .collect();
        Self {
            width,
            height,
            coords,
        }
    }

    /// The source coordinates of output pixel (`u`, `v`).
    pub fn source(&self, u: usize, v: usize) -> (f32, f32) {
        self.coords[u * self.width + v]
    }

    /// Samples `input` bilinearly at every output pixel; outside the input, `fill`.
    pub fn apply(&self, input: &Image<f32>, fill: f32) -> Image<f32> {
        let (w, h) = (input.width() as isize, input.height() as isize);
        let mut out = Image::filled(self.width, self.height, fill);
        out.as_mut_slice()
            .par_chunks_mut(self.width)
            .zip(self.coords.par_chunks(self.width))
            .for_each(|(row, coords)| {
                for (o, &(su, sv)) in row.iter_mut().zip(coords) {
                    if !(su.is_finite() && sv.is_finite()) {
                        continue;
                    }
                    let (u0, v0) = (su.floor() as isize, sv.floor() as isize);
                    if u0 < -1 || v0 < -1 || u0 >= h || v0 >= w {
                        continue;
                    }
                    let (fu, fv) = (su - u0 as f32, sv - v0 as f32);
                    let px = |u: isize, v: isize| {
                        input.get(u.clamp(0, h - 1) as usize, v.clamp(0, w - 1) as usize)
                    };
                    let top = px(u0, v0) * (1.0 - fv) + px(u0, v0 + 1) * fv;
                    let bottom = px(u0 + 1, v0) * (1.0 - fv) + px(u0 + 1, v0 + 1) * fv;
                    *o = top * (1.0 - fu) + bottom * fu;
                }
            });
        out
    }
}
