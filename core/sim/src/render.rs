//! Cameras in the simulator: colour, depth and object-id images ray-cast through parry's shape
//! queries, from the pinhole cameras of docs/formats.md's camera file (Ravens' RealSense D415
//! poses and SREM's top-down one) and as Ravens' orthographic top-down heightmaps. The arm counts as parked
//! out of view. Optional seeded noise on depth and colour.
//!
//! Culling: each render cuts its image into square tiles and lists, per tile, the surfaces whose
//! bounds project onto it (a pixel wider all round); a ray tests only its tile's list, in the
//! surfaces' order, so the image is the one testing every surface would give, bit for bit. A
//! heightmap's straight-down rays all meet the table top at the same time of impact, so it is cast
//! once (`TableTop`) and that hit reused, again bit for bit.

use rand::{RngCore as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use rapier3d::parry::query::Ray;
use rapier3d::prelude::{Aabb, Collider, Vector};
use srem_perceive::{Camera, Heightmap, HeightmapGrid, Palette, RgbdImage};

use crate::error::SimError;
use crate::executor::Simulator;
use crate::world::{Tag, World};

/// The table top's colour, a light wood grey.
const TABLE_RGB: [f64; 3] = [168.0, 158.0, 146.0];
/// Rays start this high above the table for a heightmap, metres.
const HEIGHTMAP_RAY_TOP_M: f64 = 1.0;
/// Where light comes from (world, normalised below): above, a little towards the robot.
const LIGHT: [f64; 3] = [-0.3, 0.2, 1.0];
/// Share of a surface's colour it keeps facing away from the light.
const AMBIENT: f64 = 0.55;

/// A camera pose of Ravens' and SREM's RealSense D415 rig.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraView {
    /// SREM's top-down camera at (0.5, 0, 0.68).
    Top,
    /// Ravens' front camera at (1.0, 0, 0.75).
    Front,
    /// Ravens' left camera at (0, 0.5, 0.75).
    Left,
    /// Ravens' right camera at (0, −0.5, 0.75).
    Right,
}

impl CameraView {
    /// The view called `name` (`top`, `front`, `left`, `right`).
    pub fn from_name(name: &str) -> Option<CameraView> {
        match name.trim().to_ascii_lowercase().as_str() {
            "top" => Some(CameraView::Top),
            "front" => Some(CameraView::Front),
            "left" => Some(CameraView::Left),
            "right" => Some(CameraView::Right),
            _ => None,
        }
    }

    /// The D415 camera of this view: 640 × 480, f = 450 px, centre (320, 240), millimetre depth;
    /// the pose from its position and pybullet Euler angles (x, then y, then z, fixed axes).
    pub fn camera(self) -> Camera {
        use std::f64::consts::PI;
        let (position, euler) = match self {
            CameraView::Top => ([0.5, 0.0, 0.68], [0.0, PI, -PI / 2.0]),
            CameraView::Front => ([1.0, 0.0, 0.75], [PI / 4.0, PI, -PI / 2.0]),
            CameraView::Left => ([0.0, 0.5, 0.75], [PI / 4.5, PI, PI / 4.0]),
            CameraView::Right => ([0.0, -0.5, 0.75], [PI / 4.5, PI, 3.0 * PI / 4.0]),
        };
        let r = rotation_from_euler_xyz(euler);
        let mut pose = [[0.0; 4]; 4];
        for i in 0..3 {
            pose[i][..3].copy_from_slice(&r[i]);
            pose[i][3] = position[i];
        }
        pose[3][3] = 1.0;
        // Every number above is finite and positive where it must be.
        Camera::new([640, 480], [450.0, 450.0], [320.0, 240.0], 0.001, pose).unwrap_or_else(|e| unreachable!("{e}"))
    }
}

/// R = Rz(c) · Ry(b) · Rx(a): pybullet's `getQuaternionFromEuler([a, b, c])` as a matrix.
fn rotation_from_euler_xyz([a, b, c]: [f64; 3]) -> [[f64; 3]; 3] {
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let (sc, cc) = c.sin_cos();
    [
        [cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa],
        [sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa],
        [-sb, cb * sa, cb * ca],
    ]
}

/// Seeded sensor noise: Gaussian on depth (metres) and on each colour channel (0–255).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderNoise {
    /// Seed of the draws.
    pub seed: u64,
    /// Standard deviation of the depth, metres.
    pub depth_sigma_m: f64,
    /// Standard deviation of each colour channel.
    pub color_sigma: f64,
}

impl RenderNoise {
    /// About what a RealSense D415 shows at 0.7 m: 2 mm of depth noise, 3 levels of colour noise.
    pub fn d415(seed: u64) -> RenderNoise {
        RenderNoise {
            seed,
            depth_sigma_m: 0.002,
            color_sigma: 3.0,
        }
    }
}

/// A rendered camera image and which object each pixel shows.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// Colour and depth.
    pub image: RgbdImage,
    /// Per pixel, row-major, the index in the scene of the object seen, or `None` (table, nothing).
    pub object_idx: Vec<Option<usize>>,
}

/// One visible collider, its world bounds and its colour.
struct Surface<'a> {
    tag: Tag,
    collider: &'a Collider,
    aabb: Aabb,
    rgb: [f64; 3],
}

/// What a ray met: how far along it, the surface normal, and which surface.
struct Hit {
    toi: f64,
    normal: [f64; 3],
    surface: usize,
}

fn surfaces(world: &World) -> Vec<Surface<'_>> {
    let palette = Palette::default();
    world
        .visible_colliders()
        .into_iter()
        .map(|(tag, collider)| {
            let rgb = match tag {
                Tag::Object(i) => {
                    let o = &world.objects()[i].object;
                    let rgb = o.rgb.or_else(|| palette.rgb_of(&o.color)).unwrap_or([170, 170, 170]);
                    rgb.map(f64::from)
                }
                _ => TABLE_RGB,
            };
            Surface {
                tag,
                collider,
                aabb: collider.compute_aabb(),
                rgb,
            }
        })
        .collect()
}

/// Whether the ray meets the box within `max_toi` (the slab test).
fn meets_aabb(aabb: &Aabb, origin: [f64; 3], inv_dir: [f64; 3], max_toi: f64) -> bool {
    let (mins, maxs) = (aabb.mins, aabb.maxs);
    let (lo, hi) = ([mins.x, mins.y, mins.z], [maxs.x, maxs.y, maxs.z]);
    let (mut t0, mut t1) = (0.0_f64, max_toi);
    for k in 0..3 {
        let a = (f64::from(lo[k]) - origin[k]) * inv_dir[k];
        let b = (f64::from(hi[k]) - origin[k]) * inv_dir[k];
        let (near, far) = if a <= b { (a, b) } else { (b, a) };
        t0 = t0.max(near);
        t1 = t1.min(far);
        if t0 > t1 {
            return false;
        }
    }
    true
}

/// Side of the square tiles an image is cut into for culling, pixels (or heightmap cells).
const TILE_PX: usize = 16;

/// An inclusive range of pixel columns `[u0, u1]` and rows `[v0, v1]`.
type PixelRange = [usize; 4];

/// Per tile of an image, the surfaces a ray through one of its pixels may meet, in order.
struct Tiles {
    n_tiles_u: usize,
    lists: Vec<Vec<usize>>,
}

impl Tiles {
    /// Tiles of a `width` × `height` image from each surface's pixel range (`None`: out of view).
    fn new(width: usize, height: usize, ranges: impl IntoIterator<Item = Option<PixelRange>>) -> Tiles {
        let n_tiles_u = width.div_ceil(TILE_PX);
        let n_tiles_v = height.div_ceil(TILE_PX);
        let mut lists = vec![Vec::new(); n_tiles_u * n_tiles_v];
        for (k, range) in ranges.into_iter().enumerate() {
            let Some([u0, u1, v0, v1]) = range else { continue };
            for tv in v0 / TILE_PX..=v1 / TILE_PX {
                for tu in u0 / TILE_PX..=u1 / TILE_PX {
                    lists[tv * n_tiles_u + tu].push(k);
                }
            }
        }
        Tiles { n_tiles_u, lists }
    }

    /// One tile holding every surface: no culling.
    fn everything(n_surfaces: usize) -> Tiles {
        Tiles {
            n_tiles_u: 1,
            lists: vec![(0..n_surfaces).collect()],
        }
    }

    /// The surfaces a ray through pixel `(u, v)` may meet.
    fn at(&self, u: usize, v: usize) -> &[usize] {
        if self.lists.len() == 1 {
            return &self.lists[0];
        }
        &self.lists[(v / TILE_PX) * self.n_tiles_u + u / TILE_PX]
    }
}

/// The pixels `[i0, i1]` (of `0..n`) whose centres `i + 0.5` lie in `[lo, hi]`, a pixel wider on
/// each side for rounding; `None` when none does.
fn pixel_span(lo: f64, hi: f64, n: usize) -> Option<[usize; 2]> {
    if !(lo.is_finite() && hi.is_finite()) {
        return Some([0, n - 1]);
    }
    let first = (lo - 0.5).floor() - 1.0;
    let last = (hi - 0.5).ceil() + 1.0;
    if last < 0.0 || first > (n - 1) as f64 {
        return None;
    }
    Some([first.max(0.0) as usize, last.min((n - 1) as f64) as usize])
}

/// The pixels of `camera` whose rays may meet `aabb`: the bounds of its corners' images, or the
/// whole image when a corner is not in front of the camera.
fn camera_range(camera: &Camera, aabb: &Aabb) -> Option<PixelRange> {
    let [width, height] = camera.size_px().map(|n| n as usize);
    let (mut u_lo, mut u_hi, mut v_lo, mut v_hi) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for corner in 0..8 {
        let p = [
            if corner & 1 == 0 { aabb.mins.x } else { aabb.maxs.x },
            if corner & 2 == 0 { aabb.mins.y } else { aabb.maxs.y },
            if corner & 4 == 0 { aabb.mins.z } else { aabb.maxs.z },
        ]
        .map(f64::from);
        let Some([u, v, _]) = camera.pixel_from_world(p) else {
            return Some([0, width - 1, 0, height - 1]);
        };
        u_lo = u_lo.min(u);
        u_hi = u_hi.max(u);
        v_lo = v_lo.min(v);
        v_hi = v_hi.max(v);
    }
    let [u0, u1] = pixel_span(u_lo, u_hi, width)?;
    let [v0, v1] = pixel_span(v_lo, v_hi, height)?;
    Some([u0, u1, v0, v1])
}

/// The heightmap cells whose straight-down rays may meet `aabb` (columns along x, rows along y).
fn grid_range(grid: &HeightmapGrid, aabb: &Aabb) -> Option<PixelRange> {
    let cells = |lo: f32, hi: f32, k: usize| {
        let to_cells = |w: f32| (f64::from(w) - grid.min_corner_m[k]) / grid.pixel_m;
        (to_cells(lo), to_cells(hi))
    };
    let (u_lo, u_hi) = cells(aabb.mins.x, aabb.maxs.x, 0);
    let (v_lo, v_hi) = cells(aabb.mins.y, aabb.maxs.y, 1);
    let [u0, u1] = pixel_span(u_lo, u_hi, grid.n_cols)?;
    let [v0, v1] = pixel_span(v_lo, v_hi, grid.n_rows)?;
    Some([u0, u1, v0, v1])
}

/// A straight-down heightmap ray's hit on the table top, cast once. Parry's slab test of an
/// axis-aligned box reads a vertical ray's x and y only to ask whether it passes over the box, so
/// every such ray from one height that meets the top face gets the same time of impact and normal,
/// bit for bit; the cached hit stands for parry's over the face less a margin, and rays near its
/// edges are cast as any other.
struct TableTop {
    /// The table's index among the surfaces.
    surface: usize,
    /// Where the cached hit is used: `[x_min, x_max, y_min, y_max]`, world metres.
    inner: [f64; 4],
    /// Parry's time of impact and normal there.
    toi: f32,
    normal: [f64; 3],
}

/// Margin of the table top's face where rays are cast through parry, metres.
const TABLE_TOP_MARGIN_M: f64 = 1e-3;

impl TableTop {
    /// The table top of `surfaces` for straight-down rays from height `top_z_m`, when there is
    /// one table surface and parry answers the same at its inner face's corners and centre.
    fn find(surfaces: &[Surface<'_>], top_z_m: f64, max_toi: f64) -> Option<TableTop> {
        let mut tables = surfaces.iter().enumerate().filter(|(_, s)| s.tag == Tag::Table);
        let (surface, table) = tables.next()?;
        if tables.next().is_some() {
            return None;
        }
        table.collider.shape().as_cuboid()?;
        let (lo, hi) = (table.aabb.mins, table.aabb.maxs);
        let inner = [
            f64::from(lo.x) + TABLE_TOP_MARGIN_M,
            f64::from(hi.x) - TABLE_TOP_MARGIN_M,
            f64::from(lo.y) + TABLE_TOP_MARGIN_M,
            f64::from(hi.y) - TABLE_TOP_MARGIN_M,
        ];
        if inner[0] >= inner[1] || inner[2] >= inner[3] {
            return None;
        }
        let down = |x: f64, y: f64| {
            let ray = Ray::new(
                Vector::new(x as f32, y as f32, top_z_m as f32),
                Vector::new(0.0, 0.0, -1.0),
            );
            table
                .collider
                .shape()
                .cast_ray_and_get_normal(table.collider.position(), &ray, max_toi as f32, true)
                .map(|h| {
                    (
                        h.time_of_impact.to_bits(),
                        [h.normal.x, h.normal.y, h.normal.z].map(f32::to_bits),
                    )
                })
        };
        let centre = down(0.5 * (inner[0] + inner[1]), 0.5 * (inner[2] + inner[3]))?;
        let corners = [
            (inner[0], inner[2]),
            (inner[0], inner[3]),
            (inner[1], inner[2]),
            (inner[1], inner[3]),
        ];
        if corners.iter().any(|&(x, y)| down(x, y) != Some(centre)) {
            return None;
        }
        Some(TableTop {
            surface,
            inner,
            toi: f32::from_bits(centre.0),
            normal: centre.1.map(|b| f64::from(f32::from_bits(b))),
        })
    }

    /// Whether the cached hit is parry's for the straight-down ray from `origin`.
    fn covers(&self, origin: [f64; 3]) -> bool {
        let [x0, x1, y0, y1] = self.inner;
        (x0..=x1).contains(&origin[0]) && (y0..=y1).contains(&origin[1])
    }
}

fn cast(surfaces: &[Surface<'_>], candidates: &[usize], origin: [f64; 3], dir: [f64; 3], max_toi: f64) -> Option<Hit> {
    cast_over(surfaces, candidates, origin, dir, max_toi, None)
}

/// [`cast`], with the table top's hit taken from `table` where it covers the ray (a straight-down
/// ray from the height `table` was found for).
fn cast_over(
    surfaces: &[Surface<'_>],
    candidates: &[usize],
    origin: [f64; 3],
    dir: [f64; 3],
    max_toi: f64,
    table: Option<&TableTop>,
) -> Option<Hit> {
    let inv_dir = dir.map(|d| if d.abs() < 1e-12 { 1e12_f64.copysign(d) } else { 1.0 / d });
    let ray = Ray::new(
        Vector::new(origin[0] as f32, origin[1] as f32, origin[2] as f32),
        Vector::new(dir[0] as f32, dir[1] as f32, dir[2] as f32),
    );
    let mut best: Option<Hit> = None;
    for &k in candidates {
        let s = &surfaces[k];
        let limit = best.as_ref().map_or(max_toi, |b| b.toi);
        if !meets_aabb(&s.aabb, origin, inv_dir, limit) {
            continue;
        }
        let hit = match table {
            // Parry's answer: its hit when no further than the limit.
            Some(t) if t.surface == k && t.covers(origin) => (t.toi <= limit as f32).then_some((t.toi, t.normal)),
            _ => s
                .collider
                .shape()
                .cast_ray_and_get_normal(s.collider.position(), &ray, limit as f32, true)
                .map(|h| (h.time_of_impact, [h.normal.x, h.normal.y, h.normal.z].map(f64::from))),
        };
        let Some((toi, normal)) = hit else {
            continue;
        };
        let toi = f64::from(toi);
        if toi < limit {
            best = Some(Hit {
                toi,
                normal,
                surface: k,
            });
        }
    }
    best
}

fn shade(rgb: [f64; 3], normal: [f64; 3]) -> [f64; 3] {
    let norm = (LIGHT[0] * LIGHT[0] + LIGHT[1] * LIGHT[1] + LIGHT[2] * LIGHT[2]).sqrt();
    let lambert = ((normal[0] * LIGHT[0] + normal[1] * LIGHT[1] + normal[2] * LIGHT[2]) / norm).clamp(0.0, 1.0);
    let k = AMBIENT + (1.0 - AMBIENT) * lambert;
    rgb.map(|c| c * k)
}

/// Four draws of about a standard normal from two 64-bit words of the stream: each the sum of
/// four of their bytes as uniforms (Irwin–Hall, n = 4), centred and scaled to unit variance. Its
/// density is within a few per cent of a normal's inside 2σ and it never passes √12 ≈ 3.46σ; its
/// steps of 0.007σ vanish in millimetre depths and 8-bit colours. A sensor's noise needs no more,
/// and it costs no logarithm or cosine.
fn gaussians(rng: &mut ChaCha8Rng) -> [f64; 4] {
    // A byte is uniform on 0..256: mean 127.5, variance (256² − 1) / 12; four of them add up.
    const MEAN: f64 = 4.0 * 127.5;
    const PER_SIGMA: f64 = 0.006_765_875_086_793_228; // 1 / √(4 · 65535 / 12)
    let normal = |word: u64| {
        let sum = (word & 0xff) + ((word >> 8) & 0xff) + ((word >> 16) & 0xff) + ((word >> 24) & 0xff);
        (sum as f64 - MEAN) * PER_SIGMA
    };
    let (a, b) = (rng.next_u64(), rng.next_u64());
    [normal(a), normal(a >> 32), normal(b), normal(b >> 32)]
}

/// `x.round()` (half away from zero) for |x| < 2⁵², without a call into libm: the integer part by
/// truncation, one further from zero when the rest is at least a half.
pub(crate) fn round_half_away(x: f64) -> f64 {
    let whole = x as i64 as f64;
    let rest = x - whole;
    // Without branches: noisy values would make them unpredictable.
    whole + f64::from(u8::from(rest >= 0.5)) - f64::from(u8::from(rest <= -0.5))
}

fn to_u8(c: f64) -> u8 {
    round_half_away(c).clamp(0.0, 255.0) as u8
}

impl Simulator {
    /// The camera's colour, depth (along the optical axis, in the camera's depth units; 0 where
    /// nothing is seen) and object-id images of the scene as it is now.
    pub fn render(&self, camera: &Camera, noise: Option<&RenderNoise>) -> Result<Rendered, SimError> {
        self.render_culled(camera, noise, true)
    }

    /// [`Simulator::render`], with culling or testing every surface for every ray.
    pub(crate) fn render_culled(
        &self,
        camera: &Camera,
        noise: Option<&RenderNoise>,
        cull: bool,
    ) -> Result<Rendered, SimError> {
        let surfaces = surfaces(self.world());
        let [width, height] = camera.size_px();
        let tiles = if cull {
            Tiles::new(
                width as usize,
                height as usize,
                surfaces.iter().map(|s| camera_range(camera, &s.aabb)),
            )
        } else {
            Tiles::everything(surfaces.len())
        };
        let origin = camera.center_in_world_m();
        let n = width as usize * height as usize;
        let (mut rgb, mut depth, mut object_idx) =
            (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
        let mut rng = noise.map(|n| ChaCha8Rng::seed_from_u64(n.seed));
        let max_depth_m = f64::from(u16::MAX) * camera.depth_scale_m();
        for v in 0..height {
            for u in 0..width {
                // The ray's component along the optical axis is 1: its time of impact is the depth.
                let dir = camera.ray_in_world(f64::from(u) + 0.5, f64::from(v) + 0.5);
                match cast(&surfaces, tiles.at(u as usize, v as usize), origin, dir, max_depth_m) {
                    Some(hit) => {
                        let s = &surfaces[hit.surface];
                        let mut color = shade(s.rgb, hit.normal);
                        let mut depth_m = hit.toi;
                        if let (Some(noise), Some(rng)) = (noise, rng.as_mut()) {
                            let [d, r, g, b] = gaussians(rng);
                            depth_m += noise.depth_sigma_m * d;
                            for (c, z) in color.iter_mut().zip([r, g, b]) {
                                *c += noise.color_sigma * z;
                            }
                        }
                        rgb.push(color.map(to_u8));
                        depth.push(
                            round_half_away(depth_m / camera.depth_scale_m()).clamp(0.0, f64::from(u16::MAX)) as u16,
                        );
                        object_idx.push(match s.tag {
                            Tag::Object(i) => Some(i),
                            _ => None,
                        });
                    }
                    None => {
                        rgb.push([0, 0, 0]);
                        depth.push(0);
                        object_idx.push(None);
                    }
                }
            }
        }
        let image =
            RgbdImage::new(width, height, rgb, depth).map_err(|e| SimError::invalid("camera", e.to_string()))?;
        Ok(Rendered { image, object_idx })
    }

    /// The orthographic top-down heightmap of the scene as it is now on `grid`: per cell the world
    /// z and colour of the highest surface straight below the cell's centre.
    pub fn render_heightmap(&self, grid: &HeightmapGrid, noise: Option<&RenderNoise>) -> Result<Heightmap, SimError> {
        self.render_heightmap_culled(grid, noise, true)
    }

    /// [`Simulator::render_heightmap`], with culling or testing every surface for every ray; each
    /// casts the table top once (`TableTop`).
    pub(crate) fn render_heightmap_culled(
        &self,
        grid: &HeightmapGrid,
        noise: Option<&RenderNoise>,
        cull: bool,
    ) -> Result<Heightmap, SimError> {
        self.render_heightmap_with(grid, noise, cull, true)
    }

    /// Whether a heightmap of the scene casts its table top once (`TableTop`).
    #[cfg(test)]
    pub(crate) fn heightmap_casts_table_once(&self) -> bool {
        let max_toi = 2.0 * HEIGHTMAP_RAY_TOP_M;
        TableTop::find(&surfaces(self.world()), HEIGHTMAP_RAY_TOP_M, max_toi).is_some()
    }

    /// [`Simulator::render_heightmap_culled`], with the table top cast once or through every ray.
    pub(crate) fn render_heightmap_with(
        &self,
        grid: &HeightmapGrid,
        noise: Option<&RenderNoise>,
        cull: bool,
        table_once: bool,
    ) -> Result<Heightmap, SimError> {
        let surfaces = surfaces(self.world());
        let max_toi = 2.0 * HEIGHTMAP_RAY_TOP_M;
        let table = if table_once {
            TableTop::find(&surfaces, HEIGHTMAP_RAY_TOP_M, max_toi)
        } else {
            None
        };
        let tiles = if cull {
            Tiles::new(
                grid.n_cols,
                grid.n_rows,
                surfaces.iter().map(|s| grid_range(grid, &s.aabb)),
            )
        } else {
            Tiles::everything(surfaces.len())
        };
        let n = grid.n_rows * grid.n_cols;
        let (mut z_m, mut rgb) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let mut rng = noise.map(|n| ChaCha8Rng::seed_from_u64(n.seed));
        let down = [0.0, 0.0, -1.0];
        for row in 0..grid.n_rows {
            for col in 0..grid.n_cols {
                let [x, y] = grid.cell_center_m(row, col);
                let candidates = tiles.at(col, row);
                match cast_over(
                    &surfaces,
                    candidates,
                    [x, y, HEIGHTMAP_RAY_TOP_M],
                    down,
                    max_toi,
                    table.as_ref(),
                ) {
                    Some(hit) => {
                        let mut z = HEIGHTMAP_RAY_TOP_M - hit.toi;
                        let mut color = shade(surfaces[hit.surface].rgb, hit.normal);
                        if let (Some(noise), Some(rng)) = (noise, rng.as_mut()) {
                            let [d, r, g, b] = gaussians(rng);
                            z += noise.depth_sigma_m * d;
                            for (c, w) in color.iter_mut().zip([r, g, b]) {
                                *c += noise.color_sigma * w;
                            }
                        }
                        z_m.push(z as f32);
                        rgb.push(color.map(to_u8));
                    }
                    None => {
                        z_m.push(f32::NAN);
                        rgb.push([0, 0, 0]);
                    }
                }
            }
        }
        Heightmap::new(*grid, z_m, rgb).map_err(|e| SimError::invalid("heightmap", e.to_string()))
    }
}
