//! Floating-point operations of PPO's kernels, per env step of a preset: what `reforco bench`
//! divides by time to say how close training comes to the machine's peak (docs/performance.md).
//!
//! What is counted:
//! - a dense layer's matrix product: `2·n_in·n_out` per sample (one multiply and one add per
//!   weight) in the forward pass, as much again for the weight gradient, and as much again for
//!   the gradient of the input in every layer but the first (whose input is the observation);
//! - Adam: [`ADAM_FLOPS_PER_PARAM`] per parameter per optimiser step.
//!
//! What is not: bias adds and bias gradients (one flop per unit per sample), `tanh` (about twenty
//! flops per hidden unit in [`super::mlp::fast_tanh`]) and its derivative (three), the loss head
//! (softmax, log-probabilities, the clipped surrogate), the gradient-norm clip (two or three flops
//! per parameter per step), the value of the observations after the last step (one value-net
//! forward per env per rollout) and of truncated episodes' last observations. Only the matrix
//! products are the work a well-tuned GEMM kernel does at its peak; the rest is reported as the
//! gap to it, not as work done.
//!
//! The count assumes every epoch runs to the end (`target_kl` unset, as in both presets).

use serde::Serialize;

use super::config::PpoConfig;
use super::mlp::Mlp;
use super::policy::ActorCritic;

/// Flops of one Adam update per parameter, as [`super::adam::Adam::step`] computes it:
/// `m ← β₁m + (1 − β₁)g` (3), `v ← β₂v + (1 − β₂)g²` (4),
/// `θ ← θ − s·m / (√v / c₂ + ε)` (6, counting the square root and the two divisions as one each).
pub const ADAM_FLOPS_PER_PARAM: u64 = 13;

/// Forward flops of one sample through `mlp`: `Σ 2·n_in·n_out` over its layers.
pub fn mlp_forward(mlp: &Mlp) -> u64 {
    mlp.layers.iter().map(|l| 2 * (l.n_in * l.n_out) as u64).sum()
}

/// Backward flops of one sample through `mlp`: the weight gradient of every layer
/// (`2·n_in·n_out`) and the input gradient of every layer but the first (`2·n_in·n_out`).
pub fn mlp_backward(mlp: &Mlp) -> u64 {
    let grad_params = mlp_forward(mlp);
    let grad_input: u64 = mlp.layers.iter().skip(1).map(|l| 2 * (l.n_in * l.n_out) as u64).sum();
    grad_params + grad_input
}

/// Flops of [`ActorCritic::act`] per observation: the forward pass of both networks.
pub fn act(policy: &ActorCritic) -> u64 {
    mlp_forward(&policy.pi) + mlp_forward(&policy.vf)
}

/// Forward flops of [`ActorCritic::loss_and_grad`] per sample (both networks).
pub fn minibatch_forward(policy: &ActorCritic) -> u64 {
    act(policy)
}

/// Backward flops of [`ActorCritic::loss_and_grad`] per sample (both networks).
pub fn minibatch_backward(policy: &ActorCritic) -> u64 {
    mlp_backward(&policy.pi) + mlp_backward(&policy.vf)
}

/// Flops of one Adam step over every parameter of `policy`.
pub fn adam_step(policy: &ActorCritic) -> u64 {
    ADAM_FLOPS_PER_PARAM * policy.params().len() as u64
}

/// Flops per env step of a training run, by kernel. An env step adds one transition to the
/// rollout, which each of the `n_epochs` passes runs forward and backward once, and the rollout's
/// `n_epochs × ⌈rollout_size / batch_size⌉` Adam steps are shared by its `rollout_size` env steps.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepFlops {
    /// Both networks forward on the step's observation (the rollout's `act`).
    pub rollout_forward: f64,
    /// Both networks forward on the transition, once per epoch.
    pub minibatch_forward: f64,
    /// Both networks backward on the transition, once per epoch.
    pub minibatch_backward: f64,
    /// This step's share of the Adam steps.
    pub adam: f64,
}

impl StepFlops {
    pub fn total(&self) -> f64 {
        self.rollout_forward + self.minibatch_forward + self.minibatch_backward + self.adam
    }
}

/// The flops per env step of training `policy` with `config`.
pub fn per_env_step(policy: &ActorCritic, config: &PpoConfig) -> StepFlops {
    let epochs = config.n_epochs as f64;
    let rollout = config.rollout_size();
    let adam_steps_per_rollout = (config.n_epochs * rollout.div_ceil(config.batch_size)) as f64;
    StepFlops {
        rollout_forward: act(policy) as f64,
        minibatch_forward: epochs * minibatch_forward(policy) as f64,
        minibatch_backward: epochs * minibatch_backward(policy) as f64,
        adam: adam_step(policy) as f64 * adam_steps_per_rollout / rollout as f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::ppo::policy::ActionKind;
    use crate::rl::ppo::{preset, Preset};

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * b.abs().max(1.0)
    }

    #[test]
    fn cartpole_flops_per_env_step_match_the_hand_count() {
        // CartPole-v1: 4 observations, Discrete(2).
        //   pi 4→64→64→2: n_in·n_out = 256 + 4096 + 128 = 4480
        //   vf 4→64→64→1: n_in·n_out = 256 + 4096 +  64 = 4416
        //   forward, both nets, per sample: 2·(4480 + 4416)              = 17,792
        //   backward: weight gradients 17,792 + input gradients of the
        //     layers after the first 2·((4096 + 128) + (4096 + 64)) = 16,768 → 34,560
        //   parameters: pi 320 + 4160 + 130 = 4610, vf 320 + 4160 + 65 = 4545 → 9155
        //   one Adam step: 13·9155                                        = 119,015
        let policy = ActorCritic::zeros(4, ActionKind::Categorical { n: 2 });
        assert_eq!(act(&policy), 17_792);
        assert_eq!(minibatch_backward(&policy), 34_560);
        assert_eq!(adam_step(&policy), 119_015);

        // course: n_steps 2048, n_envs 1, batch 64, n_epochs 10.
        //   rollout 17,792; forward 10·17,792 = 177,920; backward 10·34,560 = 345,600;
        //   Adam: 10·(2048/64) = 320 steps per 2048 env steps → 119,015·320/2048 = 18,596.09375;
        //   total 17,792 + 177,920 + 345,600 + 18,596.09375 = 559,908.09375.
        let course = per_env_step(&policy, &preset(Preset::Course, "CartPole-v1"));
        assert!(close(course.rollout_forward, 17_792.0));
        assert!(close(course.minibatch_forward, 177_920.0));
        assert!(close(course.minibatch_backward, 345_600.0));
        assert!(close(course.adam, 18_596.093_75), "{course:?}");
        assert!(close(course.total(), 559_908.093_75), "{course:?}");

        // tuned: n_envs 8, n_steps 32 (rollout 256), batch 256, n_epochs 20.
        //   rollout 17,792; forward 20·17,792 = 355,840; backward 20·34,560 = 691,200;
        //   Adam: 20·(256/256) = 20 steps per 256 env steps → 119,015·20/256 = 9,298.046875;
        //   total 17,792 + 355,840 + 691,200 + 9,298.046875 = 1,074,130.046875.
        let tuned = per_env_step(&policy, &preset(Preset::Tuned, "CartPole-v1"));
        assert!(close(tuned.minibatch_forward, 355_840.0));
        assert!(close(tuned.minibatch_backward, 691_200.0));
        assert!(close(tuned.adam, 9_298.046_875), "{tuned:?}");
        assert!(close(tuned.total(), 1_074_130.046_875), "{tuned:?}");
    }

    #[test]
    fn a_short_last_minibatch_is_still_an_adam_step() {
        // 100 transitions in batches of 64: 2 Adam steps per epoch, not 1.5625.
        let policy = ActorCritic::zeros(4, ActionKind::Categorical { n: 2 });
        let config = PpoConfig {
            n_steps: 100,
            batch_size: 64,
            n_epochs: 1,
            ..Default::default()
        };
        let f = per_env_step(&policy, &config);
        assert!(close(f.adam, 119_015.0 * 2.0 / 100.0), "{f:?}");
    }
}
