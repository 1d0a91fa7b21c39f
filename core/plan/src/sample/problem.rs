//! A goal posed for the sampler: its terms resolved to energies and index lists, the movable
//! objects, the batched evaluation of every term and the physical priors, and the frames of a chain.

use crate::energy::{BoxPair, ConceptEnergy, RelationEnergy, ShapeEnergy};
use crate::error::{Error, Result};
use crate::goal::{Goal, Term};
use crate::sample::report::{Frame, FrameSink, TermEnergies, TermModel, TermVerdict};
use crate::sample::settings::{ROWS_PER_CHECK, SHAPE_WORK_PER_CHECK, SamplerSettings};
use crate::scene::Scene;

/// One term, resolved to its energy and its index lists.
pub(super) enum ResolvedTerm<'a> {
    Relation {
        energy: &'a dyn RelationEnergy,
        /// (subject, reference) object indices.
        pairs: Vec<(usize, usize)>,
        threshold: f32,
        floor: f64,
    },
    Shape {
        energy: &'a dyn ShapeEnergy,
        members: Vec<usize>,
        threshold: f32,
        floor: f64,
    },
}

impl ResolvedTerm<'_> {
    pub(super) fn threshold(&self) -> f32 {
        match self {
            ResolvedTerm::Relation { threshold, .. } | ResolvedTerm::Shape { threshold, .. } => *threshold,
        }
    }

    /// The term's energy as the sampler minimises it, and whether its gradient counts.
    pub(super) fn floored(&self, e: f64) -> (f64, bool) {
        let floor = match self {
            ResolvedTerm::Relation { floor, .. } | ResolvedTerm::Shape { floor, .. } => *floor,
        };
        if e < floor { (floor, false) } else { (e, true) }
    }

    /// Rows this term needs in the batch buffers per layout.
    pub(super) fn rows(&self) -> usize {
        match self {
            ResolvedTerm::Relation { pairs, .. } => pairs.len(),
            ResolvedTerm::Shape { members, .. } => members.len(),
        }
    }
}

/// A model's floor, kept below its threshold so the floor never changes a verdict.
pub(super) fn floor_of(model: &TermModel) -> f64 {
    match model.floor {
        Some(f) if f.is_finite() && f < model.threshold => f64::from(f),
        _ => f64::NEG_INFINITY,
    }
}

/// The goal made concrete: what moves, the terms, the priors' geometry.
pub(super) struct Problem<'a> {
    pub(super) scene: &'a Scene,
    pub(super) settings: &'a SamplerSettings,
    pub(super) terms: Vec<ResolvedTerm<'a>>,
    /// The goal's terms as grounded, for the verdicts' ids.
    pub(super) goal_terms: Vec<Term>,
    pub(super) movable: Vec<usize>,
    /// Half extents of each object's footprint (yaw fixed).
    pub(super) half_m: Vec<[f64; 2]>,
    /// Footprint sizes as the energies take them.
    pub(super) size_f32: Vec<[f32; 2]>,
    /// Range of centres that keeps each object's footprint inside the workspace.
    pub(super) center_lo: Vec<[f64; 2]>,
    pub(super) center_hi: Vec<[f64; 2]>,
    /// Object pairs the no-overlap prior keeps apart (at least one movable).
    pub(super) apart_pairs: Vec<(usize, usize)>,
}

/// Energies and gradients of a batch of layouts.
pub(super) struct Evaluation {
    /// n_batch × n_terms.
    pub(super) term_energy: Vec<f64>,
    /// n_batch × n_terms: as minimised (each pair's or set's energy raised to the term's floor).
    pub(super) term_effective: Vec<f64>,
    /// n_batch × n_terms: largest pair energy.
    pub(super) term_worst: Vec<f64>,
    /// n_batch.
    pub(super) prior: Vec<f64>,
    /// n_batch: overlaps and workspace exits.
    pub(super) n_physical: Vec<usize>,
    /// n_batch × n_objects: gradient of the terms' sum with respect to each centre.
    pub(super) grad: Vec<[f64; 2]>,
    /// n_batch × n_objects: gradient of the priors with respect to each centre.
    pub(super) prior_grad: Vec<[f64; 2]>,
}

/// A goal's terms resolved as the sampler resolves them (the same models, pairs and floors), for
/// evaluating many layouts that differ in one object: the energy landscape.
pub(crate) struct TermField<'a> {
    pub(super) problem: Problem<'a>,
}

impl<'a> TermField<'a> {
    /// The terms of `goal` with their `models`; `settings` only fixes the priors' geometry, which
    /// the field leaves out.
    pub(crate) fn new(
        scene: &'a Scene,
        goal: &Goal,
        models: &'a [TermModel],
        settings: &'a SamplerSettings,
    ) -> Result<Self> {
        Ok(TermField {
            problem: Problem::new(scene, goal, models, settings)?,
        })
    }

    /// Adds, for each of `cells`, the sum of the floored terms with object `object_idx` centred
    /// on the cell and every other object at `centers`, into `energy`, and its gradient with
    /// respect to that object's centre into `grad`.
    pub(crate) fn add_at_cells(
        &self,
        centers: &[[f64; 2]],
        object_idx: usize,
        cells: &[[f64; 2]],
        energy: &mut [f32],
        grad: &mut [[f32; 2]],
    ) {
        let problem = &self.problem;
        let (n_obj, n_terms, n_batch) = (problem.n_objects(), problem.terms.len(), cells.len());
        let mut layouts = Vec::with_capacity(n_batch * n_obj);
        for cell in cells {
            let at = layouts.len() + object_idx;
            layouts.extend_from_slice(centers);
            layouts[at] = *cell;
        }
        let mut buf = problem.buffers(n_batch);
        let mut eval = problem.evaluation(n_batch);
        problem.evaluate(&layouts, n_batch, &mut buf, &mut eval);
        for b in 0..n_batch {
            let e: f64 = eval.term_effective[b * n_terms..(b + 1) * n_terms].iter().sum();
            energy[b] += e as f32;
            let g = eval.grad[b * n_obj + object_idx];
            grad[b][0] += g[0] as f32;
            grad[b][1] += g[1] as f32;
        }
    }
}

/// A run's sink, with the batch it is in.
pub(super) struct Watch<'a> {
    pub(super) round: usize,
    pub(super) sink: &'a mut dyn FrameSink,
}

impl Evaluation {
    /// Room for `n_rows` more layouts' scores.
    pub(super) fn reserve(&mut self, n_rows: usize, n_terms: usize) {
        self.term_energy.reserve(n_rows * n_terms);
        self.term_effective.reserve(n_rows * n_terms);
        self.term_worst.reserve(n_rows * n_terms);
        self.prior.reserve(n_rows);
        self.n_physical.reserve(n_rows);
    }

    /// Copies layout `from` of `other` (scores and gradients) into layout `to` of this one.
    pub(super) fn copy_row_from(&mut self, other: &Evaluation, from: usize, to: usize, n_terms: usize, n_obj: usize) {
        let (src, dst) = (from * n_terms..(from + 1) * n_terms, to * n_terms);
        self.term_energy[dst..dst + n_terms].copy_from_slice(&other.term_energy[src.clone()]);
        self.term_effective[dst..dst + n_terms].copy_from_slice(&other.term_effective[src.clone()]);
        self.term_worst[dst..dst + n_terms].copy_from_slice(&other.term_worst[src]);
        self.prior[to] = other.prior[from];
        self.n_physical[to] = other.n_physical[from];
        let (src, dst) = (from * n_obj..(from + 1) * n_obj, to * n_obj);
        self.grad[dst..dst + n_obj].copy_from_slice(&other.grad[src.clone()]);
        self.prior_grad[dst..dst + n_obj].copy_from_slice(&other.prior_grad[src]);
    }

    /// Appends the scores (not the gradients) of the first `n_batch` layouts of `other`.
    pub(super) fn extend_scores(&mut self, other: &Evaluation, n_batch: usize, n_terms: usize) {
        self.term_energy
            .extend_from_slice(&other.term_energy[..n_batch * n_terms]);
        self.term_effective
            .extend_from_slice(&other.term_effective[..n_batch * n_terms]);
        self.term_worst
            .extend_from_slice(&other.term_worst[..n_batch * n_terms]);
        self.prior.extend_from_slice(&other.prior[..n_batch]);
        self.n_physical.extend_from_slice(&other.n_physical[..n_batch]);
    }
}

/// Reused buffers for the energies' batched calls.
pub(super) struct Buffers {
    pub(super) pairs: Vec<BoxPair>,
    pub(super) energy: Vec<f32>,
    pub(super) grad_a: Vec<[f32; 2]>,
    pub(super) grad_b: Vec<[f32; 2]>,
    pub(super) set_centers: Vec<[f32; 2]>,
}

impl<'a> Problem<'a> {
    pub(super) fn new(
        scene: &'a Scene,
        goal: &Goal,
        models: &'a [TermModel],
        settings: &'a SamplerSettings,
    ) -> Result<Self> {
        if models.len() != goal.terms.len() {
            return Err(Error::invalid(format!(
                "the sampler got {} concept models for {} terms",
                models.len(),
                goal.terms.len()
            )));
        }
        let n_objects = scene.objects.len();
        let in_scene = |i: &usize| *i < n_objects;
        if !goal.movable.iter().all(in_scene) {
            return Err(Error::invalid("the goal names an object the scene does not have"));
        }
        let mut terms = Vec::with_capacity(goal.terms.len());
        let mut overlap_ok: Vec<(usize, usize)> = Vec::new();
        for (term, model) in goal.terms.iter().zip(models) {
            if !model.threshold.is_finite() {
                return Err(Error::invalid(format!(
                    "concept {:?} has no finite threshold",
                    term.concept()
                )));
            }
            let resolved = match (term, &model.energy) {
                (
                    Term::Relation {
                        subjects, references, ..
                    },
                    ConceptEnergy::Relation(energy),
                ) => {
                    if subjects.is_empty() || references.is_empty() {
                        return Err(Error::invalid(format!(
                            "term {:?} has no subjects or no references",
                            term.concept()
                        )));
                    }
                    let mut pairs = Vec::with_capacity(subjects.len() * references.len());
                    for &s in subjects {
                        for &r in references {
                            if !in_scene(&s) || !in_scene(&r) {
                                return Err(Error::invalid("the goal names an object the scene does not have"));
                            }
                            pairs.push((s, r));
                            if model.allows_overlap {
                                overlap_ok.push((s.min(r), s.max(r)));
                            }
                        }
                    }
                    ResolvedTerm::Relation {
                        energy: energy.as_ref(),
                        pairs,
                        threshold: model.threshold,
                        floor: floor_of(model),
                    }
                }
                (Term::Shape { members, .. }, ConceptEnergy::Shape(energy)) => {
                    if members.is_empty() || !members.iter().all(in_scene) {
                        return Err(Error::invalid(format!(
                            "term {:?} has no members in the scene",
                            term.concept()
                        )));
                    }
                    ResolvedTerm::Shape {
                        energy: energy.as_ref(),
                        members: members.clone(),
                        threshold: model.threshold,
                        floor: floor_of(model),
                    }
                }
                (term, _) => {
                    return Err(Error::invalid(format!(
                        "concept {:?} is used as a {} but its energy is of the other kind",
                        term.concept(),
                        match term {
                            Term::Relation { .. } => "relation",
                            Term::Shape { .. } => "shape",
                        }
                    )));
                }
            };
            terms.push(resolved);
        }
        let footprints: Vec<_> = scene.objects.iter().map(|o| o.footprint()).collect();
        let half_m: Vec<[f64; 2]> = footprints
            .iter()
            .map(|f| [0.5 * f.size()[0], 0.5 * f.size()[1]])
            .collect();
        let size_f32 = footprints
            .iter()
            .map(|f| [f.size()[0] as f32, f.size()[1] as f32])
            .collect();
        let ws = scene.workspace;
        // A micrometre inside the edges: a centre clamped to `lo + half` can put its footprint's
        // edge a rounding error outside the workspace, and the plan would not be physical.
        const EDGE_MARGIN_M: f64 = 1e-6;
        let range = |lo: f64, hi: f64, half: f64| {
            if lo + half + EDGE_MARGIN_M <= hi - half - EDGE_MARGIN_M {
                (lo + half + EDGE_MARGIN_M, hi - half - EDGE_MARGIN_M)
            } else {
                let mid = 0.5 * (lo + hi);
                (mid, mid)
            }
        };
        let mut center_lo = Vec::with_capacity(n_objects);
        let mut center_hi = Vec::with_capacity(n_objects);
        for h in &half_m {
            let (x0, x1) = range(ws.x[0], ws.x[1], h[0]);
            let (y0, y1) = range(ws.y[0], ws.y[1], h[1]);
            center_lo.push([x0, y0]);
            center_hi.push([x1, y1]);
        }
        let mut is_movable = vec![false; n_objects];
        for &i in &goal.movable {
            is_movable[i] = true;
        }
        let mut apart_pairs = Vec::new();
        for i in 0..n_objects {
            for j in (i + 1)..n_objects {
                if (is_movable[i] || is_movable[j]) && !overlap_ok.contains(&(i, j)) {
                    apart_pairs.push((i, j));
                }
            }
        }
        Ok(Problem {
            scene,
            settings,
            terms,
            goal_terms: goal.terms.clone(),
            movable: goal.movable.clone(),
            half_m,
            size_f32,
            center_lo,
            center_hi,
            apart_pairs,
        })
    }

    pub(super) fn n_objects(&self) -> usize {
        self.scene.objects.len()
    }

    /// Every term judged on one layout, and the layout's evaluation.
    pub(super) fn term_reports(&self, centers: &[[f64; 2]], buf: &mut Buffers) -> (Vec<TermVerdict>, Evaluation) {
        let mut eval = self.evaluation(1);
        self.evaluate(centers, 1, buf, &mut eval);
        let terms = self
            .terms
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let energies = TermEnergies {
                    energy: eval.term_energy[k],
                    floored_energy: eval.term_effective[k],
                    worst_energy: eval.term_worst[k],
                    threshold: f64::from(t.threshold()),
                };
                TermVerdict::new(self.scene, &self.goal_terms[k], energies)
            })
            .collect();
        (terms, eval)
    }

    pub(super) fn buffers(&self, n_batch: usize) -> Buffers {
        let rows = self.terms.iter().map(ResolvedTerm::rows).max().unwrap_or(0) * n_batch;
        Buffers {
            pairs: Vec::with_capacity(rows),
            energy: vec![0.0; rows],
            grad_a: vec![[0.0; 2]; rows],
            grad_b: vec![[0.0; 2]; rows],
            set_centers: Vec::with_capacity(rows),
        }
    }

    pub(super) fn evaluation(&self, n_batch: usize) -> Evaluation {
        let n_terms = self.terms.len();
        Evaluation {
            term_energy: vec![0.0; n_batch * n_terms],
            term_effective: vec![0.0; n_batch * n_terms],
            term_worst: vec![0.0; n_batch * n_terms],
            prior: vec![0.0; n_batch],
            n_physical: vec![0; n_batch],
            grad: vec![[0.0; 2]; n_batch * self.n_objects()],
            prior_grad: vec![[0.0; 2]; n_batch * self.n_objects()],
        }
    }

    /// Energies and gradients of `n_batch` layouts (`centers` holds n_batch × n_objects centres).
    pub(super) fn evaluate(&self, centers: &[[f64; 2]], n_batch: usize, buf: &mut Buffers, out: &mut Evaluation) {
        self.evaluate_until(centers, n_batch, buf, out, &|| false);
    }

    /// As `evaluate`, asking `should_stop` between chunks of the energies' batched calls; false
    /// (and `out` partly written) when it answered true.
    pub(super) fn evaluate_until(
        &self,
        centers: &[[f64; 2]],
        n_batch: usize,
        buf: &mut Buffers,
        out: &mut Evaluation,
        should_stop: &dyn Fn() -> bool,
    ) -> bool {
        let n_obj = self.n_objects();
        let n_terms = self.terms.len();
        out.grad[..n_batch * n_obj].iter_mut().for_each(|g| *g = [0.0; 2]);
        out.prior_grad[..n_batch * n_obj].iter_mut().for_each(|g| *g = [0.0; 2]);
        let f32c = |c: [f64; 2]| [c[0] as f32, c[1] as f32];
        for (k, term) in self.terms.iter().enumerate() {
            match term {
                ResolvedTerm::Relation { energy, pairs, .. } => {
                    let rows = pairs.len() * n_batch;
                    buf.pairs.clear();
                    for b in 0..n_batch {
                        let layout = &centers[b * n_obj..(b + 1) * n_obj];
                        buf.pairs.extend(pairs.iter().map(|&(s, r)| BoxPair {
                            subject_center: f32c(layout[s]),
                            subject_size: self.size_f32[s],
                            reference_center: f32c(layout[r]),
                            reference_size: self.size_f32[r],
                        }));
                    }
                    for lo in (0..rows).step_by(ROWS_PER_CHECK) {
                        if should_stop() {
                            return false;
                        }
                        let hi = (lo + ROWS_PER_CHECK).min(rows);
                        energy.energy_and_grad(
                            &buf.pairs[lo..hi],
                            &mut buf.energy[lo..hi],
                            &mut buf.grad_a[lo..hi],
                            &mut buf.grad_b[lo..hi],
                        );
                    }
                    let inv = 1.0 / pairs.len() as f64;
                    for b in 0..n_batch {
                        let (mut sum, mut effective, mut worst) = (0.0, 0.0, f64::NEG_INFINITY);
                        let grad = &mut out.grad[b * n_obj..(b + 1) * n_obj];
                        for (p, &(s, r)) in pairs.iter().enumerate() {
                            let row = b * pairs.len() + p;
                            let e = f64::from(buf.energy[row]);
                            let (e_min, pulls) = term.floored(e);
                            sum += e;
                            effective += e_min;
                            worst = worst.max(e);
                            if pulls {
                                for a in 0..2 {
                                    grad[s][a] += inv * f64::from(buf.grad_a[row][a]);
                                    grad[r][a] += inv * f64::from(buf.grad_b[row][a]);
                                }
                            }
                        }
                        out.term_energy[b * n_terms + k] = sum * inv;
                        out.term_effective[b * n_terms + k] = effective * inv;
                        out.term_worst[b * n_terms + k] = worst;
                    }
                }
                ResolvedTerm::Shape { energy, members, .. } => {
                    buf.set_centers.clear();
                    for b in 0..n_batch {
                        let layout = &centers[b * n_obj..(b + 1) * n_obj];
                        buf.set_centers.extend(members.iter().map(|&m| f32c(layout[m])));
                    }
                    let n = members.len();
                    let sets_per_check = (SHAPE_WORK_PER_CHECK / (n * n)).max(1);
                    for lo in (0..n_batch).step_by(sets_per_check) {
                        if should_stop() {
                            return false;
                        }
                        let hi = (lo + sets_per_check).min(n_batch);
                        energy.energy_and_grad(
                            &buf.set_centers[lo * n..hi * n],
                            n,
                            &mut buf.energy[lo..hi],
                            &mut buf.grad_a[lo * n..hi * n],
                        );
                    }
                    for b in 0..n_batch {
                        let e = f64::from(buf.energy[b]);
                        let (e_min, pulls) = term.floored(e);
                        let grad = &mut out.grad[b * n_obj..(b + 1) * n_obj];
                        if pulls {
                            for (p, &m) in members.iter().enumerate() {
                                let row = b * members.len() + p;
                                for a in 0..2 {
                                    grad[m][a] += f64::from(buf.grad_a[row][a]);
                                }
                            }
                        }
                        out.term_energy[b * n_terms + k] = e;
                        out.term_effective[b * n_terms + k] = e_min;
                        out.term_worst[b * n_terms + k] = e;
                    }
                }
            }
        }
        for b in 0..n_batch {
            let layout = &centers[b * n_obj..(b + 1) * n_obj];
            let grad = &mut out.prior_grad[b * n_obj..(b + 1) * n_obj];
            let (prior, n_physical) = self.priors(layout, grad);
            out.prior[b] = prior;
            out.n_physical[b] = n_physical;
        }
        true
    }

    /// The physical priors of one layout: adds their gradient into `grad`, returns their energy and the
    /// number of footprints that overlap (where not allowed) or leave the workspace.
    pub(super) fn priors(&self, layout: &[[f64; 2]], grad: &mut [[f64; 2]]) -> (f64, usize) {
        let w = self.settings.prior_weight;
        let gap = self.settings.clearance_m;
        let mut energy = 0.0;
        let mut n_physical = 0;
        for &i in &self.movable {
            for a in 0..2 {
                let below = self.center_lo[i][a] - layout[i][a];
                let above = layout[i][a] - self.center_hi[i][a];
                if below > 0.0 {
                    energy += w * below * below;
                    grad[i][a] -= 2.0 * w * below;
                }
                if above > 0.0 {
                    energy += w * above * above;
                    grad[i][a] += 2.0 * w * above;
                }
                if below > 1e-9 || above > 1e-9 {
                    n_physical += 1;
                }
            }
        }
        for &(i, j) in &self.apart_pairs {
            let d = [layout[i][0] - layout[j][0], layout[i][1] - layout[j][1]];
            let touch = [
                self.half_m[i][0] + self.half_m[j][0],
                self.half_m[i][1] + self.half_m[j][1],
            ];
            let pen = [touch[0] + gap - d[0].abs(), touch[1] + gap - d[1].abs()];
            if pen[0] <= 0.0 || pen[1] <= 0.0 {
                continue;
            }
            if touch[0] - d[0].abs() > 1e-9 && touch[1] - d[1].abs() > 1e-9 {
                n_physical += 1;
            }
            // Push apart along the axis of least penetration; a tie in position pushes i towards +.
            let a = if pen[0] <= pen[1] { 0 } else { 1 };
            let p = pen[a];
            let dir = if d[a] >= 0.0 { 1.0 } else { -1.0 };
            energy += w * p * p;
            grad[i][a] -= 2.0 * w * p * dir;
            grad[j][a] += 2.0 * w * p * dir;
        }
        (energy, n_physical)
    }

    pub(super) fn clamp(&self, i: usize, c: [f64; 2]) -> [f64; 2] {
        [
            c[0].clamp(self.center_lo[i][0], self.center_hi[i][0]),
            c[1].clamp(self.center_lo[i][1], self.center_hi[i][1]),
        ]
    }

    pub(super) fn n_unsatisfied(&self, eval: &Evaluation, b: usize) -> usize {
        let n_terms = self.terms.len();
        self.terms
            .iter()
            .enumerate()
            .filter(|(k, t)| eval.term_worst[b * n_terms + k] >= f64::from(t.threshold()))
            .count()
    }

    pub(super) fn total(&self, eval: &Evaluation, b: usize) -> f64 {
        let n_terms = self.terms.len();
        eval.term_effective[b * n_terms..(b + 1) * n_terms].iter().sum::<f64>() + eval.prior[b]
    }

    /// Chain `b`'s frame at `step` from a batch evaluation (`centers`: that chain's layout).
    pub(super) fn frame(&self, step: usize, centers: Vec<[f64; 2]>, eval: &Evaluation, b: usize) -> Frame {
        let n_terms = self.terms.len();
        let row = b * n_terms..(b + 1) * n_terms;
        Frame {
            step,
            centers,
            term_energies: eval.term_energy[row.clone()].to_vec(),
            floored_energies: eval.term_effective[row.clone()].to_vec(),
            satisfied: self
                .terms
                .iter()
                .zip(&eval.term_worst[row])
                .map(|(t, &worst)| worst < f64::from(t.threshold()))
                .collect(),
            prior_energy: eval.prior[b],
            total: self.total(eval, b),
        }
    }

    /// The chain that leads the batch: fewest failures (terms, physical violations), then the
    /// lowest total, then the lowest index.
    pub(super) fn leading_chain(&self, eval: &Evaluation, n_chains: usize) -> usize {
        let key = |chain: usize| {
            (
                self.n_unsatisfied(eval, chain) + eval.n_physical[chain],
                self.total(eval, chain),
            )
        };
        (0..n_chains)
            .min_by(|&a, &b| {
                let (ka, kb) = (key(a), key(b));
                ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1)).then(a.cmp(&b))
            })
            .unwrap_or(0)
    }
}
