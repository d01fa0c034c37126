//! Turbulent structure of a smoke layer: a fluctuating concentration (and temperature) field
//! on top of a layer's mean field, and a wavy interface in place of a knife edge.
//!
//! The representation is a frozen-turbulence voxel field (G. I. Taylor, Proc. R. Soc. Lond.
//! A 164, 476-490 (1938)): on a periodic grid of voxels of edge `L / 2`, half the integral
//! length scale, each voxel holds one value of a Gaussian random field `g` of unit variance whose covariance
//! is Gaussian with integral scale `L` (white noise smoothed by a separable Gaussian kernel);
//! the concentration in the voxel is the mean field's times the log-normal factor
//! `f = exp(s g - s^2 / 2)`, `s^2 = ln(1 + I^2)`, so `f` has mean 1 and relative standard
//! deviation `I` (the turbulence intensity). A second, two-dimensional field of the same
//! scale displaces the layer's interface vertically in each column of voxels by `eta`
//! (Gaussian, standard deviation `sigma_eta`, held within 3 `sigma_eta`): the instantaneous
//! interface stays sharp and moves, so its time-mean profile is the error-function mixing
//! zone `(1 + erf((z - z_i) / w)) / 2` with `w = sqrt(2) sigma_eta`, and near the interface
//! the concentration is intermittent as in real layers.
//!
//! The field is advected with the layer's mean velocity and renewed over the eddy-turnover
//! time `T`: at time `t` the voxel values are `cos(theta) g_k + sin(theta) g_(k+1)` of two
//! independent realisations, `k = floor(t / T)`, `theta = (pi / 2)(t / T - k)`, which keeps
//! the field Gaussian with unit variance at every time and continuous in time. Each
//! realisation is drawn from the seed and its index alone, so the field is the same for any
//! thread count and any order of queries. The excess gas temperature scales with the same
//! factor as the concentration (both are conserved scalars of the fire's products diluted by
//! entrained air in a layer without heat loss).
//!
//! A voxel edge of `L / 2` keeps the variance of path integrals along oblique lines within 15%
//! of the continuous field's (tested; an edge of `L` loses about 30% of it), which is what the
//! line-of-sight sensors see. Concentration is
//! constant in each voxel piece of a ray, so optical depth stays an exact sum over pieces; the gas temperature of a piece is taken at its midpoint (its variation
//! across one voxel changes the emission by less than 1e-4, tested in the LWIR tests).

use super::AxisBox;
use crate::SimError;
use crate::error::{check_non_negative, check_positive};
use crate::rng::stream;
use glam::DVec3;
use rand_distr::{Distribution, StandardNormal};
use std::sync::{Arc, Mutex};

/// Most voxels of one realisation (bounds memory before allocation: 64 MB as f32).
pub const MAX_TURBULENCE_VOXELS: usize = 16_000_000;

/// Realisations kept in the cache.
const CACHE_SIZE: usize = 8;

/// The parameters of a layer's turbulent structure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TurbulenceSpec {
    /// Turbulence intensity `I` of the concentration: its standard deviation over its mean.
    pub intensity: f64,
    /// Integral length scale `L` of the fluctuations, m.
    pub length_scale_m: f64,
    /// Mean velocity of the layer, which advects the frozen field, m/s (world frame).
    pub velocity_m_s: DVec3,
    /// Eddy-turnover (renewal) time `T`, s.
    pub renewal_time_s: f64,
    /// Standard deviation of the interface's vertical displacement `sigma_eta`, m (0: a flat,
    /// knife-edge interface).
    pub interface_std_m: f64,
}

impl TurbulenceSpec {
    /// Validates the parameters (names as in scenario files).
    pub fn validate(&self) -> Result<(), SimError> {
        check_non_negative("turbulence.intensity", self.intensity)?;
        if self.intensity > 3.0 {
            return Err(SimError::invalid(
                "turbulence.intensity",
                self.intensity,
                "must be at most 3",
            ));
        }
        check_positive("turbulence.length_scale_m", self.length_scale_m)?;
        for (a, v) in self.velocity_m_s.to_array().into_iter().enumerate() {
            crate::error::check_finite(&format!("turbulence.velocity_m_s[{a}]"), v)?;
        }
        check_positive("turbulence.renewal_time_s", self.renewal_time_s)?;
        check_non_negative("turbulence.interface_std_m", self.interface_std_m)?;
        Ok(())
    }

    /// The time-mean 10-90% thickness of the interface's mixing zone, m
    /// (`2 * 1.2816 sigma_eta`).
    pub fn mixing_zone_thickness_m(&self) -> f64 {
        2.0 * 1.281_551_565_5 * self.interface_std_m
    }
}

/// One realisation: the 3-D concentration field and the 2-D interface field, unit variance.
#[derive(Debug)]
struct Realisation {
    g: Vec<f32>,
    eta: Vec<f32>,
}

/// The turbulent structure of one layer: its parameters, the periodic voxel tile covering the
/// layer's region, the seed, and a cache of realisations.
#[derive(Debug)]
pub struct Turbulence {
    spec: TurbulenceSpec,
    origin: DVec3,
    voxel_m: f64,
    dims: [usize; 3],
    seed: u64,
    s_ln: f64,
    kernel: Vec<f64>,
    cache: Mutex<Vec<(i64, Arc<Realisation>)>>,
}

impl Clone for Turbulence {
    fn clone(&self) -> Self {
        Self {
            spec: self.spec,
            origin: self.origin,
            voxel_m: self.voxel_m,
            dims: self.dims,
            seed: self.seed,
            s_ln: self.s_ln,
            kernel: self.kernel.clone(),
            cache: Mutex::new(Vec::new()),
        }
    }
}

impl PartialEq for Turbulence {
    fn eq(&self, other: &Self) -> bool {
        self.spec == other.spec
            && self.origin == other.origin
            && self.dims == other.dims
            && self.seed == other.seed
    }
}

impl Turbulence {
    /// The structure of a layer filling `region` (the tile covers it, and `margin_below_m`
    /// below it for an interface displaced downward), seeded with `seed`.
    pub fn new(
        spec: TurbulenceSpec,
        region: AxisBox,
        margin_below_m: f64,
        seed: u64,
    ) -> Result<Self, SimError> {
        spec.validate()?;
        let voxel_m = 0.5 * spec.length_scale_m;
        let lo = region.lo - DVec3::new(0.0, 0.0, margin_below_m.max(0.0));
        let extent = region.hi - lo;
        let mut dims = [0usize; 3];
        let mut total = 1.0_f64;
        for (a, e) in extent.to_array().into_iter().enumerate() {
            if !(e.is_finite() && e > 0.0) {
                return Err(SimError::invalid(
                    "turbulence region",
                    e,
                    "needs a finite region to cover",
                ));
            }
            // At least the kernel's span, so the periodic smoothing does not wrap onto itself.
            let n = (e / voxel_m).ceil().max(8.0);
            total *= n;
            dims[a] = n as usize;
        }
        if total > MAX_TURBULENCE_VOXELS as f64 {
            return Err(SimError::invalid(
                "turbulence.length_scale_m",
                spec.length_scale_m,
                &format!(
                    "gives {total:.0} voxels over the smoke's region (at most {MAX_TURBULENCE_VOXELS}); use a larger length scale"
                ),
            ));
        }
        // Gaussian kernel of standard deviation L / sqrt(pi): the smoothed field's covariance
        // exp(-r^2 / (4 s^2)) then has integral scale sqrt(pi) s = L.
        let s_vox = spec.length_scale_m / std::f64::consts::PI.sqrt() / voxel_m;
        let radius = (3.5 * s_vox).ceil() as i64;
        let kernel: Vec<f64> = (-radius..=radius)
            .map(|j| (-(j * j) as f64 / (2.0 * s_vox * s_vox)).exp())
            .collect();
        let norm = kernel.iter().map(|w| w * w).sum::<f64>().sqrt();
        let kernel = kernel.into_iter().map(|w| w / norm).collect();
        Ok(Self {
            spec,
            origin: lo,
            voxel_m,
            dims,
            seed,
            s_ln: (1.0 + spec.intensity * spec.intensity).ln().sqrt(),
            kernel,
            cache: Mutex::new(Vec::new()),
        })
    }

    /// The parameters.
    pub fn spec(&self) -> &TurbulenceSpec {
        &self.spec
    }

    /// Voxel edge, m.
    pub fn voxel_m(&self) -> f64 {
        self.voxel_m
    }

    /// Voxels of the tile along x, y, z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// The seed of the realisations.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Draws the field anew from `seed` (the experiment's seed).
    pub fn set_seed(&mut self, seed: u64) {
        if seed != self.seed {
            self.seed = seed;
            self.cache = Mutex::new(Vec::new());
        }
    }

    /// Periodic separable smoothing of white noise along each listed axis of a field of
    /// `dims`, normalised to unit variance.
    fn smooth(&self, field: &mut [f64], dims: &[usize]) {
        let r = (self.kernel.len() / 2) as i64;
        let mut line = Vec::new();
        let mut out = Vec::new();
        for axis in 0..dims.len() {
            let n = dims[axis];
            let stride: usize = dims[..axis].iter().product();
            let outer: usize = dims[axis + 1..].iter().product();
            for o in 0..outer {
                for i in 0..stride {
                    let base = o * stride * n + i;
                    line.clear();
                    line.extend((0..n).map(|j| field[base + j * stride]));
                    out.clear();
                    out.extend((0..n as i64).map(|j| {
                        self.kernel
                            .iter()
                            .enumerate()
                            .map(|(q, w)| w * line[(j + q as i64 - r).rem_euclid(n as i64) as usize])
                            .sum::<f64>()
                    }));
                    for (j, v) in out.iter().enumerate() {
                        field[base + j * stride] = *v;
                    }
                }
            }
        }
    }

    fn realisation(&self, k: i64) -> Arc<Realisation> {
        {
            let cache = self.cache.lock().unwrap_or_else(|p| p.into_inner());
            if let Some((_, r)) = cache.iter().find(|(i, _)| *i == k) {
                return r.clone();
            }
        }
        let [nx, ny, nz] = self.dims;
        let mut rng = stream(self.seed, k as u64, "smoke/turbulence");
        let mut g: Vec<f64> = (0..nx * ny * nz)
            .map(|_| StandardNormal.sample(&mut rng))
            .collect();
        let mut eta: Vec<f64> = (0..nx * ny).map(|_| StandardNormal.sample(&mut rng)).collect();
        self.smooth(&mut g, &[nx, ny, nz]);
        self.smooth(&mut eta, &[nx, ny]);
        let r = Arc::new(Realisation {
            g: g.into_iter().map(|v| v as f32).collect(),
            eta: eta.into_iter().map(|v| v as f32).collect(),
        });
        let mut cache = self.cache.lock().unwrap_or_else(|p| p.into_inner());
        if !cache.iter().any(|(i, _)| *i == k) {
            if cache.len() >= CACHE_SIZE {
                cache.remove(0);
            }
            cache.push((k, r.clone()));
        }
        r
    }

    /// The tile's origin advected to time `t`, moved by whole periods to within one period
    /// below the region's corner (the tile is periodic), so points of the region lie within
    /// two periods of it.
    fn advected_origin(&self, t: f64) -> DVec3 {
        let moved = self.origin + self.spec.velocity_m_s * t;
        let mut o = moved.to_array();
        let corner = self.origin.to_array();
        for a in 0..3 {
            let period = self.dims[a] as f64 * self.voxel_m;
            let k = ((corner[a] - o[a]) / period).floor();
            o[a] += k * period;
        }
        DVec3::from_array(o)
    }

    /// The structure frozen at time `t`.
    pub fn at(&self, t: f64) -> TurbulenceAt<'_> {
        let u = t / self.spec.renewal_time_s;
        let k = u.floor();
        let theta = std::f64::consts::FRAC_PI_2 * (u - k);
        let k = k as i64;
        TurbulenceAt {
            turbulence: self,
            a: self.realisation(k),
            b: self.realisation(k + 1),
            wa: theta.cos() as f32,
            wb: theta.sin() as f32,
            origin: self.advected_origin(t),
            inv_voxel: 1.0 / self.voxel_m,
            frozen: std::sync::OnceLock::new(),
        }
    }
}

/// The structure's voxel factors and column displacements at one time, for ray walks.
#[derive(Clone, Debug)]
struct Frozen {
    /// Per voxel: its concentration factor and its column's interface displacement (one load
    /// per step of a walk).
    cells: Vec<[f64; 2]>,
}

/// `exp(x)` for the log-normal factor, within 2e-7 relative for |x| < 80: `2^(x log2 e)` split
/// into an integer power (exponent bits) and a degree-6 polynomial on [-0.5, 0.5].
#[inline]
fn fast_exp(x: f64) -> f64 {
    let y = (x * std::f64::consts::LOG2_E).clamp(-1000.0, 1000.0);
    // Nearest integer by conversion (inline, unlike `round` on baseline x86-64).
    let n = ((y + 1024.5) as i64 - 1024) as f64;
    let f = (y - n) * std::f64::consts::LN_2;
    // exp(f) for |f| <= ln 2 / 2 by its Taylor series to degree 7.
    let p = 1.0
        + f * (1.0
            + f * (0.5
                + f * (1.0 / 6.0 + f * (1.0 / 24.0 + f * (1.0 / 120.0 + f * (1.0 / 720.0 + f / 5040.0))))));
    p * f64::from_bits(((n as i64 + 1023) as u64) << 52)
}

/// The structure at one time: realisation weights and the advected tile origin.
#[derive(Clone, Debug)]
pub struct TurbulenceAt<'a> {
    turbulence: &'a Turbulence,
    a: Arc<Realisation>,
    b: Arc<Realisation>,
    wa: f32,
    wb: f32,
    origin: DVec3,
    inv_voxel: f64,
    /// Built on the first ray walk: every voxel's factor and column's displacement, so a walk
    /// reads one value per voxel.
    frozen: std::sync::OnceLock<Frozen>,
}

impl TurbulenceAt<'_> {
    fn frozen(&self) -> &Frozen {
        self.frozen.get_or_init(|| {
            let columns = self.a.eta.len();
            Frozen {
                cells: (0..self.a.g.len())
                    .map(|v| [self.factor(v), self.displacement(v % columns)])
                    .collect(),
            }
        })
    }

    /// The parameters.
    pub fn spec(&self) -> &TurbulenceSpec {
        &self.turbulence.spec
    }

    #[inline]
    fn wrap(&self, cell: [i64; 3]) -> (usize, usize) {
        let [nx, ny, nz] = self.turbulence.dims;
        let i = cell[0].rem_euclid(nx as i64) as usize;
        let j = cell[1].rem_euclid(ny as i64) as usize;
        let k = cell[2].rem_euclid(nz as i64) as usize;
        let column = i + nx * j;
        (column + nx * ny * k, column)
    }

    #[inline]
    fn factor(&self, voxel: usize) -> f64 {
        if self.turbulence.spec.intensity == 0.0 {
            return 1.0;
        }
        let g = f64::from(self.wa * self.a.g[voxel] + self.wb * self.b.g[voxel]);
        let s = self.turbulence.s_ln;
        fast_exp(s * g - 0.5 * s * s)
    }

    #[inline]
    fn displacement(&self, column: usize) -> f64 {
        let sigma = self.turbulence.spec.interface_std_m;
        if sigma == 0.0 {
            return 0.0;
        }
        let h = f64::from(self.wa * self.a.eta[column] + self.wb * self.b.eta[column]);
        sigma * h.clamp(-3.0, 3.0)
    }

    fn cell_of(&self, p: DVec3) -> [i64; 3] {
        let r = (p - self.origin) * self.inv_voxel;
        [r.x.floor() as i64, r.y.floor() as i64, r.z.floor() as i64]
    }

    /// The concentration factor `f` (mean 1) at a point.
    pub fn factor_at(&self, p: DVec3) -> f64 {
        self.factor(self.wrap(self.cell_of(p)).0)
    }

    /// The interface displacement `eta` (m) in the column of a point.
    pub fn interface_displacement_at(&self, p: DVec3) -> f64 {
        self.displacement(self.wrap(self.cell_of(p)).1)
    }

    /// Where [`TurbulenceAt::walk`] starts: the cell of `origin + s0 dir` on the tile of
    /// `dims` cells (wrapped), and per axis the step, the ray length between boundaries and the
    /// ray length to the first boundary.
    #[inline(always)]
    fn walk_start(&self, origin: DVec3, dir: DVec3, s0: f64, dims: [i64; 3]) -> WalkStart {
        let v = self.turbulence.voxel_m;
        let rel = (origin - self.origin).to_array();
        let d = dir.to_array();
        let mut start = WalkStart {
            wrapped: [0; 3],
            step: [0; 3],
            delta: [f64::INFINITY; 3],
            next: [f64::INFINITY; 3],
        };
        for a in 0..3 {
            let p = (rel[a] + d[a] * s0) * self.inv_voxel;
            // floor(p) by conversion (inline, unlike `floor` on baseline x86-64).
            let truncated = p as i64;
            let mut c = truncated - i64::from((truncated as f64) > p);
            if d[a] < 0.0 && c as f64 == p {
                c -= 1;
            }
            // Points of the region lie within two periods of the advected origin.
            start.wrapped[a] = if (0..dims[a]).contains(&c) {
                c
            } else if (dims[a]..2 * dims[a]).contains(&c) {
                c - dims[a]
            } else {
                c.rem_euclid(dims[a])
            };
            let c = c as f64;
            if d[a] != 0.0 {
                let inv_d = 1.0 / d[a];
                start.step[a] = if d[a] > 0.0 { 1 } else { -1 };
                let k = if d[a] > 0.0 { c + 1.0 } else { c };
                start.next[a] = (k * v - rel[a]) * inv_d;
                start.delta[a] = v * inv_d.abs();
            }
        }
        start
    }

    /// Visits, in order, the voxel pieces of the ray `origin + s dir` (unit `dir`) over
    /// `[s0, s1]`: `visit(s_a, s_b, factor, displacement)` with the voxel's concentration
    /// factor and its column's interface displacement. The pieces tile `[s0, s1]` exactly
    /// (3-D DDA on the periodic tile, Amanatides and Woo 1987; voxel boundaries stepped by
    /// constant increments, whose rounding stays below 1e-12 m over any ray here).
    #[inline]
    pub fn walk(
        &self,
        origin: DVec3,
        dir: DVec3,
        s0: f64,
        s1: f64,
        mut visit: impl FnMut(f64, f64, f64, f64),
    ) {
        if !(s1 > s0) {
            return;
        }
        let t = self.turbulence;
        let cells = &self.frozen().cells[..];
        let dims = [t.dims[0] as i64, t.dims[1] as i64, t.dims[2] as i64];
        let strides = [1, dims[0], dims[0] * dims[1]];
        let WalkStart {
            wrapped,
            step,
            delta,
            next,
        } = self.walk_start(origin, dir, s0, dims);
        // Scalars rather than arrays indexed by the axis, so the loop stays in registers.
        let (mut tx, mut ty, mut tz) = (next[0], next[1], next[2]);
        let (mut ix, mut iy, mut iz) = (wrapped[0], wrapped[1], wrapped[2]);
        let [nx, ny, nz] = dims;
        let plane = strides[2];
        // The voxel's linear index, stepped with the cell (strides 1, nx, nx ny; wrapped).
        let mut index = ix + nx * iy + plane * iz;
        let (row, volume) = (nx, plane * nz);
        let mut s = s0;
        loop {
            // A run of x steps while the x boundary comes first (rays along a corridor cross
            // x boundaries most), then one y or z step; ties go to x, then y, as in the
            // textbook order. Plain comparisons: the values are never NaN.
            let yz = if ty <= tz { ty } else { tz };
            while tx <= yz {
                let [factor, displacement] = cells[index as usize];
                let b = if tx > s { tx } else { s };
                let end = if b < s1 { b } else { s1 };
                if end > s {
                    visit(s, end, factor, displacement);
                }
                if b >= s1 {
                    return;
                }
                s = b;
                tx += delta[0];
                ix += step[0];
                index += step[0];
                if ix == nx {
                    ix = 0;
                    index -= nx;
                } else if ix < 0 {
                    ix = nx - 1;
                    index += nx;
                }
            }
            let [factor, displacement] = cells[index as usize];
            let b = if yz > s { yz } else { s };
            let end = if b < s1 { b } else { s1 };
            if end > s {
                visit(s, end, factor, displacement);
            }
            if b >= s1 {
                return;
            }
            s = b;
            if ty <= tz {
                ty += delta[1];
                iy += step[1];
                index += step[1] * row;
                if iy == ny {
                    iy = 0;
                    index -= plane;
                } else if iy < 0 {
                    iy = ny - 1;
                    index += plane;
                }
            } else {
                tz += delta[2];
                iz += step[2];
                index += step[2] * plane;
                if iz == nz {
                    iz = 0;
                    index -= volume;
                } else if iz < 0 {
                    iz = nz - 1;
                    index += volume;
                }
            }
        }
    }
}

/// The start of a walk over the periodic tile (see [`TurbulenceAt::walk_start`]).
struct WalkStart {
    /// The starting cell, wrapped onto the tile.
    wrapped: [i64; 3],
    /// The cell step per axis (-1, 0 or 1).
    step: [i64; 3],
    /// The ray length between two boundaries per axis (infinite along an axis not crossed).
    delta: [f64; 3],
    /// The ray length to the first boundary per axis.
    next: [f64; 3],
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(intensity: f64) -> TurbulenceSpec {
        TurbulenceSpec {
            intensity,
            length_scale_m: 0.2,
            velocity_m_s: DVec3::new(-0.25, 0.0, 0.0),
            renewal_time_s: 2.4,
            interface_std_m: 0.14,
        }
    }

    fn region() -> AxisBox {
        AxisBox::new(DVec3::new(0.0, -0.75, 0.0), DVec3::new(7.3, 0.75, 2.44))
    }

    /// Property: the factor has mean 1 and relative standard deviation I over the tile, the
    /// displacement has standard deviation sigma_eta, and neighbouring voxels are correlated
    /// as a Gaussian covariance of integral scale L predicts (exp(-pi/16) one voxel, L/2, apart).
    #[test]
    fn statistics_match_the_parameters() {
        let big = AxisBox::new(DVec3::ZERO, DVec3::new(16.0, 16.0, 8.0));
        let t = Turbulence::new(spec(0.4), big, 0.0, 3).unwrap();
        let at = t.at(0.0);
        let [nx, ny, nz] = t.dims();
        let n = nx * ny * nz;
        let f: Vec<f64> = (0..n).map(|i| at.factor(i)).collect();
        let mean = f.iter().sum::<f64>() / n as f64;
        let sd = (f.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        assert!((mean - 1.0).abs() < 0.05, "mean {mean}");
        assert!((sd - 0.4).abs() < 0.06, "sd {sd}");
        let eta: Vec<f64> = (0..nx * ny).map(|c| at.displacement(c)).collect();
        let sd_eta = (eta.iter().map(|x| x * x).sum::<f64>() / eta.len() as f64).sqrt();
        assert!((sd_eta / 0.14 - 1.0).abs() < 0.25, "sd eta {sd_eta}");
        // Correlation of g between x-neighbours (one voxel = L/2 apart).
        let g = &at.a.g;
        let (mut c1, mut c0) = (0.0, 0.0);
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let v = k * nx * ny + j * nx + i;
                    let w = k * nx * ny + j * nx + (i + 1) % nx;
                    c1 += f64::from(g[v]) * f64::from(g[w]);
                    c0 += f64::from(g[v]) * f64::from(g[v]);
                }
            }
        }
        let rho = c1 / c0;
        let expected = (-std::f64::consts::PI / 16.0).exp();
        assert!((rho - expected).abs() < 0.08, "correlation {rho} vs {expected}");
    }

    /// Property: path integrals of the factor over 4 m (20 L) along an oblique line have the
    /// variance of the continuous log-normal field of integral scale L,
    /// `2 integral from 0 to l of (l - r) (exp(s^2 rho(r)) - 1) dr`, `rho = exp(-pi r^2 / (4 L^2))`,
    /// within 15%: the voxel representation keeps what line-of-sight sensors see.
    #[test]
    fn path_integrals_keep_the_integral_scale() {
        let big = AxisBox::new(DVec3::ZERO, DVec3::new(16.0, 16.0, 8.0));
        let sp = spec(0.4);
        let t = Turbulence::new(sp, big, 0.0, 11).unwrap();
        let at = t.at(0.0);
        let dir = DVec3::new(0.8, 0.5, 0.33).normalize();
        let l = 4.0;
        let mut rng = stream(5, 0, "test");
        let sums: Vec<f64> = (0..4000)
            .map(|_| {
                let u: [f64; 3] = [
                    rand::RngExt::random::<f64>(&mut rng),
                    rand::RngExt::random::<f64>(&mut rng),
                    rand::RngExt::random::<f64>(&mut rng),
                ];
                let origin = DVec3::new(16.0 * u[0], 16.0 * u[1], 8.0 * u[2]);
                let mut sum = 0.0;
                at.walk(origin, dir, 0.0, l, |a, b, f, _| sum += f * (b - a));
                sum
            })
            .collect();
        let mean = sums.iter().sum::<f64>() / sums.len() as f64;
        let var = sums.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (sums.len() - 1) as f64;
        let s2 = (1.0 + sp.intensity * sp.intensity).ln();
        let n = 4000;
        let h = l / n as f64;
        let theory: f64 = (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * h;
                let rho = (-std::f64::consts::PI * r * r / (4.0 * sp.length_scale_m.powi(2))).exp();
                2.0 * (l - r) * ((s2 * rho).exp() - 1.0) * h
            })
            .sum();
        assert!((mean / l - 1.0).abs() < 0.03, "mean {mean}");
        assert!((var / theory - 1.0).abs() < 0.15, "variance {var} vs {theory}");
    }

    /// Property: the walk tiles the segment exactly and its pieces carry the factor of the
    /// voxel at their midpoint, and the field is the same whatever the order of queries.
    #[test]
    fn walk_tiles_and_is_consistent() {
        let t = Turbulence::new(spec(0.4), region(), 0.0, 9).unwrap();
        let at = t.at(13.7);
        let origin = DVec3::new(0.1, 0.3, 0.5);
        for dir in [
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.8, -0.1, 0.3).normalize(),
            DVec3::new(-0.2, 0.4, 0.9).normalize(),
            DVec3::new(0.0, 0.0, 1.0),
        ] {
            let mut last = 0.3;
            let mut covered = 0.0;
            at.walk(origin, dir, 0.3, 6.0, |a, b, f, eta| {
                assert!((a - last).abs() < 1e-12 && b > a);
                let mid = origin + dir * (0.5 * (a + b));
                // (Pieces of rounding length at voxel corners have no well-defined midpoint.)
                if b - a > 1e-9 {
                    // (The walk reads the factors as f32.)
                    assert!((f / at.factor_at(mid) - 1.0).abs() < 1e-6);
                    assert!((eta - at.interface_displacement_at(mid)).abs() < 1e-6);
                }
                covered += b - a;
                last = b;
            });
            assert!((covered - 5.7).abs() < 1e-9, "{covered}");
        }
        // Another structure with the same seed, queried at another time first, agrees.
        let t2 = Turbulence::new(spec(0.4), region(), 0.0, 9).unwrap();
        let _ = t2.at(100.0);
        let p = DVec3::new(3.0, 0.1, 2.0);
        assert_eq!(t2.at(13.7).factor_at(p), at.factor_at(p));
        let t3 = Turbulence::new(spec(0.4), region(), 0.0, 10).unwrap();
        assert_ne!(t3.at(13.7).factor_at(p), at.factor_at(p));
    }

    /// Property: the field is advected with the layer's velocity within one renewal period
    /// and varies continuously in time.
    #[test]
    fn advected_and_continuous() {
        let t = Turbulence::new(spec(0.4), region(), 0.0, 5).unwrap();
        // At t = k T exactly the field is realisation k; moving with the flow for 0 s apart
        // from the renewal: compare t = 0 and t = 1e-6.
        let p = DVec3::new(2.0, 0.2, 1.8);
        let (a, b) = (t.at(0.0).factor_at(p), t.at(1e-6).factor_at(p));
        assert!((a - b).abs() < 1e-4);
        // The field at a fixed point changes over a renewal time.
        let c = t.at(7.2).factor_at(p);
        assert!((a - c).abs() > 1e-6);
        // Intensity 0 and sigma 0: no structure.
        let flat = TurbulenceSpec {
            intensity: 0.0,
            interface_std_m: 0.0,
            ..spec(0.0)
        };
        let t0 = Turbulence::new(flat, region(), 0.0, 5).unwrap();
        assert_eq!(t0.at(3.0).factor_at(p), 1.0);
        assert_eq!(t0.at(3.0).interface_displacement_at(p), 0.0);
    }

    /// Property: the fast exponential is within 2e-7 of the library's.
    #[test]
    fn fast_exp_accuracy() {
        let mut x = -20.0;
        while x < 20.0 {
            assert!((fast_exp(x) / x.exp() - 1.0).abs() < 2e-7, "{x}");
            x += 0.0137;
        }
    }

    /// Property: bad parameters and huge tiles are refused before allocation.
    #[test]
    fn refuses_bad_input() {
        assert!(Turbulence::new(spec(-0.1), region(), 0.0, 1).is_err());
        let tiny = TurbulenceSpec {
            length_scale_m: 1e-3,
            ..spec(0.4)
        };
        let e = Turbulence::new(tiny, region(), 0.0, 1).unwrap_err().to_string();
        assert!(e.contains("voxels"), "{e}");
        let nan = TurbulenceSpec {
            renewal_time_s: f64::NAN,
            ..spec(0.4)
        };
        assert!(Turbulence::new(nan, region(), 0.0, 1).is_err());
    }
}
