//! LIDAR pre-processing (section 4.2.4.1, figures 50-51): a spatial outlier filter and the
//! intensity-distance threshold that splits low- from high-attenuation returns.

use super::level_traversal::floor_i64;
use crate::{PipelineError, PointCloud};
use nalgebra::Point3;
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::Path;

/// Radius outlier removal: a point is an outlier when fewer than `min_neighbors` other points
/// lie within `radius_m` of it. Smoke returns are scattered through a volume, surfaces are
/// sampled densely along each scan line, so isolated returns are mostly smoke (figure 50c).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutlierFilter {
    /// Neighbourhood radius, m.
    pub radius_m: f64,
    /// Least number of neighbours to keep a point.
    pub min_neighbors: usize,
}

impl Default for OutlierFilter {
    fn default() -> Self {
        Self {
            radius_m: 0.1,
            min_neighbors: 3,
        }
    }
}

impl OutlierFilter {
    /// For each point, whether it is kept (not an outlier). Non-finite points are outliers.
    pub fn keep(&self, points: &[Point3<f64>]) -> Vec<bool> {
        self.keep_at(points.len(), |i| points[i])
    }

    /// A quick exact proof first: a scanner's cloud keeps neighbouring beams next to each other,
    /// so most surface points already have enough neighbours among the points just before and
    /// after them in the input. Per point, whether those four on each side prove it kept; only
    /// the others need the cell search of [`OutlierFilter::keep_at`].
    fn proven_by_order<F: Fn(usize) -> Point3<f64> + Sync>(&self, n: usize, at: &F) -> Vec<bool> {
        const WINDOW: usize = 4;
        let r2 = self.radius_m * self.radius_m;
        (0..n)
            .into_par_iter()
            .map(|i| {
                let p = &at(i);
                if !finite(p) {
                    return false;
                }
                let mut count = 0;
                for j in i.saturating_sub(WINDOW)..(i + WINDOW + 1).min(n) {
                    let q = &at(j);
                    if j != i && (p - q).norm_squared() <= r2 {
                        count += 1;
                    }
                }
                count >= self.min_neighbors
            })
            .collect()
    }

    /// [`OutlierFilter::keep`] for the `n` points `at(0..n)` (a cloud's positions without
    /// copying them out).
    pub fn keep_at<F: Fn(usize) -> Point3<f64> + Sync>(&self, n: usize, at: F) -> Vec<bool> {
        let r = self.radius_m;
        if !(r > 0.0 && r.is_finite()) || self.min_neighbors == 0 {
            return (0..n).map(|i| finite(&at(i))).collect();
        }
        let r2 = r * r;
        let proven = self.proven_by_order(n, &at);
        if proven.iter().enumerate().all(|(i, &k)| k || !finite(&at(i))) {
            return proven;
        }
        // Cells of edge r, packed into sortable keys. Only the points in the 27 cells around an
        // unproven point can be its neighbours: those are indexed, sorted by cell so each cell
        // is a run of the sorted array, found through a hash map of runs.
        let pack = |p: &Point3<f64>| -> u64 {
            let c = |x: f64| (floor_i64(x / r).clamp(-(1 << 20), (1 << 20) - 1) + (1 << 20)) as u64;
            (c(p[0]) << 42) | (c(p[1]) << 21) | c(p[2])
        };
        let mut own: Vec<u64> = (0..n)
            .filter(|&i| !proven[i])
            .map(&at)
            .filter(finite)
            .map(|p| pack(&p))
            .collect();
        own.sort_unstable();
        own.dedup();
        let needed = CellSet::around(&own);
        let mut order: Vec<(u64, u32)> = (0..n)
            .into_par_iter()
            .filter_map(|i| {
                let p = at(i);
                let key = if finite(&p) { pack(&p) } else { return None };
                needed.contains(key).then_some((key, i as u32))
            })
            .collect();
        order.par_sort_unstable();
        let mut runs: HashMap<u64, (u32, u32), BuildCellHasher> = HashMap::default();
        let mut start = 0;
        for k in 1..=order.len() {
            if k == order.len() || order[k].0 != order[start].0 {
                runs.insert(order[start].0, (start as u32, k as u32));
                start = k;
            }
        }
        let sorted: Vec<Point3<f64>> = order.iter().map(|&(_, i)| at(i as usize)).collect();
        let keep_sorted: Vec<bool> = (0..order.len())
            .into_par_iter()
            .map(|k| {
                let (key, index) = order[k];
                if proven[index as usize] {
                    return true;
                }
                let p = &sorted[k];
                let mut count = 0;
                // The point's own cell first: on a surface it usually holds enough neighbours.
                for d in std::iter::once((0, 0, 0)).chain(NEIGHBOUR_CELLS) {
                    let Some(&(a, b)) = runs.get(&CellSet::neighbour(key, d)) else {
                        continue;
                    };
                    for (j, q) in sorted[a as usize..b as usize].iter().enumerate() {
                        if a as usize + j == k {
                            continue;
                        }
                        let d2 = (p - q).norm_squared();
                        if d2 <= r2 {
                            count += 1;
                            if count >= self.min_neighbors {
                                return true;
                            }
                        }
                    }
                }
                false
            })
            .collect();
        // Points outside the indexed cells are proven (or not finite).
        let mut keep = proven;
        for (&(_, i), &k) in order.iter().zip(&keep_sorted) {
            keep[i as usize] = k;
        }
        keep
    }
}

/// The cells of packed keys (21 bits per axis, as `OutlierFilter::keep_at` packs them) around
/// a set of cells: a bitmap over their bounding box when it is small, a hash set otherwise.
enum CellSet {
    /// Bits over the box `lo..lo + dims` of cell coordinates.
    Dense {
        lo: [u64; 3],
        dims: [u64; 3],
        bits: Vec<u64>,
    },
    /// Any extent.
    Sparse(std::collections::HashSet<u64, BuildCellHasher>),
}

impl CellSet {
    /// Largest bitmap, cells (2 MiB).
    const MAX_DENSE: u64 = 1 << 24;

    fn axes(key: u64) -> [u64; 3] {
        [key >> 42, (key >> 21) & 0x1f_ffff, key & 0x1f_ffff]
    }

    /// The key of the cell `(dx, dy, dz)` away from cell `key`.
    #[inline]
    fn neighbour(key: u64, (dx, dy, dz): (i64, i64, i64)) -> u64 {
        let a = Self::axes(key);
        let add = |v: u64, d: i64| (v as i64 + d) as u64;
        (add(a[0], dx) << 42) | (add(a[1], dy) << 21) | add(a[2], dz)
    }

    /// The 27 cells around each of `cells` (sorted, unique).
    fn around(cells: &[u64]) -> Self {
        let mut lo = [u64::MAX; 3];
        let mut hi = [0u64; 3];
        for &c in cells {
            let a = Self::axes(c);
            for k in 0..3 {
                lo[k] = lo[k].min(a[k].saturating_sub(1));
                hi[k] = hi[k].max(a[k] + 1);
            }
        }
        let dims: [u64; 3] = std::array::from_fn(|k| hi[k].saturating_sub(lo[k]) + 1);
        let volume = dims[0].saturating_mul(dims[1]).saturating_mul(dims[2]);
        if !cells.is_empty() && volume <= Self::MAX_DENSE {
            let mut bits = vec![0u64; volume.div_ceil(64) as usize];
            for &c in cells {
                let a = Self::axes(c);
                for dz in 0..3 {
                    for dy in 0..3 {
                        for dx in 0..3 {
                            let (x, y, z) = (
                                a[0] + dx - 1 - lo[0],
                                a[1] + dy - 1 - lo[1],
                                a[2] + dz - 1 - lo[2],
                            );
                            let i = x + dims[0] * (y + dims[1] * z);
                            bits[(i / 64) as usize] |= 1 << (i % 64);
                        }
                    }
                }
            }
            return Self::Dense { lo, dims, bits };
        }
        let mut set: std::collections::HashSet<u64, BuildCellHasher> = Default::default();
        for &c in cells {
            for d in std::iter::once((0, 0, 0)).chain(NEIGHBOUR_CELLS) {
                set.insert(Self::neighbour(c, d));
            }
        }
        Self::Sparse(set)
    }

    #[inline]
    fn contains(&self, key: u64) -> bool {
        match self {
            Self::Dense { lo, dims, bits } => {
                let a = Self::axes(key);
                let (Some(x), Some(y), Some(z)) = (
                    a[0].checked_sub(lo[0]),
                    a[1].checked_sub(lo[1]),
                    a[2].checked_sub(lo[2]),
                ) else {
                    return false;
                };
                if x >= dims[0] || y >= dims[1] || z >= dims[2] {
                    return false;
                }
                let i = x + dims[0] * (y + dims[1] * z);
                bits[(i / 64) as usize] & (1 << (i % 64)) != 0
            }
            Self::Sparse(set) => set.contains(&key),
        }
    }
}

/// The 26 cells around a cell.
const NEIGHBOUR_CELLS: [(i64, i64, i64); 26] = {
    let mut out = [(0, 0, 0); 26];
    let mut n = 0;
    let mut k = 0;
    while k < 27 {
        let (dx, dy, dz) = ((k % 3) as i64 - 1, ((k / 3) % 3) as i64 - 1, (k / 9) as i64 - 1);
        if !(dx == 0 && dy == 0 && dz == 0) {
            out[n] = (dx, dy, dz);
            n += 1;
        }
        k += 1;
    }
    out
};

/// A fast multiplicative hash for integer cell keys (the standard SipHash is built to resist
/// adversarial keys, which point clouds are not).
#[derive(Clone, Copy, Default)]
struct BuildCellHasher;

impl std::hash::BuildHasher for BuildCellHasher {
    type Hasher = CellHasher;
    fn build_hasher(&self) -> CellHasher {
        CellHasher(0)
    }
}

struct CellHasher(u64);

impl std::hash::Hasher for CellHasher {
    fn finish(&self) -> u64 {
        // The multiply leaves the low bits depending on the key's low bits only (one cell
        // axis): fold the well-mixed high bits down, since hash tables index by the low bits.
        self.0 ^ (self.0 >> 29)
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_i64(&mut self, x: i64) {
        self.write_u64(x as u64);
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }
}

/// The intensity-distance threshold curve of figure 50: returns below it are
/// high-attenuation. Fitted to the lower envelope of a clear-condition cloud: the distances are
/// binned (equal widths in log distance), each bin's `quantile` of intensity taken, smoothed by
/// a running median of three bins, scaled by `margin`, and joined piecewise-linearly in
/// log-log coordinates (constant beyond the first and last knot). The seed leaves the curve's
/// shape open; this one follows the data without assuming a law.
///
/// ```
/// use pipeline::fusion::ThresholdCurve;
/// let curve = ThresholdCurve::from_knots(vec![(1.0, 1000.0), (4.0, 100.0)]).unwrap();
/// assert!((curve.threshold(2.0) - 316.2).abs() < 0.1);
/// assert!(curve.is_low_attenuation(2.0, 400.0));
/// assert!(!curve.is_low_attenuation(2.0, 200.0));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ThresholdCurve {
    /// (distance m, intensity) knots, distances increasing.
    knots: Vec<(f64, f64)>,
    /// The knots' logarithms.
    log_knots: Vec<(f64, f64)>,
    /// The curve every [`TABLE_STEP_M`] from the first knot.
    table: Vec<f64>,
}

/// Spacing of the threshold table, m.
pub const TABLE_STEP_M: f64 = 0.002;

/// Options of [`ThresholdCurve::fit`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveFit {
    /// Distance bins.
    pub bins: usize,
    /// Intensity quantile per bin taken as the envelope.
    pub quantile: f64,
    /// Factor applied to the envelope.
    pub margin: f64,
    /// Least points in a bin to make a knot.
    pub min_points: usize,
}

impl Default for CurveFit {
    fn default() -> Self {
        Self {
            bins: 24,
            quantile: 0.005,
            margin: 0.9,
            min_points: 20,
        }
    }
}

impl ThresholdCurve {
    /// A curve through the given knots (distances strictly increasing, both positive).
    pub fn from_knots(knots: Vec<(f64, f64)>) -> Result<Self, PipelineError> {
        if knots.is_empty() {
            return Err(PipelineError::invalid(
                "threshold curve",
                "no knots",
                "needs at least one knot",
            ));
        }
        for (k, &(d, i)) in knots.iter().enumerate() {
            if !(d.is_finite() && d > 0.0 && i.is_finite() && i > 0.0) {
                return Err(PipelineError::invalid(
                    &format!("threshold curve knot {k}"),
                    format!("({d}, {i})"),
                    "distance and intensity must be finite and > 0",
                ));
            }
            if k > 0 && d <= knots[k - 1].0 {
                return Err(PipelineError::invalid(
                    &format!("threshold curve knot {k}"),
                    d,
                    "distances must increase",
                ));
            }
        }
        let log_knots = knots.iter().map(|&(d, i)| (d.ln(), i.ln())).collect();
        let mut curve = Self {
            knots,
            log_knots,
            table: Vec::new(),
        };
        let (d0, d1) = (curve.knots[0].0, curve.knots[curve.knots.len() - 1].0);
        let n = (((d1 - d0) / TABLE_STEP_M).ceil() as usize).clamp(1, 200_000);
        curve.table = (0..=n)
            .map(|k| curve.threshold(d0 + k as f64 * TABLE_STEP_M))
            .collect();
        Ok(curve)
    }

    /// Fits the curve to a clear-condition cloud (distances from its origin).
    pub fn fit(cloud: &PointCloud, options: &CurveFit) -> Result<Self, PipelineError> {
        let samples: Vec<(f64, f64)> = cloud
            .points
            .iter()
            .filter_map(|p| {
                let r = (p.position - cloud.origin).norm();
                let i = f64::from(p.intensity);
                (r.is_finite() && r > 0.0 && i.is_finite() && i > 0.0).then_some((r, i))
            })
            .collect();
        if samples.len() < options.min_points.max(2) {
            return Err(PipelineError::invalid(
                "baseline cloud",
                format!("{} usable points", samples.len()),
                "too few returns with positive distance and intensity to fit the threshold curve",
            ));
        }
        // (A bin of no points has no quantile: min_points 0 would index an empty bin.)
        if !(options.bins >= 1
            && (0.0..1.0).contains(&options.quantile)
            && options.margin > 0.0
            && options.min_points >= 1)
        {
            return Err(PipelineError::invalid(
                "curve fit",
                format!("{options:?}"),
                "needs bins >= 1, 0 <= quantile < 1, margin > 0, min_points >= 1",
            ));
        }
        let (lo, hi) = samples
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(a, b), &(r, _)| (a.min(r), b.max(r)));
        let (llo, lhi) = (lo.ln(), hi.ln() + 1e-9);
        let width = ((lhi - llo) / options.bins as f64).max(1e-9);
        let mut bins: Vec<Vec<(f64, f64)>> = vec![Vec::new(); options.bins];
        for &(r, i) in &samples {
            let b = (((r.ln() - llo) / width) as usize).min(options.bins - 1);
            bins[b].push((r.ln(), i.ln()));
        }
        let mut raw: Vec<(f64, f64)> = Vec::new();
        for mut bin in bins.into_iter().filter(|b| b.len() >= options.min_points) {
            bin.sort_by(|a, b| a.1.total_cmp(&b.1));
            let q = bin[((bin.len() - 1) as f64 * options.quantile).floor() as usize].1;
            let centre = bin.iter().map(|x| x.0).sum::<f64>() / bin.len() as f64;
            raw.push((centre, q));
        }
        if raw.is_empty() {
            return Err(PipelineError::invalid(
                "baseline cloud",
                format!("{} points", samples.len()),
                "no distance bin holds enough points to fit the threshold curve",
            ));
        }
        let knots = (0..raw.len())
            .map(|k| {
                let mut w: Vec<f64> = raw[k.saturating_sub(1)..(k + 2).min(raw.len())]
                    .iter()
                    .map(|x| x.1)
                    .collect();
                w.sort_by(f64::total_cmp);
                let median = w[w.len() / 2];
                (raw[k].0.exp(), median.exp() * options.margin)
            })
            .collect();
        Self::from_knots(knots)
    }

    /// The threshold intensity at a distance.
    pub fn threshold(&self, distance_m: f64) -> f64 {
        self.log_threshold(distance_m.ln()).exp()
    }

    /// `ln(threshold)` at `ln(distance)`: linear between the knots in log-log coordinates.
    fn log_threshold(&self, ln_d: f64) -> f64 {
        let k = &self.log_knots;
        if ln_d <= k[0].0 {
            return k[0].1;
        }
        if ln_d >= k[k.len() - 1].0 {
            return k[k.len() - 1].1;
        }
        let j = k.partition_point(|x| x.0 <= ln_d);
        let ((d0, i0), (d1, i1)) = (k[j - 1], k[j]);
        i0 + (ln_d - d0) / (d1 - d0) * (i1 - i0)
    }

    /// Whether a return is at or above the curve (by a table of the curve every
    /// [`TABLE_STEP_M`], interpolated linearly; between knots the curve is smooth, so the
    /// difference from [`ThresholdCurve::threshold`] is below 1e-5 relative).
    pub fn is_low_attenuation(&self, distance_m: f64, intensity: f64) -> bool {
        let x = (distance_m - self.knots[0].0) / TABLE_STEP_M;
        let thr = if x <= 0.0 {
            self.table[0]
        } else if x >= (self.table.len() - 1) as f64 {
            self.table[self.table.len() - 1]
        } else {
            let i = x as usize;
            let t = x - i as f64;
            self.table[i] + t * (self.table[i + 1] - self.table[i])
        };
        intensity >= thr
    }

    /// The knots.
    pub fn knots(&self) -> &[(f64, f64)] {
        &self.knots
    }

    /// Writes the curve as CSV `distance_m,intensity`.
    pub fn save(&self, path: &Path) -> Result<(), PipelineError> {
        let mut text = String::from("distance_m,intensity\n");
        for (d, i) in &self.knots {
            text.push_str(&format!("{d},{i}\n"));
        }
        let tmp = path.with_extension("csv.partial");
        std::fs::write(&tmp, text).map_err(|e| PipelineError::file(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| PipelineError::file(path, e))
    }

    /// Reads a curve written by [`ThresholdCurve::save`].
    pub fn load(path: &Path) -> Result<Self, PipelineError> {
        let text = std::fs::read_to_string(path).map_err(|e| PipelineError::file(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses the text of a curve file (header `distance_m,intensity`, then one knot a line);
    /// `path` names it in errors, with the line.
    pub fn parse(text: &str, path: &Path) -> Result<Self, PipelineError> {
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, h)) if h.trim() == "distance_m,intensity" => {}
            _ => {
                return Err(PipelineError::file(
                    path,
                    "line 1: expected the header distance_m,intensity",
                ));
            }
        }
        let mut knots = Vec::new();
        for (n, line) in lines {
            if line.trim().is_empty() {
                continue;
            }
            let parse = |s: Option<&str>| s.and_then(|x| x.trim().parse::<f64>().ok());
            let mut f = line.split(',');
            match (parse(f.next()), parse(f.next()), f.next()) {
                (Some(d), Some(i), None) if d.is_finite() && d > 0.0 && i.is_finite() && i > 0.0 => {
                    if let Some(&(prev, _)) = knots.last()
                        && d <= prev
                    {
                        return Err(PipelineError::file(
                            path,
                            format!("line {}: distance {d} does not increase (previous {prev})", n + 1),
                        ));
                    }
                    knots.push((d, i));
                }
                (Some(d), Some(i), None) => {
                    return Err(PipelineError::file(
                        path,
                        format!(
                            "line {}: distance {d} and intensity {i} must be finite numbers > 0",
                            n + 1
                        ),
                    ));
                }
                _ => {
                    return Err(PipelineError::file(
                        path,
                        format!("line {}: expected two numbers, got {line:?}", n + 1),
                    ));
                }
            }
        }
        Self::from_knots(knots).map_err(|e| PipelineError::file(path, e))
    }
}

/// The low- and high-attenuation clouds of figure 51.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Separation {
    /// Per input point: in the low-attenuation cloud.
    pub low: Vec<bool>,
    /// Per input point: removed as a spatial outlier (then it is in neither cloud).
    pub outlier: Vec<bool>,
}

impl Separation {
    /// Positions of the low-attenuation points.
    pub fn low_points(&self, cloud: &PointCloud) -> Vec<Point3<f64>> {
        cloud
            .points
            .iter()
            .zip(&self.low)
            .filter(|&(_, &l)| l)
            .map(|(p, _)| p.position)
            .collect()
    }

    /// Per-point values (a moving sensor's emitters, say) of the low-attenuation points, in
    /// the order of [`Separation::low_points`].
    pub fn low_of<T: Copy>(&self, values: &[T]) -> Vec<T> {
        values
            .iter()
            .zip(&self.low)
            .filter(|&(_, &l)| l)
            .map(|(v, _)| *v)
            .collect()
    }

    /// Per-point values of the high-attenuation points, in the order of
    /// [`Separation::high_points`].
    pub fn high_of<T: Copy>(&self, values: &[T]) -> Vec<T> {
        values
            .iter()
            .zip(self.low.iter().zip(&self.outlier))
            .filter(|&(_, (&l, &o))| !l && !o)
            .map(|(v, _)| *v)
            .collect()
    }

    /// Positions of the high-attenuation points (below the curve, not outliers).
    pub fn high_points(&self, cloud: &PointCloud) -> Vec<Point3<f64>> {
        cloud
            .points
            .iter()
            .zip(self.low.iter().zip(&self.outlier))
            .filter(|&(_, (&l, &o))| !l && !o)
            .map(|(p, _)| p.position)
            .collect()
    }
}

/// Figure 51: spatial outlier removal, then the threshold curve. Outliers are dropped from both
/// clouds (they are neither trusted as surfaces nor used for free space).
pub fn separate(cloud: &PointCloud, filter: &OutlierFilter, curve: &ThresholdCurve) -> Separation {
    let keep = filter.keep_at(cloud.points.len(), |i| cloud.points[i].position);
    let low = cloud
        .points
        .par_iter()
        .zip(&keep)
        .map(|(p, &k)| {
            let r = (p.position - cloud.origin).norm();
            k && curve.is_low_attenuation(r, f64::from(p.intensity))
        })
        .collect();
    Separation {
        low,
        outlier: keep.iter().map(|k| !k).collect(),
    }
}

/// Whether every coordinate of `p` is finite (a point the filter can place).
#[inline]
fn finite(p: &Point3<f64>) -> bool {
    p.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{LidarPoint, ReturnLabel};

    fn point(position: [f64; 3], intensity: f32, label: ReturnLabel) -> LidarPoint {
        LidarPoint {
            position: Point3::from(position),
            range_m: (position[0].powi(2) + position[1].powi(2) + position[2].powi(2)).sqrt(),
            intensity,
            echo: 0,
            scan: 0,
            beam: 0,
            time_s: 0.0,
            label,
        }
    }

    /// A synthetic cloud: walls sampled densely with intensity ~ 3000 / r^2 (times a random
    /// factor in [0.5, 1.5]), and smoke returns scattered near the sensor with weak
    /// intensities.
    fn synthetic(seed: u64, smoke: usize) -> PointCloud {
        let mut lcg = crate::test_input::Lcg::new(seed);
        let mut next = move || lcg.uniform();
        let mut points = Vec::new();
        for k in 0..20000 {
            let r = 0.8 + 6.0 * (k as f64 / 20000.0);
            let az = (k % 200) as f64 * 0.005 - 0.5;
            let p = [r * az.cos(), r * az.sin(), 0.3 * ((k / 200) % 3) as f64];
            let i = (3000.0 / (r * r) * (0.5 + next())) as f32;
            points.push(point(p, i, ReturnLabel::Surface(1)));
        }
        for _ in 0..smoke {
            let p = [0.5 + 2.0 * next(), 2.0 * next() - 1.0, 1.5 * next()];
            points.push(point(p, (2.0 + 8.0 * next()) as f32, ReturnLabel::Smoke));
        }
        PointCloud {
            points,
            origin: Point3::origin(),
        }
    }

    /// Property: fitted on a clear cloud, the curve keeps almost every wall return of a smoky
    /// cloud and moves almost every smoke return to the high-attenuation cloud.
    #[test]
    fn threshold_curve_separates_known_labels() {
        let clear = synthetic(1, 0);
        let curve = ThresholdCurve::fit(&clear, &CurveFit::default()).unwrap();
        let smoky = synthetic(2, 3000);
        let sep = separate(&smoky, &OutlierFilter::default(), &curve);
        let (mut walls_low, mut walls, mut smoke_low, mut smoke) = (0, 0, 0, 0);
        for (p, &low) in smoky.points.iter().zip(&sep.low) {
            match p.label {
                ReturnLabel::Smoke => {
                    smoke += 1;
                    smoke_low += low as usize;
                }
                _ => {
                    walls += 1;
                    walls_low += low as usize;
                }
            }
        }
        assert!(
            walls_low as f64 > 0.97 * walls as f64,
            "{walls_low} of {walls} walls kept"
        );
        assert!(
            (smoke_low as f64) < 0.01 * smoke as f64,
            "{smoke_low} of {smoke} smoke kept"
        );
    }

    /// Property: the curve round-trips through its file, and bad files and clouds give clear
    /// errors.
    #[test]
    fn save_load_and_errors() {
        let curve = ThresholdCurve::fit(&synthetic(3, 0), &CurveFit::default()).unwrap();
        let dir = std::env::temp_dir().join(format!("smokebench-curve-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("curve.csv");
        curve.save(&path).unwrap();
        let back = ThresholdCurve::load(&path).unwrap();
        for (a, b) in curve.knots().iter().zip(back.knots()) {
            assert!((a.0 - b.0).abs() < 1e-9 * a.0 && (a.1 - b.1).abs() < 1e-9 * a.1);
        }
        std::fs::write(&path, "distance_m,intensity\n1.0,abc\n").unwrap();
        let e = ThresholdCurve::load(&path).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("curve.csv"), "{e}");
        let empty = PointCloud::default();
        assert!(
            ThresholdCurve::fit(&empty, &CurveFit::default())
                .unwrap_err()
                .to_string()
                .contains("baseline")
        );
        // A fit that would take empty bins is refused, not a panic.
        let no_minimum = CurveFit {
            min_points: 0,
            ..CurveFit::default()
        };
        let e = ThresholdCurve::fit(&synthetic(3, 0), &no_minimum)
            .unwrap_err()
            .to_string();
        assert!(e.contains("min_points >= 1"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Property: isolated points are outliers, points on a dense line are not; NaN points are
    /// outliers.
    #[test]
    fn outlier_filter() {
        let mut pts: Vec<Point3<f64>> = (0..50).map(|k| Point3::new(k as f64 * 0.02, 0.0, 0.0)).collect();
        pts.push(Point3::new(5.0, 5.0, 5.0));
        pts.push(Point3::new(f64::NAN, 0.0, 0.0));
        let keep = OutlierFilter::default().keep(&pts);
        assert!(keep[..50].iter().all(|&k| k));
        assert!(!keep[50] && !keep[51]);
    }

    /// Property: the filter keeps exactly the points a brute-force count keeps, on a cloud of
    /// scan lines (mostly proven by their neighbours in order) mixed with scattered points at
    /// distances around the radius, in shuffled blocks (so the cell search does the work),
    /// including points on cell faces and negative coordinates.
    #[test]
    fn outlier_filter_equals_brute_force() {
        let mut lcg = crate::test_input::Lcg::new(7);
        let mut next = move || lcg.uniform();
        let mut pts: Vec<Point3<f64>> = Vec::new();
        for line in 0..40 {
            for k in 0..60 {
                pts.push(Point3::new(k as f64 * 0.03 - 0.9, line as f64 * 0.07 - 1.4, 0.5));
            }
        }
        for _ in 0..1500 {
            let c = Point3::new(next() * 3.0 - 1.5, next() * 3.0 - 1.5, next() * 0.6);
            pts.push(c);
            if next() < 0.5 {
                // A companion at about the radius.
                pts.push(Point3::new(c[0] + 0.09 + 0.02 * next(), c[1], c[2]));
            }
        }
        pts.push(Point3::new(0.1, 0.2, 0.3));
        pts.push(Point3::new(0.2, 0.2, 0.3));
        pts.push(Point3::new(-0.1, 0.2, 0.3));
        // Shuffle blocks of 7 so order-neighbours are often not space-neighbours.
        let mut blocks: Vec<Vec<Point3<f64>>> = pts.chunks(7).map(|c| c.to_vec()).collect();
        for i in (1..blocks.len()).rev() {
            let j = (next() * (i + 1) as f64) as usize;
            blocks.swap(i, j);
        }
        let pts: Vec<Point3<f64>> = blocks.into_iter().flatten().collect();
        let f = OutlierFilter::default();
        let brute = |pts: &[Point3<f64>]| -> Vec<bool> {
            let r2 = f.radius_m * f.radius_m;
            pts.iter()
                .enumerate()
                .map(|(i, p)| {
                    let n = pts
                        .iter()
                        .enumerate()
                        .filter(|(j, q)| *j != i && (p - *q).norm_squared() <= r2)
                        .count();
                    n >= f.min_neighbors
                })
                .collect()
        };
        let keep = f.keep(&pts);
        assert_eq!(keep, brute(&pts), "dense cell set");
        let kept = keep.iter().filter(|k| **k).count();
        // The same cloud twice, 50 km apart: the cells to search span too much for a bitmap.
        let far: Vec<Point3<f64>> = pts
            .iter()
            .chain(pts.iter())
            .enumerate()
            .map(|(i, p)| {
                if i < pts.len() {
                    *p
                } else {
                    Point3::new(p[0] + 50_000.0, p[1], p[2])
                }
            })
            .collect();
        assert_eq!(f.keep(&far), brute(&far), "sparse cell set");
        assert!(kept > 2400 && kept < pts.len() - 300, "{kept} of {}", pts.len());
    }
}
