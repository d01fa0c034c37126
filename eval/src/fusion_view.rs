//! Pictures of fused maps: horizontal slices (figures 66-70) and occupied-state views
//! (figures 63-65).

use crate::EvalError;
use crate::output::atomic_write;
use pipeline::fusion::{FusionSpace, StateMap, VoxelState};
use std::path::Path;

/// Colours of the states in slice views.
const OCCUPIED: [u8; 3] = [200, 30, 30];
const FREE: [u8; 3] = [60, 170, 80];
const UNKNOWN: [u8; 3] = [215, 215, 215];
const OUTSIDE: [u8; 3] = [255, 255, 255];
const GRID: [u8; 3] = [150, 150, 150];

/// A top-down view of the horizontal slice through height `z`: x to the right, y up, every
/// level drawn at its own resolution with finer levels on top; occupied red, free green,
/// unknown grey, outside the space white. `px_per_m` pixels per metre.
pub fn slice_image(space: &FusionSpace, states: &StateMap, z: f64, px_per_m: f64) -> image::RgbImage {
    let outer = &space.levels()[space.levels().len() - 1];
    let hi = outer.max_corner();
    let (w, h) = (
        ((hi[0] - outer.origin[0]) * px_per_m).ceil().max(1.0) as u32,
        ((hi[1] - outer.origin[1]) * px_per_m).ceil().max(1.0) as u32,
    );
    let mut img = image::RgbImage::from_pixel(w, h, image::Rgb(OUTSIDE));
    for (k, grid) in space.levels().iter().enumerate().rev() {
        let iz = ((z - grid.origin[2]) / grid.voxel_size[2]).floor();
        if iz < 0.0 || iz >= grid.dims[2] as f64 {
            continue;
        }
        let iz = iz as usize;
        for iy in 0..grid.dims[1] {
            for ix in 0..grid.dims[0] {
                let li = grid.linear([ix, iy, iz]);
                let colour = match states.levels[k][li] {
                    VoxelState::Occupied => OCCUPIED,
                    VoxelState::Free => FREE,
                    VoxelState::Unknown => UNKNOWN,
                };
                let (lo, vhi) = grid.voxel_bounds([ix, iy, iz]);
                let px0 = ((lo[0] - outer.origin[0]) * px_per_m).round() as i64;
                let px1 = ((vhi[0] - outer.origin[0]) * px_per_m).round() as i64;
                // y up: image row 0 is the largest y.
                let py0 = ((hi[1] - vhi[1]) * px_per_m).round() as i64;
                let py1 = ((hi[1] - lo[1]) * px_per_m).round() as i64;
                for py in py0.max(0)..py1.min(h as i64) {
                    for px in px0.max(0)..px1.min(w as i64) {
                        let edge = px == px0 || py == py0;
                        let c = if edge && px1 - px0 >= 4 {
                            blend(colour, GRID)
                        } else {
                            colour
                        };
                        img.put_pixel(px as u32, py as u32, image::Rgb(c));
                    }
                }
            }
        }
    }
    img
}

fn blend(a: [u8; 3], b: [u8; 3]) -> [u8; 3] {
    std::array::from_fn(|i| ((a[i] as u16 + b[i] as u16) / 2) as u8)
}

/// Writes an RGB image as PNG (atomically).
pub fn write_rgb(path: &Path, img: &image::RgbImage) -> Result<(), EvalError> {
    atomic_write(path, |p| img.save(p).map_err(|e| EvalError::io(p, e)))
}
