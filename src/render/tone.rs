//! Tone mapping: exposure, clamp, sRGB gamma, 8 bits.
//!
//! A linear value x becomes `round(255 · srgb(clamp(X · x, 0, 1)))` per
//! channel, with X the exposure and `srgb` the IEC 61966-2-1 transfer
//! function (12.92·x below 0.0031308, else 1.055·x^(1/2.4) − 0.055).
//!
//! **Automatic exposure.** `X = AUTO_LEVEL / L_p`: the [`AUTO_PERCENTILE`]
//! (95th) percentile `L_p` of the Rec. 709 luminance
//! `0.2126 r + 0.7152 g + 0.0722 b`, over the pixels whose every sample met
//! a non-emitting front surface, is mapped to [`AUTO_LEVEL`] (0.6, sRGB
//! 203/255). The lit surfaces then keep their gradations (few of them
//! clip) and the lights are white, whatever the scene's units. Without such
//! pixels the percentile is taken over every pixel with a positive
//! luminance, and without those X = 1.

use super::trace::LinearImage;

/// Rec. 709 luminance weights.
pub const LUMA: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// The luminance percentile of the lit surfaces that the automatic exposure fixes.
pub const AUTO_PERCENTILE: f64 = 0.95;

/// The linear value that percentile is mapped to.
pub const AUTO_LEVEL: f64 = 0.6;

pub fn luminance(rgb: [f64; 3]) -> f64 {
    LUMA[0] * rgb[0] + LUMA[1] * rgb[1] + LUMA[2] * rgb[2]
}

/// The automatic exposure of an image (module docs).
pub fn auto_exposure(img: &LinearImage) -> f64 {
    let pick = |only_reflectors: bool| -> Vec<f64> {
        img.rgb
            .iter()
            .zip(&img.reflector)
            .filter(|(_, &r)| r || !only_reflectors)
            .map(|(c, _)| luminance(*c))
            .filter(|l| *l > 0.0 && l.is_finite())
            .collect()
    };
    let mut l = pick(true);
    if l.is_empty() {
        l = pick(false);
    }
    if l.is_empty() {
        return 1.0;
    }
    l.sort_by(f64::total_cmp);
    let idx = ((l.len() - 1) as f64 * AUTO_PERCENTILE).round() as usize;
    AUTO_LEVEL / l[idx.min(l.len() - 1)]
}

/// The sRGB transfer function on [0, 1].
#[inline]
pub fn srgb_encode(x: f64) -> f64 {
    if x <= 0.0031308 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// One tone-mapped 8-bit channel; NaN and negative values give 0.
#[inline]
pub fn tone_map_channel(x: f64, exposure: f64) -> u8 {
    let v = x * exposure;
    let v = if v > 0.0 { v.min(1.0) } else { 0.0 };
    (255.0 * srgb_encode(v)).round() as u8
}

pub fn tone_map(rgb: [f64; 3], exposure: f64) -> [u8; 3] {
    [
        tone_map_channel(rgb[0], exposure),
        tone_map_channel(rgb[1], exposure),
        tone_map_channel(rgb[2], exposure),
    ]
}

/// The image as 8-bit RGB, row-major.
pub fn to_rgb8(img: &LinearImage, exposure: f64) -> Vec<u8> {
    img.rgb
        .iter()
        .flat_map(|&c| tone_map(c, exposure))
        .collect()
}

/// PNG bytes of an 8-bit RGB image.
pub fn png_bytes(width: usize, height: usize, rgb8: &[u8]) -> Result<Vec<u8>, image::ImageError> {
    use image::ImageEncoder;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out).write_image(
        rgb8,
        width as u32,
        height as u32,
        image::ExtendedColorType::Rgb8,
    )?;
    Ok(out)
}
