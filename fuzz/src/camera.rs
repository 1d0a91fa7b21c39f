//! `srem perceive`'s inputs on any bytes: a camera file loads to one that writes back to itself
//! or is refused; two PNGs decode to an RGB-D image of their size or are refused; and an image a
//! camera of its size took perceives to a valid scene or a reason why not.

use srem_perceive::Camera;

use crate::pieces::split;

/// Larger images are decoded but not perceived: the detector's time grows with the pixels, and
/// a fuzz input is meant to take microseconds.
const MAX_PERCEIVED_PIXELS: u64 = 64 * 64;

/// Input: a camera file, the colour PNG and the depth PNG.
pub fn check(data: &[u8]) {
    let pieces = split(data, 3);
    let camera = std::str::from_utf8(pieces[0])
        .ok()
        .and_then(|text| match Camera::from_json(text) {
            Ok(camera) => {
                let again = Camera::from_json(&camera.to_json()).expect("a written camera file loads");
                assert_eq!(
                    again.to_json(),
                    camera.to_json(),
                    "a camera written and read back differs"
                );
                Some(camera)
            }
            Err(err) => {
                assert!(
                    err.to_string().trim().len() > 10,
                    "a camera file's error says what: {err}"
                );
                None
            }
        });
    let image = match srem::images::rgbd_from_png(pieces[1], "rgb.png", pieces[2], "depth.png") {
        Ok(image) => image,
        Err(err) => {
            let text = format!("{err:#}");
            assert!(
                text.contains("rgb.png") || text.contains("depth.png") || text.contains("image"),
                "{text}"
            );
            return;
        }
    };
    let [width, height] = image.size_px();
    assert!(width > 0 && height > 0, "an image of no pixels decoded");
    let Some(camera) = camera else { return };
    if camera.size_px() != image.size_px() || u64::from(width) * u64::from(height) > MAX_PERCEIVED_PIXELS {
        return;
    }
    if let Ok(scene) = srem_perceive::perceive_image(&image, &camera) {
        scene.validate().expect("a perceived scene is valid");
    }
}

#[cfg(test)]
mod tests {
    /// CRC-32 of PNG chunks (ISO 3309), for a hand-made header.
    fn crc32(bytes: &[u8]) -> u32 {
        let mut c = 0xffff_ffff_u32;
        for &b in bytes {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 == 1 { 0xedb8_8320 ^ (c >> 1) } else { c >> 1 };
            }
        }
        !c
    }

    fn chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
        let mut out = (data.len() as u32).to_be_bytes().to_vec();
        let body: Vec<u8> = kind.iter().chain(data).copied().collect();
        out.extend_from_slice(&body);
        out.extend_from_slice(&crc32(&body).to_be_bytes());
        out
    }

    /// What the fuzzer found first (`fuzz/regressions/camera_files/`, whose header only a fuzzing
    /// build reads, since it skips checksums): a PNG header declaring a huge image had its
    /// samples allocated, 34 GB, which aborted the process. Here with valid checksums: it is
    /// refused by its size now.
    #[test]
    fn a_png_that_declares_a_huge_image_is_refused_before_it_is_allocated() {
        let mut header = Vec::new();
        header.extend_from_slice(&20_000u32.to_be_bytes());
        header.extend_from_slice(&20_000u32.to_be_bytes());
        header.extend_from_slice(&[8, 2, 0, 0, 0]);
        let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
        png.extend(chunk(b"IHDR", &header));
        png.extend(chunk(b"IDAT", &[]));
        png.extend(chunk(b"IEND", &[]));
        let err = srem::images::rgbd_from_png(&png, "rgb.png", &png, "depth.png").expect_err("a huge image is refused");
        assert!(format!("{err:#}").contains("more than the"), "{err:#}");
    }
}
