//! Pictures of fused maps: horizontal slices (figures 66-70) and occupied-state views
//! (figures 63-65).

use crate::EvalError;
use crate::output::atomic_write;
use pipeline::Point3;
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
    paint_slice(space, z, px_per_m, true, |k, li| {
        Some(match states.levels[k][li] {
            VoxelState::Occupied => OCCUPIED,
            VoxelState::Free => FREE,
            VoxelState::Unknown => UNKNOWN,
        })
    })
}

/// Paints the horizontal slice through height `z` of the space, `px_per_m` pixels per metre:
/// x to the right, y up, every level at its own resolution, the coarsest first (finer levels
/// on top); each voxel in `colour(level, linear index)` (none: left as it is), its top and
/// left edges blended with grey where `grid_lines` and the voxel is at least 4 px wide;
/// outside the space white.
fn paint_slice(
    space: &FusionSpace,
    z: f64,
    px_per_m: f64,
    grid_lines: bool,
    colour: impl Fn(usize, usize) -> Option<[u8; 3]>,
) -> image::RgbImage {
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
                let Some(colour) = colour(k, grid.linear([ix, iy, iz])) else {
                    continue;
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
                        let c = if grid_lines && edge && px1 - px0 >= 4 {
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

/// Draws `text` on `img` at pixel `(x, y)` (top left) in the embedded font.
fn draw_texts(img: &mut image::RgbImage, texts: &[(String, i32, i32, u32)]) -> Result<(), EvalError> {
    use plotters::prelude::*;
    let fail = |m: String| EvalError::Figure {
        path: std::path::PathBuf::from("fusion view"),
        message: m,
    };
    crate::figures::register_font().map_err(fail)?;
    let (w, h) = img.dimensions();
    let backend = BitMapBackend::with_buffer(img.as_mut(), (w, h));
    let root = backend.into_drawing_area();
    for (text, x, y, size) in texts {
        root.draw(&Text::new(
            text.clone(),
            (*x, *y),
            ("sans-serif", *size as f64).into_font().color(&BLACK),
        ))
        .map_err(|e| fail(e.to_string()))?;
    }
    root.present().map_err(|e| fail(e.to_string()))?;
    Ok(())
}

/// The world (x, y) of the lower-left corner of the slice images of `space`, m.
pub fn slice_origin(space: &FusionSpace) -> [f64; 2] {
    let outer = &space.levels()[space.levels().len() - 1];
    [outer.origin[0], outer.origin[1]]
}

/// A top-down view framed by axes in metres: ticks every metre along x (bottom) and y (left),
/// labelled with the world coordinate; `origin_m` is the world (x, y) of the image's lower-left
/// corner.
pub fn with_metre_axes(
    view: &image::RgbImage,
    origin_m: [f64; 2],
    px_per_m: f64,
) -> Result<image::RgbImage, EvalError> {
    let (left, bottom, top, right) = (34u32, 30u32, 16u32, 8u32);
    let (w, h) = view.dimensions();
    let mut img = image::RgbImage::from_pixel(w + left + right, h + top + bottom, image::Rgb(OUTSIDE));
    image::imageops::overlay(&mut img, view, i64::from(left), i64::from(top));
    let mut texts = Vec::new();
    let tick = image::Rgb([0, 0, 0]);
    let first_x = origin_m[0].ceil() as i64;
    let last_x = (origin_m[0] + w as f64 / px_per_m).floor() as i64;
    for xm in first_x..=last_x {
        let px = left as i64 + ((xm as f64 - origin_m[0]) * px_per_m).round() as i64;
        for dy in 0..5 {
            if (0..img.width() as i64).contains(&px) {
                img.put_pixel(px as u32, top + h + dy, tick);
            }
        }
        texts.push((format!("{xm}"), px as i32 - 4, (top + h + 6) as i32, 11));
    }
    let first_y = origin_m[1].ceil() as i64;
    let last_y = (origin_m[1] + h as f64 / px_per_m).floor() as i64;
    for ym in first_y..=last_y {
        // y up: image row 0 is the largest y.
        let py = top as i64 + h as i64 - ((ym as f64 - origin_m[1]) * px_per_m).round() as i64;
        for dx in 0..5 {
            if (0..img.height() as i64).contains(&py) {
                img.put_pixel(left - 1 - dx, py as u32, tick);
            }
        }
        texts.push((format!("{ym}"), 6, py as i32 - 6, 11));
    }
    texts.push((
        "x (m)".into(),
        (left + w / 2) as i32 - 12,
        (top + h + 17) as i32,
        11,
    ));
    texts.push(("y (m)".into(), 2, 0, 11));
    draw_texts(&mut img, &texts)?;
    Ok(img)
}

/// An occupied view with the scale of its shading below it: lighter is closer, from 0 to
/// `max_m` metres (the shading of [`occupied_view`]).
pub fn with_distance_scale(view: &image::RgbImage, max_m: f64) -> Result<image::RgbImage, EvalError> {
    let (w, h) = view.dimensions();
    let bar = 10u32;
    let mut img = image::RgbImage::from_pixel(w, h + bar + 18, image::Rgb(OUTSIDE));
    image::imageops::overlay(&mut img, view, 0, 0);
    let x0 = 4u32;
    let x1 = w.saturating_sub(4).max(x0 + 1);
    for x in x0..x1 {
        let d = (x - x0) as f64 / (x1 - x0) as f64 * max_m;
        let shade = distance_shade(d, max_m);
        for y in h + 3..h + 3 + bar {
            img.put_pixel(x, y, image::Rgb([shade, shade, shade]));
        }
    }
    let mut texts = Vec::new();
    let step = if max_m > 6.0 { 3.0 } else { 1.0 };
    let mut d = 0.0;
    while d <= max_m + 1e-9 {
        let x = x0 as f64 + d / max_m * (x1 - x0) as f64;
        texts.push((format!("{d:.0}"), x as i32 - 3, (h + bar + 4) as i32, 11));
        d += step;
    }
    texts.push((
        "distance (m)".into(),
        (w / 2) as i32 - 30,
        (h + bar + 4) as i32,
        11,
    ));
    draw_texts(&mut img, &texts)?;
    Ok(img)
}

/// The grey level of an occupied voxel `d` metres from the eye (lighter when closer).
fn distance_shade(d: f64, max_m: f64) -> u8 {
    (255.0 * (1.0 - (d / max_m).min(1.0)).powf(0.7)).clamp(40.0, 255.0) as u8
}

/// Reach of the shading of [`occupied_view`], m.
pub const VIEW_SHADE_M: f64 = 9.0;

/// Writes an RGB image as PNG (atomically).
pub fn write_rgb(path: &Path, img: &image::RgbImage) -> Result<(), EvalError> {
    atomic_write(path, |p| img.save(p).map_err(|e| EvalError::format(p, e)))
}

/// A slice view comparing a map with truth for one state (the slice figures 66-70): voxels
/// indicated and true in the state's strong colour, true but not indicated in its pale
/// colour, indicated but not true in black, neither in light grey; outside the space white.
pub fn slice_compare(
    space: &FusionSpace,
    indicated: &StateMap,
    truth: &StateMap,
    state: VoxelState,
    z: f64,
    px_per_m: f64,
) -> image::RgbImage {
    let (strong, pale) = match state {
        VoxelState::Occupied => ([200, 30, 30], [245, 180, 180]),
        _ => ([40, 150, 70], [180, 230, 190]),
    };
    paint_slice(space, z, px_per_m, false, |k, li| {
        if space.is_covered(k, li) {
            return None;
        }
        let (i, t) = (indicated.levels[k][li] == state, truth.levels[k][li] == state);
        Some(match (i, t) {
            (true, true) => strong,
            (false, true) => pale,
            (true, false) => [0, 0, 0],
            (false, false) => UNKNOWN,
        })
    })
}

/// Where an occupied view's eye is from the LIDAR, in words, by its offset along x (m):
/// `behind the LIDAR`, `ahead of the LIDAR` or `at the LIDAR`.
///
/// ```
/// assert_eq!(eval::fusion_view::side_of_lidar(-1.0), "behind the LIDAR");
/// assert_eq!(eval::fusion_view::side_of_lidar(0.45), "ahead of the LIDAR");
/// ```
pub fn side_of_lidar(offset_x_m: f64) -> &'static str {
    if offset_x_m < 0.0 {
        "behind the LIDAR"
    } else if offset_x_m > 0.0 {
        "ahead of the LIDAR"
    } else {
        "at the LIDAR"
    }
}

/// The occupied voxels seen from `eye` looking along +x (figures 63-65): a pinhole view of
/// `width` x `height` pixels with horizontal field of view `hfov_deg`; each pixel shows the
/// nearest occupied voxel on its ray (finest level where levels overlap), lighter when closer,
/// on black.
pub fn occupied_view(
    space: &FusionSpace,
    states: &StateMap,
    eye: Point3<f64>,
    width: u32,
    height: u32,
    hfov_deg: f64,
) -> image::RgbImage {
    use rayon::prelude::*;
    let f = (width as f64 / 2.0) / (hfov_deg.to_radians() / 2.0).tan();
    let outer = &space.levels()[space.levels().len() - 1];
    let reach = {
        let hi = outer.max_corner();
        (0..3)
            .map(|a| (hi[a] - outer.origin[a]).powi(2))
            .sum::<f64>()
            .sqrt()
            + 1.0
    };
    let rows: Vec<Vec<u8>> = (0..height)
        .into_par_iter()
        .map(|py| {
            let mut row = vec![0u8; width as usize * 3];
            for px in 0..width {
                // Image right is world -y, image up is world +z.
                let dx = 1.0;
                let dy = -((px as f64 + 0.5) - width as f64 / 2.0) / f;
                let dz = -((py as f64 + 0.5) - height as f64 / 2.0) / f;
                let n = (dx * dx + dy * dy + dz * dz).sqrt();
                let to = Point3::new(
                    eye[0] + dx / n * reach,
                    eye[1] + dy / n * reach,
                    eye[2] + dz / n * reach,
                );
                let mut nearest = f64::INFINITY;
                for (k, grid) in space.levels().iter().enumerate() {
                    pipeline::traverse_segment(grid, eye, to, |index, s0, _| {
                        if s0 < nearest {
                            let li = grid.linear(index);
                            if !space.is_covered(k, li) && states.levels[k][li] == VoxelState::Occupied {
                                nearest = s0;
                            }
                        }
                    });
                }
                if nearest.is_finite() {
                    let shade = distance_shade(nearest, VIEW_SHADE_M);
                    let i = px as usize * 3;
                    row[i..i + 3].copy_from_slice(&[shade, shade, shade]);
                }
            }
            row
        })
        .collect();
    image::RgbImage::from_raw(width, height, rows.concat())
        .unwrap_or_else(|| image::RgbImage::new(width, height))
}

/// Images on a grid with a caption above each and a title line on top.
pub fn compose_grid(
    title: &str,
    cells: &[(String, image::RgbImage)],
    cols: usize,
) -> Result<image::RgbImage, EvalError> {
    use plotters::prelude::*;
    let cols = cols.max(1);
    let (cw, ch) = cells.iter().fold((1u32, 1u32), |(w, h), (_, i)| {
        (w.max(i.width()), h.max(i.height()))
    });
    let (label, pad, head) = (20u32, 6u32, 28u32);
    let rows = cells.len().div_ceil(cols) as u32;
    let (w, h) = (
        cols as u32 * (cw + pad) + pad,
        head + rows * (ch + label + pad) + pad,
    );
    let mut canvas = image::RgbImage::from_pixel(w, h, image::Rgb([255, 255, 255]));
    for (n, (_, img)) in cells.iter().enumerate() {
        let (c, r) = ((n % cols) as u32, (n / cols) as u32);
        let (x0, y0) = (pad + c * (cw + pad), head + r * (ch + label + pad) + label);
        image::imageops::overlay(&mut canvas, img, i64::from(x0), i64::from(y0));
    }
    crate::figures::register_font().map_err(|m| EvalError::Figure {
        path: std::path::PathBuf::from(title),
        message: m,
    })?;
    {
        let backend = BitMapBackend::with_buffer(canvas.as_mut(), (w, h));
        let root = backend.into_drawing_area();
        let fail = |e: String| EvalError::Figure {
            path: std::path::PathBuf::from(title),
            message: e,
        };
        root.draw(&Text::new(
            title.to_string(),
            (pad as i32, 6),
            ("sans-serif", 18).into_font().color(&BLACK),
        ))
        .map_err(|e| fail(e.to_string()))?;
        for (n, (caption, _)) in cells.iter().enumerate() {
            let (c, r) = ((n % cols) as u32, (n / cols) as u32);
            let (x0, y0) = (pad + c * (cw + pad), head + r * (ch + label + pad) + 3);
            root.draw(&Text::new(
                caption.clone(),
                (x0 as i32, y0 as i32),
                ("sans-serif", 14).into_font().color(&BLACK),
            ))
            .map_err(|e| fail(e.to_string()))?;
        }
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    Ok(canvas)
}
