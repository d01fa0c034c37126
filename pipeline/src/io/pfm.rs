//! Portable float maps in the Middlebury convention: grayscale `Pf`, little-endian (negative
//! scale), rows stored bottom to top, invalid pixels as infinity.

use crate::{Image, PipelineError};
use std::io::Write;
use std::path::Path;

/// Writes a single-channel float image as PFM (Middlebury convention).
pub fn write_pfm(path: &Path, image: &Image<f32>) -> Result<(), PipelineError> {
    let mut bytes = Vec::with_capacity(32 + image.as_slice().len() * 4);
    write!(bytes, "Pf\n{} {}\n-1\n", image.width(), image.height())
        .map_err(|e| PipelineError::file(path, e))?;
    for u in (0..image.height()).rev() {
        for &x in image.row(u) {
            bytes.extend_from_slice(&x.to_le_bytes());
        }
    }
    std::fs::write(path, bytes).map_err(|e| PipelineError::file(path, e))
}

/// Reads a grayscale PFM of either byte order (see [`parse_pfm`]).
pub fn read_pfm(path: &Path) -> Result<Image<f32>, PipelineError> {
    let bytes = std::fs::read(path).map_err(|e| PipelineError::file(path, e))?;
    parse_pfm(&bytes, path)
}

/// Parses the bytes of a grayscale PFM of either byte order; `path` names it in errors. The
/// pixel count is bounded by [`crate::MAX_IMAGE_PIXELS`] and checked against the data before
/// anything is allocated. NaN is refused, naming the first pixel and the count (it has no
/// meaning in the format); infinity is kept, the Middlebury marker of an invalid pixel, for
/// the caller to accept or refuse ([`crate::Image::first_non_finite`]).
///
/// ```
/// let mut bytes = b"Pf\n2 1\n-1\n".to_vec();
/// bytes.extend(1.5f32.to_le_bytes());
/// bytes.extend(f32::NAN.to_le_bytes());
/// let e = pipeline::io::parse_pfm(&bytes, "d.pfm".as_ref()).unwrap_err().to_string();
/// assert!(e.contains("d.pfm") && e.contains("row 0, column 1"), "{e}");
/// ```
pub fn parse_pfm(bytes: &[u8], path: &Path) -> Result<Image<f32>, PipelineError> {
    let mut fields = Vec::new();
    let mut pos = 0;
    // Header: three whitespace-separated tokens after the magic, then one whitespace byte.
    while fields.len() < 4 {
        while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        let start = pos;
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        if start == pos {
            return Err(PipelineError::file(path, "truncated PFM header"));
        }
        fields.push(String::from_utf8_lossy(&bytes[start..pos]).to_string());
    }
    pos += 1;
    if fields[0] != "Pf" {
        return Err(PipelineError::file(
            path,
            format!("not a grayscale PFM (magic '{}', expected 'Pf')", fields[0]),
        ));
    }
    let parse = |s: &str, what: &str| -> Result<usize, PipelineError> {
        s.parse::<usize>()
            .ok()
            .filter(|&n| n > 0)
            .ok_or_else(|| PipelineError::file(path, format!("PFM {what} '{s}' is not a positive integer")))
    };
    let width = parse(&fields[1], "width")?;
    let height = parse(&fields[2], "height")?;
    let scale: f32 = fields[3]
        .parse()
        .map_err(|_| PipelineError::file(path, format!("PFM scale '{}' is not a number", fields[3])))?;
    let little = scale < 0.0;
    let pixels = width
        .checked_mul(height)
        .filter(|&n| n <= crate::MAX_IMAGE_PIXELS)
        .ok_or_else(|| {
            PipelineError::file(
                path,
                format!(
                    "PFM of {width}x{height} pixels exceeds the limit of {} pixels",
                    crate::MAX_IMAGE_PIXELS
                ),
            )
        })?;
    let need = pixels * 4;
    if bytes.len() < pos + need {
        return Err(PipelineError::file(
            path,
            format!(
                "PFM data has {} bytes, {width}x{height} needs {need}",
                bytes.len().saturating_sub(pos)
            ),
        ));
    }
    let mut image = Image::filled(width, height, 0.0_f32);
    for (k, chunk) in bytes[pos..pos + need].chunks_exact(4).enumerate() {
        let raw = [chunk[0], chunk[1], chunk[2], chunk[3]];
        let x = if little {
            f32::from_le_bytes(raw)
        } else {
            f32::from_be_bytes(raw)
        };
        let (row_from_bottom, v) = (k / width, k % width);
        image.set(height - 1 - row_from_bottom, v, x);
    }
    let nan = image.as_slice().iter().filter(|x| x.is_nan()).count();
    if nan > 0 {
        let k = image.as_slice().iter().position(|x| x.is_nan()).unwrap_or(0);
        return Err(PipelineError::file(
            path,
            format!(
                "pixel (row {}, column {}) is NaN ({nan} of {pixels} pixels are): PFM values must be numbers (infinity marks an invalid pixel)",
                k / width,
                k % width
            ),
        ));
    }
    Ok(image)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: values, orientation and infinities survive a round trip.
    #[test]
    fn pfm_round_trip_keeps_orientation_and_inf() {
        let dir = std::env::temp_dir().join(format!("pipeline-pfm-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("d.pfm");
        let mut image = Image::filled(3, 2, 0.0_f32);
        image.set(0, 0, 1.5);
        image.set(1, 2, f32::INFINITY);
        write_pfm(&path, &image).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        // The first stored row is the bottom one.
        assert_eq!(&bytes[..11], b"Pf\n3 2\n-1\n\0");
        let back = read_pfm(&path).unwrap();
        assert_eq!(back, image);
        std::fs::write(&path, b"P6\n1 1\n255\n").unwrap();
        assert!(read_pfm(&path).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
