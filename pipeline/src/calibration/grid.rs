//! Estimating radial distortion and focal length from an image of a grid target: a cold metal
//! grid in front of a warm screen (section 3.2.3, figure 21), by the plumb-line principle: the
//! grid's straight bars must image as straight lines once distortion is removed.

use super::RadialDistortion;
use crate::{Image, PipelineError};

/// The target: square grid of dark bars, parallel to the image plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridTarget {
    /// Distance between bar centres, m.
    pub pitch_m: f64,
    /// Distance from the camera to the grid plane, m.
    pub distance_m: f64,
}

/// The estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridCalibration {
    /// Focal length, px.
    pub focal_px: f64,
    /// Radial distortion.
    pub distortion: RadialDistortion,
    /// Root-mean-square distance of the undistorted bar points from their fitted lines, px.
    pub rms_px: f64,
    /// Bars used (horizontal + vertical).
    pub lines: usize,
}

/// Points on one bar, in pixel coordinates (row, column).
type Line = Vec<(f64, f64)>;

/// Centres of the dark runs along one scan line, with a run-length limit.
fn run_centres(values: impl Iterator<Item = f32>, threshold: f32, max_run: usize, out: &mut Vec<f64>) {
    out.clear();
    let mut start = None;
    for (k, x) in values.enumerate() {
        match (x < threshold, start) {
            (true, None) => start = Some(k),
            (false, Some(s)) => {
                if k - s <= max_run {
                    out.push((s + k - 1) as f64 * 0.5);
                }
                start = None;
            }
            _ => {}
        }
    }
}

/// Groups the run centres of successive scan lines into bars by continuity.
fn track(
    samples: &[(usize, Vec<f64>)],
    max_jump: f64,
    max_gap: usize,
    min_points: usize,
) -> Vec<Vec<(usize, f64)>> {
    let mut open: Vec<Vec<(usize, f64)>> = Vec::new();
    let mut done = Vec::new();
    for (scan, centres) in samples {
        let mut used = vec![false; centres.len()];
        let mut next_open = Vec::new();
        for mut line in open.drain(..) {
            let (last_scan, last) = *line.last().unwrap_or(&(0, f64::NAN));
            let best = centres
                .iter()
                .enumerate()
                .filter(|(i, _)| !used[*i])
                .map(|(i, c)| (i, (c - last).abs()))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match best {
                Some((i, d)) if d <= max_jump => {
                    used[i] = true;
                    line.push((*scan, centres[i]));
                    next_open.push(line);
                }
                // Bars crossing this one hide it for up to a bar's width.
                _ if scan - last_scan <= max_gap => next_open.push(line),
                _ => done.push(line),
            }
        }
        for (i, c) in centres.iter().enumerate() {
            if !used[i] {
                next_open.push(vec![(*scan, *c)]);
            }
        }
        open = next_open;
    }
    done.extend(open);
    done.retain(|l| l.len() >= min_points);
    done
}

/// Residual of points from their least-squares line (total least squares), sum of squares.
fn line_residual(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in points {
        let (dx, dy) = (p.0 - mx, p.1 - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    // The smaller eigenvalue of the scatter matrix.
    let tr = sxx + syy;
    let det = sxx * syy - sxy * sxy;
    0.5 * (tr - (tr * tr - 4.0 * det).max(0.0).sqrt())
}

/// Estimates focal length and radial distortion (k1, k2) from one image of the grid target,
/// the principal point at the image centre and square pixels assumed: bars are the dark runs
/// (below the midpoint of the 2nd and 98th percentiles) traced along rows and columns; (k1, k2)
/// minimise the bars' straightness residual after undistortion (coordinate descent on a
/// shrinking step), and the focal length follows from the undistorted spacing of the bars
/// nearest the centre (`f = spacing x distance / pitch`); the two are iterated.
pub fn calibrate_from_grid(
    image: &Image<f32>,
    target: &GridTarget,
) -> Result<GridCalibration, PipelineError> {
    let (w, h) = (image.width(), image.height());
    let (lines, n_vertical) = bar_lines(image)?;
    let (cx, cy) = ((w as f64 - 1.0) / 2.0, (h as f64 - 1.0) / 2.0);
    let undistorted = |lines: &[Line], f: f64, d: &RadialDistortion| -> Vec<Line> {
        lines
            .iter()
            .map(|l| {
                l.iter()
                    .map(|&(u, v)| {
                        let (x, y) = d.undistort((v - cx) / f, (u - cy) / f);
                        (cy + f * y, cx + f * x)
                    })
                    .collect()
            })
            .collect()
    };
    let cost = |f: f64, d: &RadialDistortion| -> f64 {
        undistorted(&lines, f, d).iter().map(|l| line_residual(l)).sum()
    };
    // Focal length from the spacing of the two vertical bars nearest the centre.
    let spacing = |f: f64, d: &RadialDistortion| -> f64 {
        let u = undistorted(&lines[..n_vertical], f, d);
        let mut xs: Vec<f64> = u
            .iter()
            .map(|l| l.iter().map(|p| p.1).sum::<f64>() / l.len() as f64)
            .collect();
        xs.sort_by(f64::total_cmp);
        let i = xs.partition_point(|&x| x < cx).clamp(1, xs.len() - 1);
        xs[i] - xs[i - 1]
    };
    let mut f = w as f64;
    let mut d = RadialDistortion { k1: 0.0, k2: 0.0 };
    for _ in 0..4 {
        f = spacing(f, &d) * target.distance_m / target.pitch_m;
        let mut step = 0.1;
        while step > 1e-5 {
            let mut improved = false;
            for (dk1, dk2) in [(step, 0.0), (-step, 0.0), (0.0, step), (0.0, -step)] {
                let trial = RadialDistortion {
                    k1: d.k1 + dk1,
                    k2: d.k2 + dk2,
                };
                if cost(f, &trial) < cost(f, &d) {
                    d = trial;
                    improved = true;
                }
            }
            if !improved {
                step *= 0.5;
            }
        }
    }
    let points: usize = lines.iter().map(|l| l.len()).sum();
    Ok(GridCalibration {
        focal_px: f,
        distortion: d,
        rms_px: (cost(f, &d) / points.max(1) as f64).sqrt(),
        lines: lines.len(),
    })
}

/// The grid's bars as tracked lines of pixel points (row, column): the vertical bars first
/// (run centres along each row), then the horizontal ones (along each column), with the number
/// of vertical ones; at least two bars each way.
fn bar_lines(image: &Image<f32>) -> Result<(Vec<Line>, usize), PipelineError> {
    let (w, h) = (image.width(), image.height());
    let mut sorted: Vec<f32> = image.as_slice().to_vec();
    sorted.sort_by(f32::total_cmp);
    let at = |q: f64| sorted[((sorted.len() - 1) as f64 * q) as usize];
    let threshold = 0.5 * (at(0.02) + at(0.98));
    let max_run = (w.min(h) / 8).max(3);
    // Vertical bars: run centres along each row; horizontal bars: along each column.
    let mut scratch = Vec::new();
    let rows: Vec<(usize, Vec<f64>)> = (0..h)
        .map(|u| {
            run_centres(image.row(u).iter().copied(), threshold, max_run, &mut scratch);
            (u, scratch.clone())
        })
        .collect();
    let cols: Vec<(usize, Vec<f64>)> = (0..w)
        .map(|v| {
            run_centres((0..h).map(|u| image.get(u, v)), threshold, max_run, &mut scratch);
            (v, scratch.clone())
        })
        .collect();
    let min_points = h.min(w) / 4;
    let mut lines: Vec<Line> = track(&rows, 2.0, max_run, min_points)
        .into_iter()
        .map(|l| l.into_iter().map(|(u, v)| (u as f64, v)).collect())
        .collect();
    let n_vertical = lines.len();
    lines.extend(
        track(&cols, 2.0, max_run, min_points)
            .into_iter()
            .map(|l| l.into_iter().map(|(v, u)| (u, v as f64)).collect::<Line>()),
    );
    if n_vertical < 2 || lines.len() - n_vertical < 2 {
        return Err(PipelineError::invalid(
            "grid",
            format!(
                "{n_vertical} vertical and {} horizontal bars",
                lines.len() - n_vertical
            ),
            "the image must show at least two bars each way",
        ));
    }
    Ok((lines, n_vertical))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Renders a cold grid (dark bars 0.02 m wide, pitch 0.1 m) 1 m in front of a warm screen,
    /// seen through a lens with focal length `f` and distortion `d`.
    fn grid_image(w: usize, h: usize, f: f64, d: RadialDistortion) -> Image<f32> {
        let (cx, cy) = ((w as f64 - 1.0) / 2.0, (h as f64 - 1.0) / 2.0);
        let mut img = Image::filled(w, h, 9000.0_f32);
        for u in 0..h {
            for v in 0..w {
                let (x, y) = d.undistort((v as f64 - cx) / f, (u as f64 - cy) / f);
                let on_bar = |c: f64| {
                    let m = (c / 0.1 + 0.25).rem_euclid(1.0);
                    m < 0.2
                };
                if on_bar(x) || on_bar(y) {
                    img.set(u, v, 7000.0);
                }
            }
        }
        img
    }

    /// Property: the distortion and focal length of a synthetic grid image are recovered
    /// (k1 within 0.02, focal length within 2%), and a plain image is refused.
    #[test]
    fn recovers_distortion_and_focal_length() {
        let truth = RadialDistortion { k1: -0.15, k2: 0.02 };
        let img = grid_image(320, 256, 360.0, truth);
        let c = calibrate_from_grid(
            &img,
            &GridTarget {
                pitch_m: 0.1,
                distance_m: 1.0,
            },
        )
        .unwrap();
        assert!((c.distortion.k1 - truth.k1).abs() < 0.02, "{c:?}");
        assert!((c.focal_px / 360.0 - 1.0).abs() < 0.02, "{c:?}");
        assert!(c.rms_px < 0.5, "{c:?}");
        let plain = Image::filled(64, 48, 1.0_f32);
        assert!(
            calibrate_from_grid(
                &plain,
                &GridTarget {
                    pitch_m: 0.1,
                    distance_m: 1.0
                }
            )
            .is_err()
        );
    }
}
