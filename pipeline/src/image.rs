//! A row-major single-channel image, indexed (u, v) = (row, column) as in the seed.

use crate::PipelineError;

/// The most pixels an image read from a file or rendered from a scenario may have
/// (8,388,608 = 2^23: a 4K UHD frame fits). Checked before anything is allocated; the
/// renderer's per-pixel buffers (rays, radiance, noise, truth) for a stereo pair at the limit
/// come to about 1 GiB by their sizes, within the 2 GiB an experiment may use.
pub const MAX_IMAGE_PIXELS: usize = 1 << 23;

/// A single-channel image stored row-major: pixel (u, v) (row u, column v, as in the seed's
/// nomenclature) is `data[u * width + v]`.
///
/// ```
/// use pipeline::Image;
/// let mut image = Image::filled(4, 3, 0.0_f32);
/// image.set(2, 1, 7.0);
/// assert_eq!(image.get(2, 1), 7.0);
/// assert_eq!(image.row(2), &[0.0, 7.0, 0.0, 0.0]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Image<T> {
    width: usize,
    height: usize,
    data: Vec<T>,
}

impl<T: Copy> Image<T> {
    /// An image of `width` x `height` pixels, all set to `value`.
    pub fn filled(width: usize, height: usize, value: T) -> Self {
        Self {
            width,
            height,
            data: vec![value; width * height],
        }
    }

    /// Wraps row-major `data`; fails when its length is not `width * height`.
    pub fn from_vec(width: usize, height: usize, data: Vec<T>) -> Result<Self, PipelineError> {
        if data.len() != width * height {
            return Err(PipelineError::SizeMismatch(format!(
                "{} values for a {width}x{height} image",
                data.len()
            )));
        }
        Ok(Self { width, height, data })
    }

    /// Number of columns.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The pixel at row `u`, column `v`. Panics when out of bounds, like slice indexing.
    #[inline]
    pub fn get(&self, u: usize, v: usize) -> T {
        self.data[u * self.width + v]
    }

    /// Sets the pixel at row `u`, column `v`.
    #[inline]
    pub fn set(&mut self, u: usize, v: usize, value: T) {
        self.data[u * self.width + v] = value;
    }

    /// Row `u` as a slice.
    pub fn row(&self, u: usize) -> &[T] {
        &self.data[u * self.width..(u + 1) * self.width]
    }

    /// Row `u` as a mutable slice.
    pub fn row_mut(&mut self, u: usize) -> &mut [T] {
        &mut self.data[u * self.width..(u + 1) * self.width]
    }

    /// All pixels, row-major.
    pub fn as_slice(&self) -> &[T] {
        &self.data
    }

    /// All pixels, row-major, mutable.
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.data
    }

    /// Consumes the image, returning its row-major pixels.
    pub fn into_vec(self) -> Vec<T> {
        self.data
    }

    /// A new image with `f` applied to every pixel.
    pub fn map<U: Copy>(&self, f: impl Fn(T) -> U) -> Image<U> {
        Image {
            width: self.width,
            height: self.height,
            data: self.data.iter().map(|&x| f(x)).collect(),
        }
    }
}

impl Image<f32> {
    /// The first pixel that is NaN or infinite, as `(row, column, value)`, and how many there
    /// are; `None` when every pixel is finite.
    ///
    /// ```
    /// let mut image = pipeline::Image::filled(3, 2, 1.0_f32);
    /// image.set(1, 2, f32::INFINITY);
    /// assert_eq!(image.first_non_finite(), Some((1, 2, f32::INFINITY, 1)));
    /// ```
    pub fn first_non_finite(&self) -> Option<(usize, usize, f32, usize)> {
        let k = self.data.iter().position(|x| !x.is_finite())?;
        let count = self.data[k..].iter().filter(|x| !x.is_finite()).count();
        Some((k / self.width, k % self.width, self.data[k], count))
    }

    /// Refuses an image with a NaN or infinite pixel (an intensity image, whose every pixel is
    /// a reading), naming `path`, the first such pixel and the count (the NaN/inf policy of
    /// the README).
    pub fn require_finite(&self, path: &std::path::Path) -> Result<(), PipelineError> {
        match self.first_non_finite() {
            None => Ok(()),
            Some((u, v, x, n)) => Err(PipelineError::file(
                path,
                format!(
                    "pixel (row {u}, column {v}) is {x} ({n} of {} pixels are not finite): an intensity image must be finite",
                    self.data.len()
                ),
            )),
        }
    }
}
