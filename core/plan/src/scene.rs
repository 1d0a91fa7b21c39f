//! The scene: a table workspace and the objects on it, and the version-1 scene file format.
//!
//! Reading a file validates every field and names the one at fault; a `Scene` that exists is valid.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::error::{Error, Result};
use crate::geometry::Aabb;

const WHAT: &str = "scene";

/// The rectangle of the table that objects may occupy, world metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Workspace {
    /// `[min, max]` along world x (away from the robot).
    pub x: [f64; 2],
    /// `[min, max]` along world y (to the robot's left).
    pub y: [f64; 2],
}

impl Default for Workspace {
    /// The Ravens/CLIPort table: x ∈ [0.25, 0.75], y ∈ [−0.5, 0.5].
    fn default() -> Self {
        Workspace {
            x: [0.25, 0.75],
            y: [-0.5, 0.5],
        }
    }
}

impl Workspace {
    /// Whether a point of the table plane lies inside (bounds included).
    pub fn contains(&self, point: [f64; 2]) -> bool {
        point[0] >= self.x[0] && point[0] <= self.x[1] && point[1] >= self.y[0] && point[1] <= self.y[1]
    }

    /// Whether a footprint lies wholly inside.
    pub fn contains_aabb(&self, aabb: &Aabb) -> bool {
        aabb.mins[0] >= self.x[0] && aabb.maxs[0] <= self.x[1] && aabb.mins[1] >= self.y[0] && aabb.maxs[1] <= self.y[1]
    }

    /// Centre of the workspace.
    pub fn center(&self) -> [f64; 2] {
        [0.5 * (self.x[0] + self.x[1]), 0.5 * (self.y[0] + self.y[1])]
    }
}

/// One object on the table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Object {
    /// Unique within its scene.
    pub id: String,
    /// A noun: cube, cylinder, ring, bowl, plate, or any word.
    pub category: String,
    /// A colour word.
    pub color: String,
    /// Optional display colour, 0–255 per channel.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rgb: Option<[u8; 3]>,
    /// Full extents (x, y, z) in metres; each positive.
    pub size: [f64; 3],
    /// Centre in world metres.
    pub position: [f64; 3],
    /// Turn about z, radians.
    #[serde(default)]
    pub yaw: f64,
}

impl Object {
    /// Centre in the table plane.
    pub fn center_xy(&self) -> [f64; 2] {
        [self.position[0], self.position[1]]
    }

    /// The axis-aligned footprint at the object's own position.
    pub fn footprint(&self) -> Aabb {
        self.footprint_at(self.center_xy())
    }

    /// The axis-aligned footprint if the object stood at `center` (same size and yaw).
    pub fn footprint_at(&self, center: [f64; 2]) -> Aabb {
        Aabb::from_center_size_yaw(center, [self.size[0], self.size[1]], self.yaw)
    }
}

/// A table and its objects.
///
/// # Invariant
/// Ids are unique, sizes positive and finite, positions finite with the centre inside the workspace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// Always 1 for this format.
    pub version: u32,
    /// Where objects may stand.
    pub workspace: Workspace,
    /// The objects, in file order; object indices elsewhere refer to this order.
    pub objects: Vec<Object>,
}

impl Scene {
    /// An empty scene on the default workspace.
    pub fn empty() -> Self {
        Scene {
            version: 1,
            workspace: Workspace::default(),
            objects: Vec::new(),
        }
    }

    /// Reads and validates a version-1 scene file.
    pub fn from_json(text: &str) -> Result<Scene> {
        let value: Value = serde_json::from_str(text).map_err(|e| Error::json(WHAT, &e))?;
        Scene::from_value(&value, "")
    }

    /// Validates a scene given as a JSON value; `prefix` is prepended to field paths in errors
    /// (for scenes embedded in other files, such as `examples[3].scene`).
    pub fn from_value(value: &Value, prefix: &str) -> Result<Scene> {
        let at = |field: &str| {
            if prefix.is_empty() {
                field.to_string()
            } else {
                format!("{prefix}.{field}")
            }
        };
        let root = value.as_object().ok_or_else(|| {
            Error::field(
                WHAT,
                if prefix.is_empty() {
                    "(root)".into()
                } else {
                    prefix.to_string()
                },
                "expected a JSON object",
            )
        })?;
        reject_unknown(root, &["version", "workspace", "objects"], prefix)?;
        let version = root
            .get("version")
            .ok_or_else(|| Error::field(WHAT, at("version"), "missing"))?;
        if version.as_u64() != Some(1) {
            return Err(Error::field(
                WHAT,
                at("version"),
                format!("unknown version {version}, expected 1"),
            ));
        }
        let workspace = match root.get("workspace") {
            None => return Err(Error::field(WHAT, at("workspace"), "missing")),
            Some(w) => read_workspace(w, &at("workspace"))?,
        };
        let objects_value = root
            .get("objects")
            .ok_or_else(|| Error::field(WHAT, at("objects"), "missing"))?;
        let items = objects_value
            .as_array()
            .ok_or_else(|| Error::field(WHAT, at("objects"), "expected an array of objects"))?;
        let mut objects: Vec<Object> = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            let object = read_object(item, &at(&format!("objects[{i}]")), &workspace)?;
            if let Some(first) = objects.iter().position(|o| o.id == object.id) {
                return Err(Error::field(
                    WHAT,
                    format!("{}.id", at(&format!("objects[{i}]"))),
                    format!("duplicate id {:?} (also objects[{first}])", object.id),
                ));
            }
            objects.push(object);
        }
        Ok(Scene {
            version: 1,
            workspace,
            objects,
        })
    }

    /// The scene as pretty JSON in the version-1 format.
    pub fn to_json(&self) -> String {
        // Serialising plain data with finite numbers cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Index of the object with this id.
    pub fn index_of(&self, id: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.id == id)
    }

    /// A copy with the table-plane centres replaced (z and yaw kept); `centers` is in object order.
    pub fn with_centers(&self, centers: &[[f64; 2]]) -> Scene {
        let mut scene = self.clone();
        for (object, c) in scene.objects.iter_mut().zip(centers) {
            object.position[0] = c[0];
            object.position[1] = c[1];
        }
        scene
    }

    /// Table-plane centres of every object, in object order.
    pub fn centers(&self) -> Vec<[f64; 2]> {
        self.objects.iter().map(Object::center_xy).collect()
    }

    /// Checks the invariant of a scene built in code (as the UI or a generator does).
    pub fn validate(&self) -> Result<()> {
        let value = serde_json::to_value(self).map_err(|e| Error::json(WHAT, &e))?;
        Scene::from_value(&value, "").map(|_| ())
    }
}

fn reject_unknown(map: &Map<String, Value>, known: &[&str], prefix: &str) -> Result<()> {
    for key in map.keys() {
        if !known.contains(&key.as_str()) {
            let field = if prefix.is_empty() {
                key.clone()
            } else {
                format!("{prefix}.{key}")
            };
            return Err(Error::field(
                WHAT,
                field,
                format!("unknown field, expected one of {}", known.join(", ")),
            ));
        }
    }
    Ok(())
}

fn read_number(value: &Value, field: &str) -> Result<f64> {
    value
        .as_f64()
        .filter(|v| v.is_finite())
        .ok_or_else(|| Error::field(WHAT, field, format!("expected a finite number, got {value}")))
}

fn read_array<const N: usize>(value: Option<&Value>, field: &str) -> Result<[f64; N]> {
    let value = value.ok_or_else(|| Error::field(WHAT, field, "missing"))?;
    let items = value
        .as_array()
        .filter(|a| a.len() == N)
        .ok_or_else(|| Error::field(WHAT, field, format!("expected an array of {N} numbers, got {value}")))?;
    let mut out = [0.0; N];
    for (k, item) in items.iter().enumerate() {
        out[k] = read_number(item, &format!("{field}[{k}]"))?;
    }
    Ok(out)
}

fn read_workspace(value: &Value, field: &str) -> Result<Workspace> {
    let map = value
        .as_object()
        .ok_or_else(|| Error::field(WHAT, field, "expected an object with x and y"))?;
    reject_unknown(map, &["x", "y"], field)?;
    let x = read_array::<2>(map.get("x"), &format!("{field}.x"))?;
    let y = read_array::<2>(map.get("y"), &format!("{field}.y"))?;
    for (name, r) in [("x", x), ("y", y)] {
        if r[0] >= r[1] {
            return Err(Error::field(
                WHAT,
                format!("{field}.{name}"),
                format!("expected [min, max] with min < max, got {r:?}"),
            ));
        }
    }
    Ok(Workspace { x, y })
}

fn read_string(map: &Map<String, Value>, key: &str, field: &str) -> Result<String> {
    match map.get(key) {
        None => Err(Error::field(WHAT, format!("{field}.{key}"), "missing")),
        Some(Value::String(s)) if !s.trim().is_empty() => Ok(s.clone()),
        Some(other) => Err(Error::field(
            WHAT,
            format!("{field}.{key}"),
            format!("expected a non-empty string, got {other}"),
        )),
    }
}

fn read_object(value: &Value, field: &str, workspace: &Workspace) -> Result<Object> {
    let map = value
        .as_object()
        .ok_or_else(|| Error::field(WHAT, field, "expected an object"))?;
    let id = read_string(map, "id", field)?;
    // From here on the id names the object in every message.
    let field = format!("{field} (id {id:?})");
    reject_unknown(
        map,
        &["id", "category", "color", "rgb", "size", "position", "yaw"],
        &field,
    )?;
    let category = read_string(map, "category", &field)?;
    let color = read_string(map, "color", &field)?;
    let rgb = match map.get("rgb") {
        None | Some(Value::Null) => None,
        Some(v) => {
            let channels = read_array::<3>(Some(v), &format!("{field}.rgb"))?;
            let mut rgb = [0u8; 3];
            for (k, c) in channels.iter().enumerate() {
                if !(0.0..=255.0).contains(c) || c.fract() != 0.0 {
                    return Err(Error::field(
                        WHAT,
                        format!("{field}.rgb[{k}]"),
                        format!("expected a whole number 0–255, got {c}"),
                    ));
                }
                rgb[k] = *c as u8;
            }
            Some(rgb)
        }
    };
    let size = read_array::<3>(map.get("size"), &format!("{field}.size"))?;
    for (k, s) in size.iter().enumerate() {
        if *s <= 0.0 {
            return Err(Error::field(
                WHAT,
                format!("{field}.size[{k}]"),
                format!("must be positive, got {s}"),
            ));
        }
    }
    let position = read_array::<3>(map.get("position"), &format!("{field}.position"))?;
    if !workspace.contains([position[0], position[1]]) {
        return Err(Error::field(
            WHAT,
            format!("{field}.position"),
            format!(
                "({}, {}) is outside the workspace x ∈ [{}, {}], y ∈ [{}, {}]",
                position[0], position[1], workspace.x[0], workspace.x[1], workspace.y[0], workspace.y[1]
            ),
        ));
    }
    let yaw = match map.get("yaw") {
        None => 0.0,
        Some(v) => read_number(v, &format!("{field}.yaw"))?,
    };
    Ok(Object {
        id,
        category,
        color,
        rgb,
        size,
        position,
        yaw,
    })
}
