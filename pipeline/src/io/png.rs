//! Grayscale PNG images: 16-bit for raw LWIR and depth in millimetres, 8-bit for display.

use crate::{Image, PipelineError};
use std::path::Path;

/// Writes a 16-bit grayscale PNG.
pub fn write_gray16(path: &Path, image: &Image<u16>) -> Result<(), PipelineError> {
    write_luma(path, image)
}

/// Writes an 8-bit grayscale PNG.
pub fn write_gray8(path: &Path, image: &Image<u8>) -> Result<(), PipelineError> {
    write_luma(path, image)
}

/// Writes a grayscale PNG at the bit depth of `T`.
fn write_luma<T>(path: &Path, image: &Image<T>) -> Result<(), PipelineError>
where
    T: image::Primitive,
    image::Luma<T>: image::Pixel<Subpixel = T> + image::PixelWithColorType,
    [T]: image::EncodableLayout,
{
    let buffer = image::ImageBuffer::<image::Luma<T>, Vec<T>>::from_raw(
        image.width() as u32,
        image.height() as u32,
        image.as_slice().to_vec(),
    )
    .ok_or_else(|| PipelineError::file(path, "image buffer size mismatch"))?;
    buffer
        .save_with_format(path, image::ImageFormat::Png)
        .map_err(|e| PipelineError::file(path, e))
}

/// Reads a PNG as a single-channel image in its own units: 8- and 16-bit grayscale keep their
/// values; colour images are converted to luminance (Rec. 601 weights) at their bit depth.
pub fn read_gray(path: &Path) -> Result<Image<f32>, PipelineError> {
    let bytes = std::fs::read(path).map_err(|e| PipelineError::file(path, e))?;
    decode_gray(&bytes, path)
}

/// Decodes the bytes of a PNG as [`read_gray`] does; `path` names it in errors. The header's
/// size is checked against [`crate::MAX_IMAGE_PIXELS`] before anything is decoded.
pub fn decode_gray(bytes: &[u8], path: &Path) -> Result<Image<f32>, PipelineError> {
    let reader = || image::ImageReader::with_format(std::io::Cursor::new(bytes), image::ImageFormat::Png);
    // The size from the header first: nothing is decoded past the pixel limit.
    let (w, h) = reader()
        .into_dimensions()
        .map_err(|e| PipelineError::file(path, e))?;
    if (w as usize).saturating_mul(h as usize) > crate::MAX_IMAGE_PIXELS {
        return Err(PipelineError::file(
            path,
            format!(
                "image of {w}x{h} pixels exceeds the limit of {} pixels",
                crate::MAX_IMAGE_PIXELS
            ),
        ));
    }
    let decoded = reader().decode().map_err(|e| PipelineError::file(path, e))?;
    let (w, h) = (decoded.width() as usize, decoded.height() as usize);
    let data: Vec<f32> = match decoded {
        image::DynamicImage::ImageLuma8(b) => b.into_raw().into_iter().map(f32::from).collect(),
        image::DynamicImage::ImageLuma16(b) => b.into_raw().into_iter().map(f32::from).collect(),
        image::DynamicImage::ImageLumaA8(b) => b.pixels().map(|p| f32::from(p.0[0])).collect(),
        image::DynamicImage::ImageLumaA16(b) => b.pixels().map(|p| f32::from(p.0[0])).collect(),
        other if other.color().bytes_per_pixel() / other.color().channel_count() == 2 => other
            .to_rgb16()
            .pixels()
            .map(|p| luminance(p.0.map(f32::from)))
            .collect(),
        other => other
            .to_rgb8()
            .pixels()
            .map(|p| luminance(p.0.map(f32::from)))
            .collect(),
    };
    Image::from_vec(w, h, data)
}

fn luminance([r, g, b]: [f32; 3]) -> f32 {
    0.299 * r + 0.587 * g + 0.114 * b
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: 16-bit values survive a write and read unchanged.
    #[test]
    fn gray16_round_trip() {
        let dir = std::env::temp_dir().join(format!("pipeline-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.png");
        let data: Vec<u16> = (0..12).map(|i| i * 5000).collect();
        let image = Image::from_vec(4, 3, data.clone()).unwrap();
        write_gray16(&path, &image).unwrap();
        let back = read_gray(&path).unwrap();
        assert_eq!(back.width(), 4);
        assert_eq!(
            back.as_slice(),
            &data.iter().map(|&x| x as f32).collect::<Vec<_>>()[..]
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
