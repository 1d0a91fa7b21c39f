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
    /// What the fuzzer found first: a PNG header declaring 32 GiB of samples was allocated (and
    /// aborted the process) before a byte of them was read. It is refused by its size now.
    #[test]
    fn a_png_that_declares_a_huge_image_is_refused_before_it_is_allocated() {
        let input = include_bytes!("../regressions/camera_files/png-declaring-34-gigabytes");
        let pieces = crate::pieces::split(input, 3);
        let err = srem::images::rgbd_from_png(pieces[1], "rgb.png", pieces[2], "depth.png")
            .expect_err("a huge image is refused");
        assert!(format!("{err:#}").contains("more than the"), "{err:#}");
    }
}
