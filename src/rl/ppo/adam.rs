//! Adam over the flat parameter vector, as `torch.optim.Adam(params, lr, eps=1e-5)` — SB3's
//! optimiser for PPO (β₁ = 0.9, β₂ = 0.999, no weight decay). Equal, up to rounding, to candle's
//! `AdamW` with `weight_decay = 0` (checked in the tests).

use multiversion::multiversion;
use serde::{Deserialize, Serialize};

/// Adam's state: first and second moments and the step count.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Adam {
    pub beta1: f32,
    pub beta2: f32,
    pub eps: f32,
    pub step: u64,
    pub exp_avg: Vec<f32>,
    pub exp_avg_sq: Vec<f32>,
}

impl Adam {
    /// SB3's PPO optimiser: β = (0.9, 0.999), eps 1e-5.
    pub fn new(n_params: usize) -> Adam {
        Adam {
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-5,
            step: 0,
            exp_avg: vec![0.0; n_params],
            exp_avg_sq: vec![0.0; n_params],
        }
    }

    /// One update of `params` with gradient `grads` at learning rate `lr`:
    /// `m ← β₁m + (1 − β₁)g; v ← β₂v + (1 − β₂)g²; θ ← θ − lr/(1 − β₁ᵗ) · m / (√v/√(1 − β₂ᵗ) + eps)`.
    pub fn step(&mut self, params: &mut [f32], grads: &[f32], lr: f64) {
        self.step += 1;
        let t = self.step as i32;
        let bc1 = 1.0 - (self.beta1 as f64).powi(t);
        let bc2_sqrt = (1.0 - (self.beta2 as f64).powi(t)).sqrt() as f32;
        let step_size = (lr / bc1) as f32;
        let coefs = [self.beta1, self.beta2, self.eps, step_size, bc2_sqrt];
        adam_update(params, grads, &mut self.exp_avg, &mut self.exp_avg_sq, coefs);
    }
}

/// The element-wise update of [`Adam::step`], compiled for AVX2/AVX-512 too (each operation is the
/// same IEEE operation at any width, so the result does not depend on which runs).
#[multiversion(targets = "simd")]
fn adam_update(params: &mut [f32], grads: &[f32], exp_avg: &mut [f32], exp_avg_sq: &mut [f32], coefs: [f32; 5]) {
    let [b1, b2, eps, step_size, bc2_sqrt] = coefs;
    for (((p, g), m), v) in params.iter_mut().zip(grads).zip(exp_avg).zip(exp_avg_sq) {
        *m = b1 * *m + (1.0 - b1) * g;
        *v = b2 * *v + (1.0 - b2) * g * g;
        *p -= step_size * *m / (v.sqrt() / bc2_sqrt + eps);
    }
}

/// Scales `grads` so that their global L2 norm is at most `max_norm`, as
/// `torch.nn.utils.clip_grad_norm_`; returns the norm before clipping.
pub fn clip_grad_norm(grads: &mut [f32], max_norm: f64) -> f64 {
    let norm = sum_of_squares(grads).sqrt();
    let coef = max_norm / (norm + 1e-6);
    if coef < 1.0 {
        let coef = coef as f32;
        grads.iter_mut().for_each(|g| *g *= coef);
    }
    norm
}

/// `Σ g²` in `f64`, over 8 independent lanes so that the additions vectorise.
#[multiversion(targets = "simd")]
fn sum_of_squares(grads: &[f32]) -> f64 {
    let mut acc = [0.0f64; 8];
    let chunks = grads.chunks_exact(8);
    let tail: f64 = chunks.remainder().iter().map(|g| (*g as f64) * (*g as f64)).sum();
    for c in chunks {
        for j in 0..8 {
            acc[j] += (c[j] as f64) * (c[j] as f64);
        }
    }
    acc.iter().sum::<f64>() + tail
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::{Device, Tensor, Var};
    use candle_nn::{AdamW, Optimizer, ParamsAdamW};

    #[test]
    fn matches_candle_adamw_without_weight_decay() {
        let init = [0.5f32, -1.0, 2.0, 0.0];
        let grads_seq = [[0.1f32, -0.2, 0.3, 0.0], [1.0, 0.5, -0.25, 2.0], [-0.3, 0.3, 0.1, -1.0]];
        let var = Var::from_slice(&init, 4, &Device::Cpu).unwrap();
        let mut opt = AdamW::new(
            vec![var.clone()],
            ParamsAdamW {
                lr: 1e-2,
                beta1: 0.9,
                beta2: 0.999,
                eps: 1e-5,
                weight_decay: 0.0,
            },
        )
        .unwrap();
        let mut ours = Adam::new(4);
        let mut p = init.to_vec();
        for g in grads_seq {
            // loss = Σ g·θ has gradient g.
            let loss = (var.as_tensor() * Tensor::from_slice(&g, 4, &Device::Cpu).unwrap())
                .unwrap()
                .sum_all()
                .unwrap();
            opt.backward_step(&loss).unwrap();
            ours.step(&mut p, &g, 1e-2);
        }
        let theirs = var.as_tensor().to_vec1::<f32>().unwrap();
        for (a, b) in p.iter().zip(&theirs) {
            assert!((a - b).abs() < 1e-6, "{p:?} vs {theirs:?}");
        }
    }

    #[test]
    fn clips_the_global_norm() {
        let mut g = vec![3.0, 4.0];
        let n = clip_grad_norm(&mut g, 1.0);
        assert!((n - 5.0).abs() < 1e-9);
        assert!((g[0] - 0.6).abs() < 1e-5 && (g[1] - 0.8).abs() < 1e-5);
        let mut small = vec![0.1, 0.1];
        clip_grad_norm(&mut small, 1.0);
        assert_eq!(small, vec![0.1, 0.1]);
    }
}
