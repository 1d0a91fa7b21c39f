//! The Langevin loop: batches of chains from the current layout and random restarts, RMSprop
//! steps with annealed noise, rounds until a chain ends with every term holding. A chain that
//! nothing can move any more (no noise left, no term pulling, no prior pushing) stops: it is not
//! evaluated again, and its last layout and energies stand for its remaining steps, which are
//! exactly what running them would give.

use rand::Rng as _;
use rand_chacha::ChaCha8Rng;

use crate::goal::Layout;
use crate::sample::problem::{Buffers, Evaluation};
use crate::sample::problem::{Problem, Watch};
use crate::sample::report::{ChainEnd, ChainStart, LiveFrame, SampleResult, SampleWork};

impl<'a> Problem<'a> {
    pub(super) fn run(
        &self,
        rng: &mut ChaCha8Rng,
        should_stop: &dyn Fn() -> bool,
        watch: &mut Watch<'_>,
    ) -> Option<SampleResult> {
        let s = self.settings;
        let n_obj = self.n_objects();
        let n_chains = s.n_chains;
        let n_terms = self.terms.len();
        let start = self.scene.centers();

        // Initial layouts: chain 0 as the scene is, the others with the movable objects anywhere.
        let mut centers: Vec<[f64; 2]> = Vec::with_capacity(n_chains * n_obj);
        for chain in 0..n_chains {
            centers.extend_from_slice(&start);
            if chain > 0 {
                for &i in &self.movable {
                    let lo = self.center_lo[i];
                    let hi = self.center_hi[i];
                    centers[chain * n_obj + i] = [
                        lo[0] + (hi[0] - lo[0]) * rng.random::<f64>(),
                        lo[1] + (hi[1] - lo[1]) * rng.random::<f64>(),
                    ];
                }
            }
        }

        let mut buf = self.buffers(n_chains);
        let mut eval = self.evaluation(n_chains);
        let mut active = ActiveChains::new(self, n_chains);
        let mut work = SampleWork {
            rounds: 1,
            chain_steps_planned: n_chains * s.n_steps,
            ..SampleWork::default()
        };
        let mut mean_square = vec![[0.0f64; 2]; n_chains * n_obj];
        let n_slots = self.movable.len();
        // Per step and chain: the movable centres, then the term rows and the priors of the evaluation.
        let mut traj: Vec<[f64; 2]> = Vec::new();
        let mut traj_eval = self.evaluation(0);
        if s.record_frames {
            traj.reserve(s.n_steps * n_chains * n_slots);
            traj_eval.reserve(s.n_steps * n_chains, n_terms);
        }

        const BETA: f64 = 0.9;
        const MAX_NORMALISED: f64 = 3.0;
        // The priors are quadratic hinges w·p², so −g/(2w) is the move that undoes a violation p; half
        // of it per object, as both objects of a pair move. Kept out of the preconditioner, whose
        // memory a stiff prior spike would otherwise fill for many steps.
        const MAX_PRIOR_MOVE_M: f64 = 0.05;
        let prior_gain = if s.prior_weight > 0.0 {
            0.25 / s.prior_weight
        } else {
            0.0
        };
        let decay = (s.final_step_m / s.step_m).ln();
        for step in 0..s.n_steps {
            if should_stop() {
                return None;
            }
            if !active.evaluate_until(self, &centers, &mut buf, &mut eval, should_stop) {
                return None;
            }
            work.chain_steps += active.n_active();
            if s.record_frames {
                for chain in 0..n_chains {
                    traj.extend(self.movable.iter().map(|&i| centers[chain * n_obj + i]));
                }
                traj_eval.extend_scores(&eval, n_chains, n_terms);
            }
            if watch.sink.wants_frame() {
                let chain = self.leading_chain(&eval, n_chains);
                let frame = self.frame(step, centers[chain * n_obj..(chain + 1) * n_obj].to_vec(), &eval, chain);
                watch.sink.frame(LiveFrame {
                    round: watch.round,
                    chain,
                    n_steps: s.n_steps,
                    frame,
                });
            }
            if step + 1 == s.n_steps {
                break;
            }
            let frac = if s.n_steps > 2 {
                step as f64 / (s.n_steps - 2) as f64
            } else {
                1.0
            };
            let step_m = s.step_m * (decay * frac).exp();
            let noise_m = if frac < s.noise_until {
                s.noise_m * (1.0 - frac / s.noise_until).powi(2)
            } else {
                0.0
            };
            // The noise only decays, so once it is zero a chain at rest stays at rest.
            if noise_m == 0.0 {
                active.stop_resting(self, &eval);
            }
            for chain in 0..n_chains {
                if !active.is_active(chain) {
                    continue;
                }
                for &i in &self.movable {
                    let idx = chain * n_obj + i;
                    let mut c = centers[idx];
                    for a in 0..2 {
                        let g = eval.grad[idx][a];
                        let ms = &mut mean_square[idx][a];
                        *ms = if step == 0 {
                            g * g
                        } else {
                            BETA * *ms + (1.0 - BETA) * g * g
                        };
                        let rms = ms.sqrt();
                        let normalised = if rms > 0.0 {
                            (g / rms).clamp(-MAX_NORMALISED, MAX_NORMALISED)
                        } else {
                            0.0
                        };
                        c[a] -= step_m * normalised;
                        let prior_move = prior_gain * eval.prior_grad[idx][a];
                        c[a] -= prior_move.clamp(-MAX_PRIOR_MOVE_M, MAX_PRIOR_MOVE_M);
                        if noise_m > 0.0 {
                            c[a] += noise_m * standard_normal(rng);
                        }
                    }
                    centers[idx] = self.clamp(i, c);
                }
            }
        }

        // Every chain's end, judged by the concepts' verdicts, then the energy.
        let chains: Vec<ChainEnd> = (0..n_chains)
            .map(|chain| ChainEnd {
                start: if chain == 0 {
                    ChainStart::Current
                } else {
                    ChainStart::Random
                },
                layout: Layout {
                    centers: centers[chain * n_obj..(chain + 1) * n_obj].to_vec(),
                },
                total: self.total(&eval, chain),
                n_unsatisfied: self.n_unsatisfied(&eval, chain),
            })
            .collect();
        let best_chain = self.leading_chain(&eval, n_chains);

        let frames = if s.record_frames {
            (0..s.n_steps)
                .map(|step| {
                    let mut frame_centers = start.clone();
                    let base = (step * n_chains + best_chain) * n_slots;
                    for (slot, &i) in self.movable.iter().enumerate() {
                        frame_centers[i] = traj[base + slot];
                    }
                    self.frame(step, frame_centers, &traj_eval, step * n_chains + best_chain)
                })
                .collect()
        } else {
            Vec::new()
        };

        let chosen = self.settle(chains[best_chain].layout.centers.clone(), &start, &mut buf);
        let (terms, final_eval) = self.term_reports(&chosen, &mut buf);
        Some(SampleResult {
            layout: Layout { centers: chosen },
            best_chain,
            frames,
            chains,
            terms,
            prior_energy: final_eval.prior[0],
            total: self.total(&final_eval, 0),
            n_physical_violations: final_eval.n_physical[0],
            work: SampleWork {
                chains_stopped_early: active.n_stopped(),
                ..work
            },
        })
    }
}

/// Which chains of a batch still move, and the evaluation of only those.
struct ActiveChains {
    active: Vec<bool>,
    /// The active chains' layouts, gathered, and their evaluation.
    centers: Vec<[f64; 2]>,
    eval: Evaluation,
}

impl ActiveChains {
    fn new(problem: &Problem<'_>, n_chains: usize) -> ActiveChains {
        ActiveChains {
            active: vec![true; n_chains],
            centers: Vec::with_capacity(n_chains * problem.n_objects()),
            eval: problem.evaluation(n_chains),
        }
    }

    fn is_active(&self, chain: usize) -> bool {
        self.active[chain]
    }

    fn n_active(&self) -> usize {
        self.active.iter().filter(|&&a| a).count()
    }

    fn n_stopped(&self) -> usize {
        self.active.len() - self.n_active()
    }

    /// Stops every chain whose step would not move it: no movable object has a gradient of the
    /// terms (each pair and set at its floor) or of the priors. Only while no noise is added.
    fn stop_resting(&mut self, problem: &Problem<'_>, eval: &Evaluation) {
        let n_obj = problem.n_objects();
        for (chain, active) in self.active.iter_mut().enumerate() {
            if *active
                && problem.movable.iter().all(|&i| {
                    let idx = chain * n_obj + i;
                    eval.grad[idx] == [0.0; 2] && eval.prior_grad[idx] == [0.0; 2]
                })
            {
                *active = false;
            }
        }
    }

    /// Evaluates the active chains of `centers` into their rows of `eval`; a stopped chain's rows
    /// keep its last evaluation (its layout has not changed). False when `should_stop` answered true.
    fn evaluate_until(
        &mut self,
        problem: &Problem<'_>,
        centers: &[[f64; 2]],
        buf: &mut Buffers,
        eval: &mut Evaluation,
        should_stop: &dyn Fn() -> bool,
    ) -> bool {
        let n_chains = self.active.len();
        let n_active = self.n_active();
        if n_active == n_chains {
            return problem.evaluate_until(centers, n_chains, buf, eval, should_stop);
        }
        if n_active == 0 {
            return true;
        }
        let n_obj = problem.n_objects();
        let chains: Vec<usize> = (0..n_chains).filter(|&c| self.active[c]).collect();
        self.centers.clear();
        for &c in &chains {
            self.centers.extend_from_slice(&centers[c * n_obj..(c + 1) * n_obj]);
        }
        if !problem.evaluate_until(&self.centers, n_active, buf, &mut self.eval, should_stop) {
            return false;
        }
        let n_terms = problem.terms.len();
        for (row, &c) in chains.iter().enumerate() {
            eval.copy_row_from(&self.eval, row, c, n_terms, n_obj);
        }
        true
    }
}

/// One draw of N(0, 1) by the Box–Muller transform (two uniforms from the RNG).
pub(super) fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // in (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
