//! `srem.Scene` and `srem.Object`: a version-1 scene (docs/formats.md), validated by `srem-plan`.

use std::path::PathBuf;
use std::sync::Arc;

use pyo3::prelude::*;
use srem_plan::Scene;

use crate::convert::{json_of, to_py};
use crate::errors::{Failure, input};

/// A table and its objects: the version-1 scene file, validated field by field.
#[pyclass(module = "srem", name = "Scene", frozen)]
#[derive(Clone)]
pub(crate) struct PyScene {
    pub(crate) scene: Arc<Scene>,
}

impl PyScene {
    pub(crate) fn new(scene: Scene) -> PyScene {
        PyScene { scene: Arc::new(scene) }
    }
}

#[pymethods]
impl PyScene {
    /// The scene file at `path` (`*.scene.json`).
    #[staticmethod]
    fn load(path: PathBuf) -> Result<PyScene, Failure> {
        Ok(PyScene::new(srem::files::read_scene(&path)?))
    }

    /// The scene of a dict in the file's layout (`version`, `workspace`, `objects`).
    #[staticmethod]
    fn from_dict(value: &Bound<'_, PyAny>) -> PyResult<PyScene> {
        let text = json_of(value)?;
        Ok(PyScene::new(Scene::from_json(&text).map_err(Failure::from)?))
    }

    /// The scene of a JSON text in the file's layout.
    #[staticmethod]
    fn from_json(text: &str) -> Result<PyScene, Failure> {
        Ok(PyScene::new(Scene::from_json(text)?))
    }

    /// The default scene (`scenes/default.scene.json`, embedded).
    #[staticmethod]
    fn default() -> Result<PyScene, Failure> {
        Ok(PyScene::new(srem::files::default_scene()?))
    }

    /// The objects, in file order.
    #[getter]
    fn objects(&self) -> Vec<PySceneObject> {
        self.scene.objects.iter().map(PySceneObject::of).collect()
    }

    /// Where objects may stand: `{"x": (min, max), "y": (min, max)}` in world metres.
    #[getter]
    fn workspace(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.scene.workspace)
    }

    /// The object with id `id`.
    fn object(&self, id: &str) -> Result<PySceneObject, Failure> {
        self.scene
            .objects
            .iter()
            .find(|o| o.id == id)
            .map(PySceneObject::of)
            .ok_or_else(|| input(format!("the scene has no object {id:?}")))
    }

    /// This scene with object `id` standing at (`x`, `y`) (world metres), validated.
    fn with_position(&self, id: &str, x: f64, y: f64) -> Result<PyScene, Failure> {
        let mut scene = (*self.scene).clone();
        let object = scene
            .objects
            .iter_mut()
            .find(|o| o.id == id)
            .ok_or_else(|| input(format!("the scene has no object {id:?}")))?;
        object.position[0] = x;
        object.position[1] = y;
        scene.validate()?;
        Ok(PyScene::new(scene))
    }

    /// The scene file's JSON text.
    fn to_json(&self) -> String {
        self.scene.to_json()
    }

    /// The scene as a dict in the file's layout.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &*self.scene)
    }

    fn __len__(&self) -> usize {
        self.scene.objects.len()
    }

    fn __eq__(&self, other: &PyScene) -> bool {
        self.scene == other.scene
    }

    fn __repr__(&self) -> String {
        let ids: Vec<&str> = self.scene.objects.iter().map(|o| o.id.as_str()).collect();
        format!("Scene(objects=[{}])", ids.join(", "))
    }
}

/// One object on the table: world metres and radians.
#[pyclass(module = "srem", name = "Object", frozen, get_all)]
#[derive(Clone)]
pub(crate) struct PySceneObject {
    /// Unique within its scene.
    id: String,
    /// A noun: cube, cylinder, ring, bowl, plate, or any word.
    category: String,
    /// A colour word.
    color: String,
    /// Display colour (0–255 per channel), when the scene gives one.
    rgb: Option<(u8, u8, u8)>,
    /// Full extents along x, y, z, metres.
    size: (f64, f64, f64),
    /// Centre, world metres.
    position: (f64, f64, f64),
    /// Turn about z, radians.
    yaw: f64,
    /// Whether its category is round (cylinder, cone, ring, bowl, plate: `srem_robot::is_round`);
    /// the simulator gives it a round collider.
    round: bool,
    /// The colour to draw it in: `rgb`, else the project's display colour of its colour word
    /// (`srem_perceive::Palette`), else grey.
    display_rgb: (u8, u8, u8),
}

impl PySceneObject {
    fn of(o: &srem_plan::Object) -> PySceneObject {
        PySceneObject {
            id: o.id.clone(),
            category: o.category.clone(),
            color: o.color.clone(),
            rgb: o.rgb.map(|[r, g, b]| (r, g, b)),
            size: o.size.into(),
            position: o.position.into(),
            yaw: o.yaw,
            round: srem_robot::is_round(&o.category),
            display_rgb: o
                .rgb
                .or_else(|| srem_perceive::Palette::default().rgb_of(&o.color))
                .map_or(GREY, |[r, g, b]| (r, g, b)),
        }
    }
}

/// The display colour of an object whose colour word no palette knows.
const GREY: (u8, u8, u8) = (150, 150, 150);

#[pymethods]
impl PySceneObject {
    fn __repr__(&self) -> String {
        let (x, y, z) = self.position;
        format!(
            "Object(id={:?}, {} {}, position=({x:.3}, {y:.3}, {z:.3}))",
            self.id, self.color, self.category
        )
    }
}
