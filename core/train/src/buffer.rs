//! The replay buffer of past Langevin negatives (improved contrastive divergence).

use rand::Rng as _;
use rand_chacha::ChaCha8Rng;

/// Holds up to `capacity` past negatives; when full, a new one replaces a random old one.
#[derive(Debug, Clone)]
pub(crate) struct ReplayBuffer<T> {
    items: Vec<T>,
    capacity: usize,
}

impl<T: Clone> ReplayBuffer<T> {
    pub(crate) fn new(capacity: usize) -> Self {
        ReplayBuffer {
            items: Vec::new(),
            capacity,
        }
    }

    pub(crate) fn push(&mut self, item: T, rng: &mut ChaCha8Rng) {
        if self.items.len() < self.capacity {
            self.items.push(item);
        } else {
            let i = rng.random_range(0..self.items.len());
            self.items[i] = item;
        }
    }

    /// A uniformly drawn stored negative.
    pub(crate) fn sample(&self, rng: &mut ChaCha8Rng) -> Option<&T> {
        if self.items.is_empty() {
            return None;
        }
        Some(&self.items[rng.random_range(0..self.items.len())])
    }

    /// Once the buffer holds more than a batch of `negatives`, replaces each with a stored one with
    /// probability `share` (the rest start fresh), drawing in the same order for every kind.
    pub(crate) fn refill(&self, negatives: &mut [T], share: f32, rng: &mut ChaCha8Rng) {
        if self.items.len() <= negatives.len() {
            return;
        }
        for q in negatives.iter_mut() {
            if rng.random::<f32>() < share
                && let Some(old) = self.sample(rng)
            {
                *q = old.clone();
            }
        }
    }
}
