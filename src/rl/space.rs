//! Observation and action spaces, after Gymnasium's `spaces.Discrete` and `spaces.Box`.
//!
//! Observations are always `f32` (Gymnasium's `Box(dtype=np.float32)`); a `Discrete` action is an
//! index in `0..n`, a `Box` action a slice of `f32` of the box's flattened size.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::rng::EnvRng;

/// A space of values, as in Gymnasium.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type")]
pub enum Space {
    /// The integers `0..n` (Gymnasium's `Discrete(n)` with `start = 0`).
    Discrete { n: usize },
    /// The box `low <= x <= high`, element-wise, of the given shape (flattened row-major).
    /// Infinite bounds are allowed, as in Gymnasium.
    #[serde(rename = "Box")]
    Box {
        low: Vec<f32>,
        high: Vec<f32>,
        shape: Vec<usize>,
    },
}

/// An action handed to [`crate::rl::env::Env::step`]. Borrowed so that stepping allocates nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action<'a> {
    Discrete(usize),
    Box(&'a [f32]),
}

/// An owned action, for storing and sampling.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum OwnedAction {
    Discrete(usize),
    Box(Vec<f32>),
}

impl OwnedAction {
    pub fn as_action(&self) -> Action<'_> {
        match self {
            OwnedAction::Discrete(a) => Action::Discrete(*a),
            OwnedAction::Box(v) => Action::Box(v),
        }
    }
}

impl Space {
    /// What an action of this space is, for error messages (in Portuguese).
    pub fn describe(&self) -> String {
        match self {
            Space::Discrete { n } => format!("Discrete({n}): um inteiro de 0 a {}", n.saturating_sub(1)),
            Space::Box { shape, .. } => format!("Box de forma {shape:?}"),
        }
    }

    /// A box with the same bounds on every element of a 1-D vector.
    pub fn uniform_box(low: f32, high: f32, len: usize) -> Space {
        Space::Box {
            low: vec![low; len],
            high: vec![high; len],
            shape: vec![len],
        }
    }

    /// A 1-D box with per-element bounds.
    pub fn vector_box(low: Vec<f32>, high: Vec<f32>) -> Space {
        let len = low.len();
        Space::Box {
            low,
            high,
            shape: vec![len],
        }
    }

    /// Number of scalars in one element of the space once flattened (1 for `Discrete`).
    pub fn flat_dim(&self) -> usize {
        match self {
            Space::Discrete { .. } => 1,
            Space::Box { shape, .. } => shape.iter().product(),
        }
    }

    /// Whether `values` (an observation, or a `Box` action) lies in this `Box`.
    /// Always false for `Discrete`, whose elements are indices.
    pub fn contains_values(&self, values: &[f32]) -> bool {
        match self {
            Space::Discrete { .. } => false,
            Space::Box { low, high, .. } => {
                values.len() == low.len()
                    && values
                        .iter()
                        .zip(low.iter().zip(high))
                        .all(|(v, (lo, hi))| *v >= *lo && *v <= *hi)
            }
        }
    }

    /// Whether `action` is an element of this space.
    pub fn contains(&self, action: Action<'_>) -> bool {
        match (self, action) {
            (Space::Discrete { n }, Action::Discrete(a)) => a < *n,
            (Space::Box { .. }, Action::Box(v)) => self.contains_values(v),
            _ => false,
        }
    }

    /// A uniformly random element, drawn from `rng` (Gymnasium's `space.sample()`): uniform on a
    /// bounded box, normal on an unbounded axis, exponential on a half-bounded one.
    pub fn sample(&self, rng: &mut EnvRng) -> OwnedAction {
        match self {
            Space::Discrete { n } => OwnedAction::Discrete(rng.random_range(0..*n)),
            Space::Box { low, high, .. } => OwnedAction::Box(
                low.iter()
                    .zip(high)
                    .map(|(&lo, &hi)| sample_interval(rng, lo, hi))
                    .collect(),
            ),
        }
    }

    /// A list of problems with the space itself, empty when it is well formed.
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        match self {
            Space::Discrete { n } => {
                if *n == 0 {
                    out.push("Discrete(n) precisa de n >= 1: com n = 0 não há ação possível.".into())
                }
            }
            Space::Box { low, high, shape } => {
                let size: usize = shape.iter().product();
                if shape.is_empty() || size == 0 {
                    out.push(format!("Box com forma {shape:?} não tem elementos."));
                }
                if low.len() != size || high.len() != size {
                    out.push(format!(
                        "Box com forma {shape:?} precisa de {size} limites em low e em high; tem {} e {}.",
                        low.len(),
                        high.len()
                    ));
                }
                for (i, (lo, hi)) in low.iter().zip(high).enumerate() {
                    if lo.is_nan() || hi.is_nan() {
                        out.push(format!("Box: limite NaN no índice {i}."));
                    } else if lo > hi {
                        out.push(format!("Box: low[{i}] = {lo} é maior que high[{i}] = {hi}."));
                    }
                }
            }
        }
        out
    }
}

fn sample_interval(rng: &mut EnvRng, lo: f32, hi: f32) -> f32 {
    use rand_distr::{Distribution, Exp1, StandardNormal};
    match (lo.is_finite(), hi.is_finite()) {
        // In f64, so that boxes as wide as ±f32::MAX do not overflow.
        (true, true) => (lo as f64 + (hi as f64 - lo as f64) * rng.random::<f64>()) as f32,
        (false, false) => StandardNormal.sample(rng),
        (true, false) => lo + Distribution::<f32>::sample(&Exp1, rng),
        (false, true) => hi - Distribution::<f32>::sample(&Exp1, rng),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::rng::seeded;

    #[test]
    fn discrete_contains_and_samples_in_range() {
        let s = Space::Discrete { n: 3 };
        assert!(s.contains(Action::Discrete(2)));
        assert!(!s.contains(Action::Discrete(3)));
        assert!(!s.contains(Action::Box(&[0.0])));
        let mut rng = seeded(7);
        for _ in 0..100 {
            let a = s.sample(&mut rng);
            assert!(s.contains(a.as_action()));
        }
    }

    #[test]
    fn box_contains_and_seeded_sample_reproduces() {
        let s = Space::uniform_box(-1.0, 1.0, 2);
        assert!(s.contains(Action::Box(&[1.0, -1.0])));
        assert!(!s.contains(Action::Box(&[1.01, 0.0])));
        assert!(!s.contains(Action::Box(&[0.0])));
        let a: Vec<_> = (0..5).map(|_| s.sample(&mut seeded(3))).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        let mut rng = seeded(3);
        let b = s.sample(&mut rng);
        assert!(s.contains(b.as_action()));
    }

    #[test]
    fn malformed_boxes_are_reported() {
        assert!(!Space::Discrete { n: 0 }.problems().is_empty());
        let bad = Space::Box {
            low: vec![1.0],
            high: vec![0.0],
            shape: vec![1],
        };
        assert!(!bad.problems().is_empty());
        assert!(Space::uniform_box(-1.0, 1.0, 2).problems().is_empty());
    }
}
