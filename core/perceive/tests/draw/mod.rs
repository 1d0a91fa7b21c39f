//! Test cards drawn analytically, independent of the simulator: solids as heightfields over a
//! (possibly tilted) table plane, ray-marched pixel by pixel through a pinhole camera, or sampled
//! at the cells of a top-down grid. Optional seeded noise on depth and colour.

#![allow(dead_code, unreachable_pub)]

use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use srem_perceive::{Camera, Heightmap, HeightmapGrid, RgbdImage};

/// A solid standing on the table, in the table's own frame (metres, radians).
#[derive(Debug, Clone, Copy)]
pub enum Solid {
    Cuboid {
        center: [f64; 2],
        size: [f64; 3],
        yaw: f64,
    },
    Cylinder {
        center: [f64; 2],
        diameter: f64,
        height: f64,
    },
    Ring {
        center: [f64; 2],
        diameter: f64,
        inner_diameter: f64,
        height: f64,
    },
    /// Vertical outer wall, a flat floor of `floor_height` out to `floor_diameter`, then an inner
    /// wall rising straight to the rim, which is `rim_width` wide.
    Bowl {
        center: [f64; 2],
        diameter: f64,
        height: f64,
        floor_diameter: f64,
        floor_height: f64,
        rim_width: f64,
    },
    Cone {
        center: [f64; 2],
        diameter: f64,
        height: f64,
    },
    /// A square pyramid with its base's sides along the yaw.
    Pyramid {
        center: [f64; 2],
        side: f64,
        height: f64,
        yaw: f64,
    },
    /// A rectangular container: a floor of `floor_height` inside walls `wall` thick.
    Tray {
        center: [f64; 2],
        size: [f64; 3],
        yaw: f64,
        wall: f64,
        floor_height: f64,
    },
}

/// Colours of the benchmark's palette.
pub const RED: [u8; 3] = [255, 87, 89];
pub const BLUE: [u8; 3] = [78, 121, 167];
pub const GREEN: [u8; 3] = [89, 169, 79];
pub const YELLOW: [u8; 3] = [237, 201, 72];
pub const ORANGE: [u8; 3] = [242, 142, 43];
pub const PURPLE: [u8; 3] = [176, 122, 161];
pub const PINK: [u8; 3] = [255, 157, 167];
pub const CYAN: [u8; 3] = [118, 183, 178];
pub const BROWN: [u8; 3] = [156, 117, 95];
pub const GRAY: [u8; 3] = [186, 176, 172];
pub const WHITE: [u8; 3] = [255, 255, 255];

/// A cuboid of `size` turned by `yaw` (metres, radians).
pub fn cuboid(center: [f64; 2], size: [f64; 3], yaw: f64) -> Solid {
    Solid::Cuboid { center, size, yaw }
}

/// A cuboid `side` × `side` across and `height` tall, turned by `yaw` (metres, radians).
pub fn cube(center: [f64; 2], side: f64, height: f64, yaw: f64) -> Solid {
    cuboid(center, [side, side, height], yaw)
}

/// The benchmark's bowl, 15 cm across.
pub fn bowl(center: [f64; 2]) -> Solid {
    Solid::Bowl {
        center,
        diameter: 0.15,
        height: 0.05,
        floor_diameter: 0.08,
        floor_height: 0.008,
        rim_width: 0.005,
    }
}

/// The benchmark's ring, 4 cm across.
pub fn ring(center: [f64; 2]) -> Solid {
    Solid::Ring {
        center,
        diameter: 0.04,
        inner_diameter: 0.016,
        height: 0.02,
    }
}

/// An upright cylinder (metres).
pub fn cylinder(center: [f64; 2], diameter: f64, height: f64) -> Solid {
    Solid::Cylinder {
        center,
        diameter,
        height,
    }
}

/// A solid and its colour.
#[derive(Debug, Clone, Copy)]
pub struct Thing {
    pub solid: Solid,
    pub rgb: [u8; 3],
}

impl Solid {
    pub fn center(&self) -> [f64; 2] {
        match *self {
            Solid::Cuboid { center, .. }
            | Solid::Cylinder { center, .. }
            | Solid::Ring { center, .. }
            | Solid::Bowl { center, .. }
            | Solid::Cone { center, .. }
            | Solid::Pyramid { center, .. }
            | Solid::Tray { center, .. } => center,
        }
    }

    /// Half the side of a square around the centre that holds the footprint.
    fn reach(&self) -> f64 {
        match *self {
            Solid::Cuboid { size, .. } | Solid::Tray { size, .. } => {
                0.5 * (size[0] * size[0] + size[1] * size[1]).sqrt()
            }
            Solid::Pyramid { side, .. } => side * std::f64::consts::FRAC_1_SQRT_2,
            Solid::Cylinder { diameter, .. }
            | Solid::Ring { diameter, .. }
            | Solid::Bowl { diameter, .. }
            | Solid::Cone { diameter, .. } => 0.5 * diameter,
        }
    }

    pub fn height(&self) -> f64 {
        match *self {
            Solid::Cuboid { size, .. } | Solid::Tray { size, .. } => size[2],
            Solid::Pyramid { height, .. } => height,
            Solid::Cylinder { height, .. }
            | Solid::Ring { height, .. }
            | Solid::Bowl { height, .. }
            | Solid::Cone { height, .. } => height,
        }
    }

    /// The scene convention's box: (size x, size y), yaw; round solids keep yaw 0.
    pub fn footprint_box(&self) -> ([f64; 2], f64) {
        match *self {
            Solid::Cuboid { size, yaw, .. } | Solid::Tray { size, yaw, .. } => ([size[0], size[1]], yaw),
            Solid::Pyramid { side, yaw, .. } => ([side, side], yaw),
            _ => {
                let d = 2.0 * self.reach();
                ([d, d], 0.0)
            }
        }
    }

    /// Height of the surface at table point `q`, or `None` off the solid.
    fn height_at(&self, q: [f64; 2]) -> Option<f64> {
        let c = self.center();
        let d = [q[0] - c[0], q[1] - c[1]];
        let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
        match *self {
            Solid::Cuboid { size, yaw, .. } => {
                let (s, co) = yaw.sin_cos();
                let local = [co * d[0] + s * d[1], -s * d[0] + co * d[1]];
                (local[0].abs() <= 0.5 * size[0] && local[1].abs() <= 0.5 * size[1]).then_some(size[2])
            }
            Solid::Cylinder { diameter, height, .. } => (r <= 0.5 * diameter).then_some(height),
            Solid::Ring {
                diameter,
                inner_diameter,
                height,
                ..
            } => (r <= 0.5 * diameter && r >= 0.5 * inner_diameter).then_some(height),
            Solid::Bowl {
                diameter,
                height,
                floor_diameter,
                floor_height,
                rim_width,
                ..
            } => {
                let inner = 0.5 * diameter - rim_width;
                if r > 0.5 * diameter {
                    None
                } else if r >= inner {
                    Some(height)
                } else if r <= 0.5 * floor_diameter {
                    Some(floor_height)
                } else {
                    let t = (r - 0.5 * floor_diameter) / (inner - 0.5 * floor_diameter);
                    Some(floor_height + t * (height - floor_height))
                }
            }
            Solid::Cone { diameter, height, .. } => {
                (r <= 0.5 * diameter).then(|| height * (1.0 - r / (0.5 * diameter)))
            }
            Solid::Pyramid { side, height, yaw, .. } => {
                let (s, co) = yaw.sin_cos();
                let m = (co * d[0] + s * d[1]).abs().max((-s * d[0] + co * d[1]).abs());
                (m <= 0.5 * side).then(|| height * (1.0 - m / (0.5 * side)))
            }
            Solid::Tray {
                size,
                yaw,
                wall,
                floor_height,
                ..
            } => {
                let (s, co) = yaw.sin_cos();
                let local = [(co * d[0] + s * d[1]).abs(), (-s * d[0] + co * d[1]).abs()];
                if local[0] > 0.5 * size[0] || local[1] > 0.5 * size[1] {
                    None
                } else if local[0] > 0.5 * size[0] - wall || local[1] > 0.5 * size[1] - wall {
                    Some(size[2])
                } else {
                    Some(floor_height)
                }
            }
        }
    }
}

/// The table: its frame in the world (`world = origin + rotation · table`), and its colour.
#[derive(Debug, Clone, Copy)]
pub struct Table {
    pub origin: [f64; 3],
    pub rotation: [[f64; 3]; 3],
    pub rgb: [u8; 3],
}

impl Table {
    pub fn flat() -> Table {
        Table {
            origin: [0.0; 3],
            rotation: rot_x(0.0),
            rgb: [105, 100, 95],
        }
    }

    /// A table turned by `angle` about the unit horizontal axis at angle `axis_angle`, raised by `dz`.
    pub fn tilted(axis_angle: f64, angle: f64, dz: f64) -> Table {
        let axis = [axis_angle.cos(), axis_angle.sin(), 0.0];
        Table {
            origin: [0.0, 0.0, dz],
            rotation: axis_rotation(axis, angle),
            rgb: [105, 100, 95],
        }
    }

    pub fn world_from_table(&self, q: [f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        let mut p = self.origin;
        for i in 0..3 {
            for k in 0..3 {
                p[i] += r[i][k] * q[k];
            }
        }
        p
    }

    fn table_from_world_dir(&self, d: [f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        let mut q = [0.0; 3];
        for k in 0..3 {
            for i in 0..3 {
                q[k] += r[i][k] * d[i];
            }
        }
        q
    }

    fn table_from_world(&self, p: [f64; 3]) -> [f64; 3] {
        self.table_from_world_dir([p[0] - self.origin[0], p[1] - self.origin[1], p[2] - self.origin[2]])
    }
}

pub fn rot_x(a: f64) -> [[f64; 3]; 3] {
    let (s, c) = a.sin_cos();
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

/// Rodrigues' rotation about a unit axis.
pub fn axis_rotation(k: [f64; 3], a: f64) -> [[f64; 3]; 3] {
    let (s, c) = a.sin_cos();
    let v = 1.0 - c;
    [
        [
            c + k[0] * k[0] * v,
            k[0] * k[1] * v - k[2] * s,
            k[0] * k[2] * v + k[1] * s,
        ],
        [
            k[1] * k[0] * v + k[2] * s,
            c + k[1] * k[1] * v,
            k[1] * k[2] * v - k[0] * s,
        ],
        [
            k[2] * k[0] * v - k[1] * s,
            k[2] * k[1] * v + k[0] * s,
            c + k[2] * k[2] * v,
        ],
    ]
}

fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

/// A D415-like camera at `position` looking straight down (image right = world −y, image down =
/// world −x), then turned by `off_rad` about the world axis at `off_axis_angle` in the table plane.
pub fn top_down_camera(position: [f64; 3], off_axis_angle: f64, off_rad: f64) -> Camera {
    let down = [[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]];
    let turn = axis_rotation([off_axis_angle.cos(), off_axis_angle.sin(), 0.0], off_rad);
    let r = mul(&turn, &down);
    let m = [
        [r[0][0], r[0][1], r[0][2], position[0]],
        [r[1][0], r[1][1], r[1][2], position[1]],
        [r[2][0], r[2][1], r[2][2], position[2]],
        [0.0, 0.0, 0.0, 1.0],
    ];
    Camera::new([640, 480], [450.0, 450.0], [320.0, 240.0], 0.001, m).expect("a rigid pose")
}

/// Seeded noise: depth N(0, σ) in metres and colour N(0, σ) per channel.
#[derive(Debug, Clone, Copy)]
pub struct Noise {
    pub depth_m: f64,
    pub color: f64,
    pub seed: u64,
}

impl Noise {
    pub const NONE: Noise = Noise {
        depth_m: 0.0,
        color: 0.0,
        seed: 0,
    };
    pub fn d415(seed: u64) -> Noise {
        Noise {
            depth_m: 0.002,
            color: 3.0,
            seed,
        }
    }
}

/// A standard normal draw (Box–Muller).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn surface_at(things: &[Thing], q: [f64; 2]) -> Option<(f64, usize)> {
    let mut best: Option<(f64, usize)> = None;
    for (k, t) in things.iter().enumerate() {
        if let Some(h) = t.solid.height_at(q)
            && best.is_none_or(|(b, _)| h > b)
        {
            best = Some((h, k));
        }
    }
    best
}

fn shade(rgb: [u8; 3], factor: f64, noise: &mut impl FnMut() -> f64) -> [u8; 3] {
    rgb.map(|c| (f64::from(c) * factor + noise()).round().clamp(0.0, 255.0) as u8)
}

/// Lambert-like shade of a top surface from the heightfield's slope (light from straight above).
fn top_shade(things: &[Thing], q: [f64; 2], h: f64) -> f64 {
    let e = 0.0005;
    let hx = surface_at(things, [q[0] + e, q[1]]).map_or(0.0, |s| s.0);
    let hy = surface_at(things, [q[0], q[1] + e]).map_or(0.0, |s| s.0);
    let (gx, gy) = ((hx - h) / e, (hy - h) / e);
    let nz = 1.0 / (1.0 + gx * gx + gy * gy).sqrt();
    if nz < 0.2 { 1.0 } else { 0.35 + 0.65 * nz }
}

/// Draws `things` on `table` through `camera`: an RGB image and a depth image in `depth_scale` units.
pub fn draw_camera(things: &[Thing], table: &Table, camera: &Camera, noise: Noise) -> RgbdImage {
    let [w, h] = camera.size_px().map(|v| v as usize);
    let scale = camera.depth_scale_m();
    let mut rng = ChaCha8Rng::seed_from_u64(noise.seed);
    let o = table.table_from_world(camera.center_in_world_m());
    let h_max = things.iter().map(|t| t.solid.height()).fold(0.0, f64::max) + 0.001;
    let mut rgb = Vec::with_capacity(w * h);
    let mut depth = Vec::with_capacity(w * h);
    for v in 0..h {
        for u in 0..w {
            let d = table.table_from_world_dir(camera.ray_in_world(u as f64, v as f64));
            let at = |t: f64| [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]];
            let t_table = -o[2] / d[2];
            let t_top = (h_max - o[2]) / d[2];
            let (a, b) = (at(t_top), at(t_table));
            let near: Vec<Thing> = things
                .iter()
                .filter(|th| {
                    let c = th.solid.center();
                    let r = th.solid.reach() + 0.002;
                    a[0].min(b[0]) <= c[0] + r
                        && a[0].max(b[0]) >= c[0] - r
                        && a[1].min(b[1]) <= c[1] + r
                        && a[1].max(b[1]) >= c[1] - r
                })
                .copied()
                .collect();
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let dt = 0.001 / len;
            let mut hit: Option<(f64, usize)> = None;
            if !near.is_empty() {
                let mut t_prev = t_top;
                let mut t = t_top;
                while t < t_table {
                    let q = at(t);
                    if let Some((hq, _)) = surface_at(&near, [q[0], q[1]])
                        && q[2] <= hq
                    {
                        let (mut lo, mut hi) = (t_prev, t);
                        for _ in 0..12 {
                            let mid = 0.5 * (lo + hi);
                            let p = at(mid);
                            match surface_at(&near, [p[0], p[1]]) {
                                Some((hp, _)) if p[2] <= hp => hi = mid,
                                _ => lo = mid,
                            }
                        }
                        let p = at(hi);
                        let k = surface_at(&near, [p[0], p[1]]).map_or(0, |s| s.1);
                        hit = Some((hi, k));
                        break;
                    }
                    t_prev = t;
                    t += dt;
                }
            }
            let mut cn = || {
                if noise.color > 0.0 {
                    noise.color * gaussian(&mut rng)
                } else {
                    0.0
                }
            };
            let (t, colour) = match hit {
                Some((t, k)) => {
                    let p = at(t);
                    let hq = surface_at(&near, [p[0], p[1]]).map_or(0.0, |s| s.0);
                    // The ray entered through a side wall when it stopped below the top.
                    let factor = if hq - p[2] > 0.0005 {
                        0.6
                    } else {
                        top_shade(&near, [p[0], p[1]], hq)
                    };
                    (t, shade(near[k].rgb, factor, &mut cn))
                }
                None => (t_table, shade(table.rgb, 1.0, &mut cn)),
            };
            let dn = if noise.depth_m > 0.0 {
                noise.depth_m * gaussian(&mut rng)
            } else {
                0.0
            };
            rgb.push(colour);
            depth.push(((t + dn) / scale).round().clamp(0.0, f64::from(u16::MAX)) as u16);
        }
    }
    RgbdImage::new(w as u32, h as u32, rgb, depth).expect("sizes match")
}

/// Samples `things` on a flat table at z = 0 at every cell centre of `grid`.
pub fn draw_heightmap(things: &[Thing], grid: HeightmapGrid, table_rgb: [u8; 3], noise: Noise) -> Heightmap {
    let mut rng = ChaCha8Rng::seed_from_u64(noise.seed);
    let mut z = Vec::with_capacity(grid.n_rows * grid.n_cols);
    let mut rgb = Vec::with_capacity(grid.n_rows * grid.n_cols);
    for row in 0..grid.n_rows {
        for col in 0..grid.n_cols {
            let q = grid.cell_center_m(row, col);
            let mut cn = || {
                if noise.color > 0.0 {
                    noise.color * gaussian(&mut rng)
                } else {
                    0.0
                }
            };
            let (h, c) = match surface_at(things, q) {
                Some((h, k)) => (h, shade(things[k].rgb, top_shade(things, q, h), &mut cn)),
                None => (0.0, shade(table_rgb, 1.0, &mut cn)),
            };
            let dn = if noise.depth_m > 0.0 {
                noise.depth_m * gaussian(&mut rng)
            } else {
                0.0
            };
            z.push((h + dn) as f32);
            rgb.push(c);
        }
    }
    Heightmap::new(grid, z, rgb).expect("sizes match")
}
