//! Energy landscapes: a goal's energy as one object moves over a grid of the table, everything
//! else fixed, with the gradient at every cell (what the workbench draws as a heatmap and arrows).
//!
//! The landscape's terms are resolved and evaluated by the sampler's own code (`term_models`, then
//! the sampler's term evaluation): a relation term averaged over its subject × reference pairs,
//! each pair's (or a shape's set) energy raised to the term's floor, so it shows the energy the
//! sampler descends. Physical priors are not part of it: it shows what the learned concepts say.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::goal::{Goal, Term};
use crate::library::Library;
use crate::sample::{SamplerSettings, TermField};
use crate::scene::Scene;
use crate::term_models::term_models;

/// Cells evaluated in one batched call (several grid rows at once), at most.
const CELLS_PER_BATCH: usize = 512;
/// Relation pairs (or members² of a shape) of one batched call at most: a term of many pairs takes
/// fewer cells per call, so `should_stop` is asked often whatever the goal's size.
const WORK_PER_BATCH: usize = 32_768;

/// What to evaluate: which object moves, which term (or the sum of all), and how fine the grid is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct LandscapeQuery {
    /// Index of the object moved over the grid.
    pub object_idx: usize,
    /// Index into `Goal::terms`, or `None` for the sum of every term.
    pub term_idx: Option<usize>,
    /// Cells along each axis of the workspace (the grid is `n_cells × n_cells`).
    pub n_cells: usize,
}

/// A goal's energy over a grid of the workspace, for one object.
///
/// # Invariant
/// `energy` and `grad` hold `n_cells * n_cells` values, row-major with the row along world x
/// (row `i` has x = `x_range[0] + (i + 0.5) * cell_x`) and the column along world y, which is the
/// overhead view's screen layout (screen down = +x, screen right = +y).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Landscape {
    /// What was evaluated.
    pub query: LandscapeQuery,
    /// The grid's extent along world x, metres (the workspace's).
    pub x_range: [f64; 2],
    /// The grid's extent along world y, metres.
    pub y_range: [f64; 2],
    /// Energy with the object's centre at each cell's centre.
    pub energy: Vec<f32>,
    /// Gradient of that energy with respect to the object's centre (d/dx, d/dy), per metre.
    pub grad: Vec<[f32; 2]>,
}

impl Landscape {
    /// World centre of cell (`row`, `col`).
    pub fn cell_center(&self, row: usize, col: usize) -> [f64; 2] {
        cell_center(
            self.x_range,
            self.y_range,
            self.query.n_cells,
            row * self.query.n_cells + col,
        )
    }

    /// Smallest and largest energy over the grid.
    pub fn energy_range(&self) -> [f32; 2] {
        self.energy
            .iter()
            .fold([f32::INFINITY, f32::NEG_INFINITY], |[lo, hi], &e| {
                [lo.min(e), hi.max(e)]
            })
    }
}

fn cell_center(x_range: [f64; 2], y_range: [f64; 2], n_cells: usize, cell: usize) -> [f64; 2] {
    let (row, col) = (cell / n_cells, cell % n_cells);
    let cell_x = (x_range[1] - x_range[0]) / n_cells as f64;
    let cell_y = (y_range[1] - y_range[0]) / n_cells as f64;
    [
        x_range[0] + (row as f64 + 0.5) * cell_x,
        y_range[0] + (col as f64 + 0.5) * cell_y,
    ]
}

/// The energy landscape of `query.object_idx` with every other object at `centers`
/// (table-plane centres in scene order, for instance one frame of a replay).
///
/// `should_stop` is asked between batches; when it answers true the evaluation stops and the
/// result is `Ok(None)` (a newer request has made this one moot).
pub fn landscape(
    scene: &Scene,
    centers: &[[f64; 2]],
    goal: &Goal,
    library: &Library,
    query: LandscapeQuery,
    should_stop: &dyn Fn() -> bool,
) -> Result<Option<Landscape>> {
    let n_objects = scene.objects.len();
    if centers.len() != n_objects {
        return Err(Error::invalid(format!(
            "landscape: {} centres given for {n_objects} objects",
            centers.len()
        )));
    }
    if query.object_idx >= n_objects {
        return Err(Error::invalid(format!(
            "landscape: no object with index {}",
            query.object_idx
        )));
    }
    if !(2..=256).contains(&query.n_cells) {
        return Err(Error::invalid(format!(
            "landscape: {} cells per axis, expected 2 to 256",
            query.n_cells
        )));
    }
    let terms = match query.term_idx {
        Some(t) => Goal::new(vec![goal.terms.get(t).cloned().ok_or_else(|| {
            Error::invalid(format!(
                "landscape: no term {t}; the goal has {} terms",
                goal.terms.len()
            ))
        })?]),
        None => goal.clone(),
    };
    let models = term_models(library, scene, &terms)?;
    let settings = SamplerSettings::default();
    let field = TermField::new(scene, &terms, &models, &settings)?;
    let (x_range, y_range) = (scene.workspace.x, scene.workspace.y);
    let n_total = query.n_cells * query.n_cells;
    let mut energy = vec![0.0f32; n_total];
    let mut grad = vec![[0.0f32; 2]; n_total];
    let work_per_cell = terms
        .terms
        .iter()
        .map(|term| match term {
            Term::Relation {
                subjects, references, ..
            } => subjects.len() * references.len(),
            Term::Shape { members, .. } => members.len() * members.len(),
        })
        .max()
        .unwrap_or(1)
        .max(1);
    let cells_per_batch = (WORK_PER_BATCH / work_per_cell).clamp(1, CELLS_PER_BATCH);
    let mut start = 0;
    while start < n_total {
        let cells: Vec<[f64; 2]> = (start..(start + cells_per_batch).min(n_total))
            .map(|c| cell_center(x_range, y_range, query.n_cells, c))
            .collect();
        if should_stop() {
            return Ok(None);
        }
        field.add_at_cells(
            centers,
            query.object_idx,
            &cells,
            &mut energy[start..],
            &mut grad[start..],
        );
        start += cells.len();
    }
    Ok(Some(Landscape {
        query,
        x_range,
        y_range,
        energy,
        grad,
    }))
}
