//! Energy landscapes: a goal's energy as one object moves over a grid of the table, everything
//! else fixed, with the gradient at every cell (what the workbench draws as a heatmap and arrows).
//!
//! The landscape is computed through the concepts' `RelationEnergy` / `ShapeEnergy` traits, the
//! same energies the sampler minimises; a relation term is averaged over its subject × reference
//! pairs. Physical priors are not part of it: it shows what the learned concepts say.

use serde::{Deserialize, Serialize};

use crate::energy::{BoxPair, ConceptEnergy};
use crate::error::{Error, Result};
use crate::goal::{Goal, Term};
use crate::library::Library;
use crate::scene::Scene;

/// Cells evaluated in one batched call (several grid rows at once).
const CELLS_PER_BATCH: usize = 512;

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
    let terms: Vec<&Term> = match query.term_idx {
        Some(t) => vec![goal.terms.get(t).ok_or_else(|| {
            Error::invalid(format!(
                "landscape: no term {t}; the goal has {} terms",
                goal.terms.len()
            ))
        })?],
        None => goal.terms.iter().collect(),
    };
    let (x_range, y_range) = (scene.workspace.x, scene.workspace.y);
    let n_total = query.n_cells * query.n_cells;
    let mut energy = vec![0.0f32; n_total];
    let mut grad = vec![[0.0f32; 2]; n_total];
    let mut start = 0;
    while start < n_total {
        if should_stop() {
            return Ok(None);
        }
        let cells: Vec<[f64; 2]> = (start..(start + CELLS_PER_BATCH).min(n_total))
            .map(|c| cell_center(x_range, y_range, query.n_cells, c))
            .collect();
        for term in &terms {
            let evaluation = TermAtCells {
                scene,
                centers,
                object_idx: query.object_idx,
                cells: &cells,
            };
            evaluation.add_to(term, library, &mut energy[start..], &mut grad[start..])?;
        }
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

/// One term evaluated with one object placed at each of several cells.
struct TermAtCells<'a> {
    scene: &'a Scene,
    centers: &'a [[f64; 2]],
    object_idx: usize,
    cells: &'a [[f64; 2]],
}

impl TermAtCells<'_> {
    /// Centre of object `idx` when the moving object is at cell `cell`.
    fn center(&self, idx: usize, cell: usize) -> [f32; 2] {
        let c = if idx == self.object_idx {
            self.cells[cell]
        } else {
            self.centers[idx]
        };
        [c[0] as f32, c[1] as f32]
    }

    fn size(&self, idx: usize) -> [f32; 2] {
        let s = self.scene.objects[idx].footprint().size();
        [s[0] as f32, s[1] as f32]
    }

    /// Adds the term's energy and gradient at each cell to `energy` and `grad`.
    fn add_to(&self, term: &Term, library: &Library, energy: &mut [f32], grad: &mut [[f32; 2]]) -> Result<()> {
        let n_cells = self.cells.len();
        match (term, library.energy(term.concept())?) {
            (
                Term::Relation {
                    subjects, references, ..
                },
                ConceptEnergy::Relation(net),
            ) => {
                let pairs_per_cell: Vec<(usize, usize)> = subjects
                    .iter()
                    .flat_map(|&s| references.iter().map(move |&r| (s, r)))
                    .collect();
                let n_pairs = pairs_per_cell.len();
                if n_pairs == 0 {
                    return Ok(());
                }
                let mut pairs = Vec::with_capacity(n_cells * n_pairs);
                for cell in 0..n_cells {
                    for &(s, r) in &pairs_per_cell {
                        pairs.push(BoxPair {
                            subject_center: self.center(s, cell),
                            subject_size: self.size(s),
                            reference_center: self.center(r, cell),
                            reference_size: self.size(r),
                        });
                    }
                }
                let mut pair_energy = vec![0.0f32; pairs.len()];
                let mut grad_subject = vec![[0.0f32; 2]; pairs.len()];
                let mut grad_reference = vec![[0.0f32; 2]; pairs.len()];
                net.energy_and_grad(&pairs, &mut pair_energy, &mut grad_subject, &mut grad_reference);
                let scale = 1.0 / n_pairs as f32;
                for cell in 0..n_cells {
                    for (k, &(s, r)) in pairs_per_cell.iter().enumerate() {
                        let p = cell * n_pairs + k;
                        debug_assert!(pair_energy[p].is_finite(), "non-finite relation energy");
                        energy[cell] += scale * pair_energy[p];
                        for axis in 0..2 {
                            if s == self.object_idx {
                                grad[cell][axis] += scale * grad_subject[p][axis];
                            }
                            if r == self.object_idx {
                                grad[cell][axis] += scale * grad_reference[p][axis];
                            }
                        }
                    }
                }
            }
            (Term::Shape { members, .. }, ConceptEnergy::Shape(net)) => {
                let n_members = members.len();
                if n_members == 0 {
                    return Ok(());
                }
                let mut sets = Vec::with_capacity(n_cells * n_members);
                for cell in 0..n_cells {
                    sets.extend(members.iter().map(|&m| self.center(m, cell)));
                }
                let mut set_energy = vec![0.0f32; n_cells];
                let mut set_grad = vec![[0.0f32; 2]; sets.len()];
                net.energy_and_grad(&sets, n_members, &mut set_energy, &mut set_grad);
                let moving = members.iter().position(|&m| m == self.object_idx);
                for cell in 0..n_cells {
                    debug_assert!(set_energy[cell].is_finite(), "non-finite shape energy");
                    energy[cell] += set_energy[cell];
                    if let Some(k) = moving {
                        let g = set_grad[cell * n_members + k];
                        grad[cell][0] += g[0];
                        grad[cell][1] += g[1];
                    }
                }
            }
            (term, _) => {
                return Err(Error::invalid(format!(
                    "concept {:?} is used as a {} but its energy is of the other kind",
                    term.concept(),
                    if matches!(term, Term::Relation { .. }) {
                        "relation"
                    } else {
                        "shape"
                    }
                )));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
