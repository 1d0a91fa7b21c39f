//! Settling: moved objects that need not move are put back where that loosens no term.

use crate::sample::problem::{Buffers, Problem};

impl<'a> Problem<'a> {
    /// Puts back every moved object whose return makes no verdict worse, adds no physical violation
    /// and raises no term's energy as minimised (each pair's or set's energy raised to its floor):
    /// move only what must move. A term that holds at least as well as its typical example sits at
    /// its floor, so a return that keeps it there is taken; one that loosens a term is not, however
    /// loose its threshold (a member put back where it was would bend the shape it was moved into).
    pub(super) fn settle(&self, mut layout: Vec<[f64; 2]>, start: &[[f64; 2]], buf: &mut Buffers) -> Vec<[f64; 2]> {
        const TOLERANCE: f64 = 1e-9;
        let n_terms = self.terms.len();
        let mut eval = self.evaluation(1);
        self.evaluate(&layout, 1, buf, &mut eval);
        let mut key = (self.n_unsatisfied(&eval, 0), eval.n_physical[0]);
        let mut effective = eval.term_effective[..n_terms].to_vec();
        for &i in &self.movable {
            if layout[i] == start[i] {
                continue;
            }
            let moved_to = layout[i];
            layout[i] = start[i];
            self.evaluate(&layout, 1, buf, &mut eval);
            let candidate = (self.n_unsatisfied(&eval, 0), eval.n_physical[0]);
            let no_term_rises = eval.term_effective[..n_terms]
                .iter()
                .zip(&effective)
                .all(|(new, old)| *new <= old + TOLERANCE);
            if candidate.0 <= key.0 && candidate.1 <= key.1 && no_term_rises {
                key = candidate;
                effective.copy_from_slice(&eval.term_effective[..n_terms]);
            } else {
                layout[i] = moved_to;
            }
        }
        layout
    }
}
