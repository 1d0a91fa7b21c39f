//! Camera files: what is accepted, what is refused and why, and back-projection.

use super::*;

const TOP_DOWN: &str = r#"{ "width": 640, "height": 480, "fx": 450.0, "fy": 450.0, "cx": 320.0, "cy": 240.0,
  "depth_scale": 0.001,
  "camera_to_world": [[0, -1, 0, 0.5], [-1, 0, 0, 0.0], [0, 0, -1, 0.68], [0, 0, 0, 1]] }"#;

#[test]
fn a_top_down_camera_sees_the_table_below_it() {
    let camera = Camera::from_json(TOP_DOWN).expect("valid file");
    assert_eq!(camera.size_px(), [640, 480]);
    let p = camera.world_from_pixel(320.0, 240.0, 0.68);
    assert!(
        (p[0] - 0.5).abs() < 1e-12 && p[1].abs() < 1e-12 && p[2].abs() < 1e-12,
        "{p:?}"
    );
    // Image right (u grows) is world −y here, image down (v grows) is world −x.
    let q = camera.world_from_pixel(320.0 + 45.0, 240.0 + 90.0, 0.68);
    assert!(
        (q[1] + 0.068).abs() < 1e-12 && (q[0] - (0.5 - 0.136)).abs() < 1e-12,
        "{q:?}"
    );
    let again = Camera::from_json(&camera.to_json()).expect("round trip");
    assert_eq!(again, camera);
}

fn refused(text: &str) -> String {
    match Camera::from_json(text) {
        Ok(c) => panic!("accepted {c:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_files_name_the_field() {
    let missing = TOP_DOWN.replace(r#""fy": 450.0, "#, "");
    assert!(refused(&missing).contains("`fy`"), "{}", refused(&missing));
    let negative = TOP_DOWN.replace(r#""fx": 450.0"#, r#""fx": -1.0"#);
    assert!(refused(&negative).contains("`fx`"));
    let zero = TOP_DOWN.replace(r#""depth_scale": 0.001"#, r#""depth_scale": 0"#);
    assert!(refused(&zero).contains("`depth_scale`"));
    let unknown = TOP_DOWN.replace(r#""cx""#, r#""cxx""#);
    assert!(refused(&unknown).contains("cxx"));
    let scaled = TOP_DOWN.replace("[0, -1, 0, 0.5]", "[0, -2, 0, 0.5]");
    assert!(refused(&scaled).contains("orthonormal"), "{}", refused(&scaled));
    let mirrored = TOP_DOWN.replace("[0, 0, -1, 0.68]", "[0, 0, 1, 0.68]");
    assert!(refused(&mirrored).contains("reflection"), "{}", refused(&mirrored));
    let projective = TOP_DOWN.replace("[0, 0, 0, 1]", "[0, 0, 1, 1]");
    assert!(refused(&projective).contains("camera_to_world[3]"));
}

#[test]
fn projection_undoes_back_projection() {
    let camera = Camera::from_json(TOP_DOWN).expect("valid file");
    for (u, v, depth) in [(320.0, 240.0, 0.68), (12.5, 470.25, 0.6), (639.0, 3.0, 0.7)] {
        let p = camera.world_from_pixel(u, v, depth);
        let [u2, v2, d2] = camera.pixel_from_world(p).expect("in front");
        assert!((u2 - u).abs() < 1e-9 && (v2 - v).abs() < 1e-9 && (d2 - depth).abs() < 1e-12);
    }
    // Behind the camera (above it, as it looks down) nothing is seen.
    assert_eq!(camera.pixel_from_world([0.5, 0.0, 1.0]), None);
}
