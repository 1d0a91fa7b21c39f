//! `srem perceive`: images written in docs/formats.md's formats read back to the same pixels, and
//! what the simulator's top camera renders of the default scene is perceived back as that scene.

use std::process::ExitCode;

use srem_perceive::{GeometricDetector, View, perceive};
use srem_sim::{CameraView, RenderNoise, SimConfig, Simulator};

#[test]
fn rendered_images_written_as_png_read_back_to_the_same_pixels_and_the_same_objects() {
    let scene = srem::files::default_scene().unwrap();
    let mut sim = Simulator::new(&scene, &SimConfig::default(), &srem_robot::HOME_JOINTS).unwrap();
    sim.settle();
    let camera = CameraView::Top.camera();
    let rendered = sim.render(&camera, Some(&RenderNoise::d415(1))).unwrap();
    let dir = std::env::temp_dir().join(format!("srem-it-perceive-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (rgb_path, depth_path) = (dir.join("rgb.png"), dir.join("depth.png"));
    std::fs::write(&rgb_path, srem::images::rgb_png(&rendered.image).unwrap()).unwrap();
    std::fs::write(&depth_path, srem::images::depth_png(&rendered.image).unwrap()).unwrap();
    let back = srem::images::read_rgbd(&rgb_path, &depth_path).unwrap();
    assert_eq!(back, rendered.image);

    // Every object of the scene in full view is found where it stands, with its colour.
    let seen = perceive(
        &GeometricDetector::default(),
        &View::Camera {
            image: &back,
            camera: &camera,
        },
        &scene.workspace,
    )
    .unwrap();
    let mut n_found = 0;
    for o in &scene.objects {
        let found = seen
            .objects
            .iter()
            .find(|s| (s.position[0] - o.position[0]).hypot(s.position[1] - o.position[1]) < 0.015);
        if let Some(found) = found {
            assert_eq!(found.color, o.color, "{found:?} for {o:?}");
            n_found += 1;
        }
    }
    assert!(
        n_found + 1 >= scene.objects.len(),
        "{n_found} of {}: {seen:#?}",
        scene.objects.len()
    );

    // The command reads the same files (and refuses a camera of another size).
    std::fs::write(dir.join("camera.json"), camera.to_json()).unwrap();
    let path = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let run = |camera_file: &str| {
        srem::cli::main_from([
            "srem",
            "perceive",
            "--rgb",
            &path("rgb.png"),
            "--depth",
            &path("depth.png"),
            "--camera",
            &path(camera_file),
            "--json",
        ])
    };
    assert_eq!(run("camera.json"), ExitCode::SUCCESS);
    let small = camera.to_json().replace("\"width\": 640", "\"width\": 320");
    std::fs::write(dir.join("small.json"), small).unwrap();
    assert_ne!(run("small.json"), ExitCode::SUCCESS);
    // A colour PNG where the depth PNG should be is refused with a message, not misread.
    std::fs::copy(&rgb_path, dir.join("depth.png")).unwrap();
    assert_ne!(run("camera.json"), ExitCode::SUCCESS);
    std::fs::remove_dir_all(&dir).ok();
}
