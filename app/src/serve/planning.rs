//! The server's one door to the planner: sampler settings, the frames a plan streams, and the
//! chains' end layouts, as the page shows them.
//!
//! This adapter keeps the rest of the server independent of the sampler's own types. Until the
//! core's Langevin sampler is in main it runs a small Langevin loop of its own over the same
//! energy traits (learned concept energies plus in-bounds and no-overlap priors); no rule for any
//! concept is written here.

use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use srem_core::{BoxPair, ConceptEnergy, Goal, Library, Scene, Term};

/// Sampler settings the page can change; `Default` is the planner's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// Langevin steps per chain.
    pub steps: usize,
    /// Chains run side by side; the lowest final energy wins.
    pub chains: usize,
    /// Initial noise, metres per step; annealed linearly to zero.
    pub noise: f64,
    /// Gradient step size, metres² per unit of energy.
    pub step_size: f64,
    /// Seed of the sampler's random draws.
    pub seed: u64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            steps: 100,
            chains: 8,
            noise: 0.01,
            step_size: 0.002,
            seed: 0,
        }
    }
}

impl Settings {
    /// Refuses settings outside what the server will run.
    pub fn validate(&self) -> anyhow::Result<()> {
        anyhow::ensure!(
            (1..=2000).contains(&self.steps),
            "settings.steps: {} is not in 1..=2000",
            self.steps
        );
        anyhow::ensure!(
            (1..=64).contains(&self.chains),
            "settings.chains: {} is not in 1..=64",
            self.chains
        );
        anyhow::ensure!(
            self.noise.is_finite() && (0.0..=0.2).contains(&self.noise),
            "settings.noise: {} is not in [0, 0.2]",
            self.noise
        );
        anyhow::ensure!(
            self.step_size.is_finite() && self.step_size > 0.0 && self.step_size <= 1.0,
            "settings.step_size: {} is not in (0, 1]",
            self.step_size
        );
        Ok(())
    }
}

/// One iteration of the winning chain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Frame {
    /// Iteration index, 0 = the start.
    pub step: usize,
    /// Table-plane centre of every object of the scene, in scene order.
    pub centers: Vec<[f64; 2]>,
    /// Each goal term's energy, in goal order.
    pub term_energies: Vec<f32>,
    /// Energy of the physical priors (bounds, overlap).
    pub prior_energy: f32,
    /// Sum of the terms and the priors.
    pub total: f32,
}

/// Where one chain ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChainEnd {
    /// Table-plane centre of every object.
    pub centers: Vec<[f64; 2]>,
    /// Final total energy.
    pub total: f32,
    /// Final energy of each term.
    pub term_energies: Vec<f32>,
}

/// A finished plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanOutcome {
    /// Every iteration of the winning chain.
    pub frames: Vec<Frame>,
    /// Every chain's end.
    pub chains: Vec<ChainEnd>,
    /// Index of the winning chain.
    pub best_chain: usize,
}

/// Runs the sampler. `Ok(None)` when `should_stop` answered true between steps.
pub fn plan(
    scene: &Scene,
    goal: &Goal,
    library: &Library,
    settings: &Settings,
    should_stop: &dyn Fn() -> bool,
) -> anyhow::Result<Option<PlanOutcome>> {
    settings.validate()?;
    for term in &goal.terms {
        library.energy(term.concept())?;
    }
    let model = Model::new(scene, goal, library);
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let mut chains = Vec::with_capacity(settings.chains);
    let mut best: Option<(usize, Vec<Frame>)> = None;
    for chain in 0..settings.chains {
        let mut centers = scene.centers();
        if chain > 0 {
            for &m in &goal.movable {
                centers[m] = model.random_center(m, &mut rng);
            }
        }
        let mut frames = Vec::with_capacity(settings.steps + 1);
        frames.push(model.frame(0, &centers)?.0);
        for step in 1..=settings.steps {
            if should_stop() {
                return Ok(None);
            }
            let (_, grad) = model.frame(step, &centers)?;
            let anneal = 1.0 - step as f64 / settings.steps as f64;
            for &m in &goal.movable {
                for axis in 0..2 {
                    let noise = settings.noise * anneal * standard_normal(&mut rng);
                    let delta = (-settings.step_size * grad[m][axis]).clamp(-0.05, 0.05);
                    centers[m][axis] += delta + noise;
                }
                centers[m] = model.clamp_to_workspace(m, centers[m]);
            }
            frames.push(model.frame(step, &centers)?.0);
        }
        let last = frames.last().cloned().unwrap_or_else(|| Frame {
            step: 0,
            centers: centers.clone(),
            term_energies: Vec::new(),
            prior_energy: 0.0,
            total: 0.0,
        });
        chains.push(ChainEnd {
            centers: last.centers,
            total: last.total,
            term_energies: last.term_energies,
        });
        if best.as_ref().is_none_or(|(b, _)| last.total < chains[*b].total) {
            best = Some((chain, frames));
        }
    }
    let (best_chain, frames) = best.unwrap_or_default();
    Ok(Some(PlanOutcome {
        frames,
        chains,
        best_chain,
    }))
}

fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random_range(f64::EPSILON..1.0);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Strength of the no-overlap prior, energy per square metre of overlap.
const OVERLAP_WEIGHT: f64 = 2000.0;

struct Model<'a> {
    scene: &'a Scene,
    goal: &'a Goal,
    library: &'a Library,
    /// Pairs of objects allowed to overlap (an inside term relates them).
    may_overlap: Vec<(usize, usize)>,
}

impl<'a> Model<'a> {
    fn new(scene: &'a Scene, goal: &'a Goal, library: &'a Library) -> Self {
        let mut may_overlap = Vec::new();
        for term in &goal.terms {
            if let Term::Relation {
                concept,
                subjects,
                references,
            } = term
                && concept == "inside"
            {
                for &s in subjects {
                    for &r in references {
                        may_overlap.push((s.min(r), s.max(r)));
                    }
                }
            }
        }
        Model {
            scene,
            goal,
            library,
            may_overlap,
        }
    }

    fn half_size(&self, idx: usize) -> [f64; 2] {
        let s = self.scene.objects[idx].footprint().size();
        [0.5 * s[0], 0.5 * s[1]]
    }

    fn clamp_to_workspace(&self, idx: usize, c: [f64; 2]) -> [f64; 2] {
        let h = self.half_size(idx);
        let ws = &self.scene.workspace;
        let clamp = |v: f64, lo: f64, hi: f64| if lo > hi { 0.5 * (lo + hi) } else { v.clamp(lo, hi) };
        [
            clamp(c[0], ws.x[0] + h[0], ws.x[1] - h[0]),
            clamp(c[1], ws.y[0] + h[1], ws.y[1] - h[1]),
        ]
    }

    fn random_center(&self, idx: usize, rng: &mut ChaCha8Rng) -> [f64; 2] {
        let ws = &self.scene.workspace;
        let c = [rng.random_range(ws.x[0]..ws.x[1]), rng.random_range(ws.y[0]..ws.y[1])];
        self.clamp_to_workspace(idx, c)
    }

    /// The frame at `centers`, and the gradient of the total with respect to every centre.
    fn frame(&self, step: usize, centers: &[[f64; 2]]) -> anyhow::Result<(Frame, Vec<[f64; 2]>)> {
        let mut grad = vec![[0.0f64; 2]; centers.len()];
        let mut term_energies = Vec::with_capacity(self.goal.terms.len());
        let f32c = |c: [f64; 2]| [c[0] as f32, c[1] as f32];
        for term in &self.goal.terms {
            let energy = match (term, self.library.energy(term.concept())?) {
                (
                    Term::Relation {
                        subjects, references, ..
                    },
                    ConceptEnergy::Relation(net),
                ) => {
                    let pairs: Vec<(usize, usize)> = subjects
                        .iter()
                        .flat_map(|&s| references.iter().map(move |&r| (s, r)))
                        .collect();
                    let boxes: Vec<BoxPair> = pairs
                        .iter()
                        .map(|&(s, r)| {
                            let (hs, hr) = (self.half_size(s), self.half_size(r));
                            BoxPair {
                                subject_center: f32c(centers[s]),
                                subject_size: [2.0 * hs[0] as f32, 2.0 * hs[1] as f32],
                                reference_center: f32c(centers[r]),
                                reference_size: [2.0 * hr[0] as f32, 2.0 * hr[1] as f32],
                            }
                        })
                        .collect();
                    let n = boxes.len().max(1) as f32;
                    let mut e = vec![0.0; boxes.len()];
                    let mut gs = vec![[0.0; 2]; boxes.len()];
                    let mut gr = vec![[0.0; 2]; boxes.len()];
                    net.energy_and_grad(&boxes, &mut e, &mut gs, &mut gr);
                    for (k, &(s, r)) in pairs.iter().enumerate() {
                        for axis in 0..2 {
                            grad[s][axis] += f64::from(gs[k][axis] / n);
                            grad[r][axis] += f64::from(gr[k][axis] / n);
                        }
                    }
                    e.iter().sum::<f32>() / n
                }
                (Term::Shape { members, .. }, ConceptEnergy::Shape(net)) => {
                    let set: Vec<[f32; 2]> = members.iter().map(|&m| f32c(centers[m])).collect();
                    let mut e = [0.0f32];
                    let mut g = vec![[0.0; 2]; set.len()];
                    net.energy_and_grad(&set, set.len(), &mut e, &mut g);
                    for (k, &m) in members.iter().enumerate() {
                        grad[m][0] += f64::from(g[k][0]);
                        grad[m][1] += f64::from(g[k][1]);
                    }
                    e[0]
                }
                (term, _) => anyhow::bail!("concept {:?} has an energy of the other kind", term.concept()),
            };
            term_energies.push(energy);
        }
        let prior = self.overlap_prior(centers, &mut grad);
        let total = term_energies.iter().sum::<f32>() + prior as f32;
        let frame = Frame {
            step,
            centers: centers.to_vec(),
            term_energies,
            prior_energy: prior as f32,
            total,
        };
        Ok((frame, grad))
    }

    /// Overlap area of every pair of footprints (except those an inside term relates), weighted.
    fn overlap_prior(&self, centers: &[[f64; 2]], grad: &mut [[f64; 2]]) -> f64 {
        let mut energy = 0.0;
        for i in 0..centers.len() {
            for j in i + 1..centers.len() {
                if self.may_overlap.contains(&(i, j)) {
                    continue;
                }
                let (hi, hj) = (self.half_size(i), self.half_size(j));
                let overlap = |axis: usize| {
                    (centers[i][axis] + hi[axis]).min(centers[j][axis] + hj[axis])
                        - (centers[i][axis] - hi[axis]).max(centers[j][axis] - hj[axis])
                };
                let (ox, oy) = (overlap(0), overlap(1));
                if ox <= 0.0 || oy <= 0.0 {
                    continue;
                }
                energy += OVERLAP_WEIGHT * ox * oy;
                let away = |axis: usize| {
                    if centers[i][axis] <= centers[j][axis] {
                        1.0
                    } else {
                        -1.0
                    }
                };
                let (gx, gy) = (OVERLAP_WEIGHT * oy * away(0), OVERLAP_WEIGHT * ox * away(1));
                grad[i][0] += gx;
                grad[i][1] += gy;
                grad[j][0] -= gx;
                grad[j][1] -= gy;
            }
        }
        energy
    }
}
