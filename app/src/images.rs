//! RGB-D images as files, in docs/formats.md's formats: an 8-bit RGB PNG and a 16-bit grey PNG of
//! depth along the optical axis in the camera's depth units (0 where unknown), of the same size.

use std::path::Path;

use anyhow::Context as _;
use srem_perceive::RgbdImage;

/// The most pixels an image may have: 4096 × 4096, far above any depth camera's, so that a file
/// of a few bytes that declares a huge image is refused before its samples are allocated.
pub const MAX_IMAGE_PIXELS: u64 = 4096 * 4096;

/// A PNG's header and its decoded samples; `what` names the image in errors.
fn decode(png_bytes: &[u8], what: &str) -> anyhow::Result<(png::OutputInfo, Vec<u8>)> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(png_bytes));
    decoder.set_transformations(png::Transformations::IDENTITY);
    let mut reader = decoder
        .read_info()
        .with_context(|| format!("{what} is not a PNG image"))?;
    let (width, height) = (reader.info().width, reader.info().height);
    anyhow::ensure!(
        u64::from(width) * u64::from(height) <= MAX_IMAGE_PIXELS,
        "{what} is {width} × {height} pixels, more than the {MAX_IMAGE_PIXELS} an image may have"
    );
    let size = reader
        .output_buffer_size()
        .with_context(|| format!("{what}: the image is too large"))?;
    let mut buf = vec![0; size];
    let info = reader
        .next_frame(&mut buf)
        .with_context(|| format!("cannot decode {what}"))?;
    buf.truncate(info.buffer_size());
    Ok((info, buf))
}

/// Reads a colour PNG (8-bit RGB or RGBA) and a depth PNG (16-bit grey) into one image.
pub fn read_rgbd(rgb_path: &Path, depth_path: &Path) -> anyhow::Result<RgbdImage> {
    let read = |path: &Path| std::fs::read(path).with_context(|| format!("cannot open {}", path.display()));
    let (rgb, depth) = (read(rgb_path)?, read(depth_path)?);
    rgbd_from_png(
        &rgb,
        &rgb_path.display().to_string(),
        &depth,
        &depth_path.display().to_string(),
    )
}

/// [`read_rgbd`] on the files' bytes; `rgb_name` and `depth_name` name them in errors.
pub fn rgbd_from_png(rgb_png: &[u8], rgb_name: &str, depth_png: &[u8], depth_name: &str) -> anyhow::Result<RgbdImage> {
    let (rgb_info, rgb_bytes) = decode(rgb_png, rgb_name)?;
    let channels = match (rgb_info.color_type, rgb_info.bit_depth) {
        (png::ColorType::Rgb, png::BitDepth::Eight) => 3,
        (png::ColorType::Rgba, png::BitDepth::Eight) => 4,
        (color, depth) => {
            anyhow::bail!("{rgb_name}: the colour image must be 8-bit RGB or RGBA, not {color:?} at {depth:?}")
        }
    };
    let rgb: Vec<[u8; 3]> = rgb_bytes.chunks_exact(channels).map(|p| [p[0], p[1], p[2]]).collect();
    let (depth_info, depth_bytes) = decode(depth_png, depth_name)?;
    anyhow::ensure!(
        depth_info.color_type == png::ColorType::Grayscale && depth_info.bit_depth == png::BitDepth::Sixteen,
        "{depth_name}: the depth image must be 16-bit greyscale, not {:?} at {:?}",
        depth_info.color_type,
        depth_info.bit_depth
    );
    anyhow::ensure!(
        (rgb_info.width, rgb_info.height) == (depth_info.width, depth_info.height),
        "the colour image is {} × {} and the depth image {} × {}: they must be the same size",
        rgb_info.width,
        rgb_info.height,
        depth_info.width,
        depth_info.height
    );
    // PNG stores 16-bit samples big-endian.
    let depth: Vec<u16> = depth_bytes
        .chunks_exact(2)
        .map(|b| u16::from_be_bytes([b[0], b[1]]))
        .collect();
    RgbdImage::new(rgb_info.width, rgb_info.height, rgb, depth).context("in the images")
}

fn encode(
    width: u32,
    height: u32,
    color: png::ColorType,
    depth: png::BitDepth,
    data: &[u8],
) -> anyhow::Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(color);
        encoder.set_depth(depth);
        let mut writer = encoder.write_header().context("cannot encode a PNG")?;
        writer.write_image_data(data).context("cannot encode a PNG")?;
    }
    Ok(out)
}

/// The colour image as PNG bytes.
pub fn rgb_png(image: &RgbdImage) -> anyhow::Result<Vec<u8>> {
    let [w, h] = image.size_px();
    let data: Vec<u8> = image.rgb().iter().flatten().copied().collect();
    encode(w, h, png::ColorType::Rgb, png::BitDepth::Eight, &data)
}

/// The depth image as 16-bit PNG bytes.
pub fn depth_png(image: &RgbdImage) -> anyhow::Result<Vec<u8>> {
    let [w, h] = image.size_px();
    grey16_png(w, h, image.depth())
}

/// `width` × `height` 16-bit grey values as PNG bytes.
pub fn grey16_png(width: u32, height: u32, values: &[u16]) -> anyhow::Result<Vec<u8>> {
    let data: Vec<u8> = values.iter().flat_map(|d| d.to_be_bytes()).collect();
    encode(width, height, png::ColorType::Grayscale, png::BitDepth::Sixteen, &data)
}

/// 16-bit depths (or heights, `high_is_near`) as an 8-bit grey PNG to look at: the nearest
/// known value white, the farthest dark grey, unknown (0) black.
pub fn depth_preview_png(width: u32, height: u32, values: &[u16], high_is_near: bool) -> anyhow::Result<Vec<u8>> {
    let known = values.iter().copied().filter(|&d| d > 0);
    let (lo, hi) = known.fold((u16::MAX, 0), |(lo, hi), d| (lo.min(d), hi.max(d)));
    let span = f64::from(hi.saturating_sub(lo).max(1));
    let data: Vec<u8> = values
        .iter()
        .map(|&d| {
            if d == 0 && !high_is_near {
                return 0;
            }
            let t = (f64::from(d.saturating_sub(lo)) / span).clamp(0.0, 1.0);
            let near = if high_is_near { t } else { 1.0 - t };
            (60.0 + 195.0 * near).round() as u8
        })
        .collect();
    encode(width, height, png::ColorType::Grayscale, png::BitDepth::Eight, &data)
}

/// Colours of `width` × `height` pixels as PNG bytes (a heightmap's colour, say).
pub fn colors_png(width: u32, height: u32, rgb: &[[u8; 3]]) -> anyhow::Result<Vec<u8>> {
    let data: Vec<u8> = rgb.iter().flatten().copied().collect();
    encode(width, height, png::ColorType::Rgb, png::BitDepth::Eight, &data)
}
