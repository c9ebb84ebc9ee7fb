//! SB3's `RolloutBuffer`: `n_steps × n_envs` transitions, GAE(λ) advantages and returns, and
//! shuffled minibatches.

use rand::seq::SliceRandom;

use super::policy::Minibatch;
use crate::rl::rng::EnvRng;

/// Transitions of one rollout, stored step-major: index `step * n_envs + env`.
pub struct RolloutBuffer {
    pub n_steps: usize,
    pub n_envs: usize,
    pub obs_dim: usize,
    pub act_dim: usize,
    pub obs: Vec<f32>,
    pub actions: Vec<f32>,
    pub rewards: Vec<f32>,
    /// 1.0 where the observation is the first of an episode (SB3's `episode_starts`).
    pub episode_starts: Vec<f32>,
    pub values: Vec<f32>,
    pub log_probs: Vec<f32>,
    pub advantages: Vec<f32>,
    pub returns: Vec<f32>,
    pos: usize,
    indices: Vec<usize>,
    mb: MinibatchData,
}

/// A gathered minibatch, owned so that it is contiguous.
#[derive(Default)]
struct MinibatchData {
    obs: Vec<f32>,
    actions: Vec<f32>,
    old_log_prob: Vec<f32>,
    old_values: Vec<f32>,
    advantages: Vec<f32>,
    returns: Vec<f32>,
}

impl RolloutBuffer {
    /// Bytes the buffer of `n_steps × n_envs` transitions takes: per transition, the observation
    /// and the action, six more floats (reward, episode start, value, log-prob, advantage,
    /// return) and a shuffled index.
    pub fn bytes(n_steps: usize, n_envs: usize, obs_dim: usize, act_dim: usize) -> u64 {
        let per = (obs_dim + act_dim + 6) * std::mem::size_of::<f32>() + std::mem::size_of::<usize>();
        (n_steps as u64) * (n_envs as u64) * per as u64
    }

    pub fn new(n_steps: usize, n_envs: usize, obs_dim: usize, act_dim: usize) -> Self {
        let n = n_steps * n_envs;
        Self {
            n_steps,
            n_envs,
            obs_dim,
            act_dim,
            obs: vec![0.0; n * obs_dim],
            actions: vec![0.0; n * act_dim],
            rewards: vec![0.0; n],
            episode_starts: vec![0.0; n],
            values: vec![0.0; n],
            log_probs: vec![0.0; n],
            advantages: vec![0.0; n],
            returns: vec![0.0; n],
            pos: 0,
            indices: (0..n).collect(),
            mb: MinibatchData::default(),
        }
    }

    pub fn len(&self) -> usize {
        self.n_steps * self.n_envs
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn is_full(&self) -> bool {
        self.pos == self.n_steps
    }

    pub fn reset(&mut self) {
        self.pos = 0;
    }

    /// Stores one step of all envs. `rewards` already include the bootstrap of truncated episodes.
    pub fn add(
        &mut self,
        obs: &[f32],
        actions: &[f32],
        rewards: &[f32],
        episode_starts: &[bool],
        values: &[f32],
        log_probs: &[f32],
    ) {
        assert!(self.pos < self.n_steps, "rollout buffer is full");
        let (e, p) = (self.n_envs, self.pos);
        self.obs[p * e * self.obs_dim..(p + 1) * e * self.obs_dim].copy_from_slice(obs);
        self.actions[p * e * self.act_dim..(p + 1) * e * self.act_dim].copy_from_slice(actions);
        self.rewards[p * e..(p + 1) * e].copy_from_slice(rewards);
        for (d, s) in self.episode_starts[p * e..(p + 1) * e].iter_mut().zip(episode_starts) {
            *d = if *s { 1.0 } else { 0.0 };
        }
        self.values[p * e..(p + 1) * e].copy_from_slice(values);
        self.log_probs[p * e..(p + 1) * e].copy_from_slice(log_probs);
        self.pos += 1;
    }

    /// GAE(λ) as SB3's `compute_returns_and_advantage`, backwards over the rollout:
    ///
    /// `δ_t = r_t + γ·V(s_{t+1})·(1 − done_{t+1}) − V(s_t)`,
    /// `A_t = δ_t + γ·λ·(1 − done_{t+1})·A_{t+1}`, `R_t = A_t + V(s_t)`,
    ///
    /// where `done_{t+1}` is the next step's `episode_start` (or `last_dones` after the last step)
    /// and `last_values` are V of the observations after the last step.
    pub fn compute_returns_and_advantage(
        &mut self,
        last_values: &[f32],
        last_dones: &[bool],
        gamma: f32,
        gae_lambda: f32,
    ) {
        let e = self.n_envs;
        for env in 0..e {
            let mut last_gae_lam = 0.0f32;
            for step in (0..self.n_steps).rev() {
                let (next_non_terminal, next_values) = if step == self.n_steps - 1 {
                    (if last_dones[env] { 0.0 } else { 1.0 }, last_values[env])
                } else {
                    let next = (step + 1) * e + env;
                    (1.0 - self.episode_starts[next], self.values[next])
                };
                let i = step * e + env;
                let delta = self.rewards[i] + gamma * next_values * next_non_terminal - self.values[i];
                last_gae_lam = delta + gamma * gae_lambda * next_non_terminal * last_gae_lam;
                self.advantages[i] = last_gae_lam;
            }
        }
        for ((r, a), v) in self.returns.iter_mut().zip(&self.advantages).zip(&self.values) {
            *r = a + v;
        }
    }

    /// A fresh random order of the transitions for one epoch (SB3's `np.random.permutation`).
    pub fn shuffle(&mut self, rng: &mut EnvRng) {
        self.indices.shuffle(rng);
    }

    /// Minibatch `k` of the current order: `batch_size` transitions (the last one may be shorter).
    pub fn minibatch(&mut self, k: usize, batch_size: usize) -> Minibatch<'_> {
        let start = k * batch_size;
        let end = (start + batch_size).min(self.len());
        let (od, ad) = (self.obs_dim, self.act_dim);
        let mb = &mut self.mb;
        mb.obs.clear();
        mb.actions.clear();
        mb.old_log_prob.clear();
        mb.old_values.clear();
        mb.advantages.clear();
        mb.returns.clear();
        for &i in &self.indices[start..end] {
            mb.obs.extend_from_slice(&self.obs[i * od..(i + 1) * od]);
            mb.actions.extend_from_slice(&self.actions[i * ad..(i + 1) * ad]);
            mb.old_log_prob.push(self.log_probs[i]);
            mb.old_values.push(self.values[i]);
            mb.advantages.push(self.advantages[i]);
            mb.returns.push(self.returns[i]);
        }
        Minibatch {
            obs: &mb.obs,
            actions: &mb.actions,
            old_log_prob: &mb.old_log_prob,
            old_values: &mb.old_values,
            advantages: &mb.advantages,
            returns: &mb.returns,
        }
    }

    /// Number of minibatches per epoch.
    pub fn n_minibatches(&self, batch_size: usize) -> usize {
        self.len().div_ceil(batch_size)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One env, 5 steps, γ = 0.9, λ = 0.8. The episode that starts at step 0 ends by termination
    /// after step 1 (so step 2 is an episode start); the next is truncated after step 3 (its
    /// reward there already carries γ·V(terminal obs) = 0.9·2.0 added by the rollout); step 4
    /// starts a new episode, which is still running after the rollout (bootstrapped on last V).
    #[test]
    fn gae_on_a_hand_checked_example() {
        let mut buf = RolloutBuffer::new(5, 1, 1, 1);
        let rewards = [1.0, 2.0, 0.5, 1.0 + 0.9 * 2.0, -1.0];
        let starts = [true, false, true, false, true];
        let values = [0.5, 1.0, 0.2, 0.4, 0.3];
        for t in 0..5 {
            buf.add(&[t as f32], &[0.0], &[rewards[t]], &[starts[t]], &[values[t]], &[0.0]);
        }
        buf.compute_returns_and_advantage(&[0.6], &[false], 0.9, 0.8);
        // Worked by hand, backwards:
        // t=4: δ = −1 + 0.9·0.6 − 0.3 = −0.76;                A4 = −0.76
        // t=3: next is a start: δ = 2.8 − 0.4 = 2.4;          A3 = 2.4
        // t=2: δ = 0.5 + 0.9·0.4 − 0.2 = 0.66;                A2 = 0.66 + 0.72·2.4 = 2.388
        // t=1: next is a start: δ = 2 − 1 = 1;                A1 = 1
        // t=0: δ = 1 + 0.9·1 − 0.5 = 1.4;                     A0 = 1.4 + 0.72·1 = 2.12
        let expected_adv = [2.12, 1.0, 2.388, 2.4, -0.76];
        for (a, e) in buf.advantages.iter().zip(expected_adv) {
            assert!((a - e).abs() < 1e-5, "{:?}", buf.advantages);
        }
        for t in 0..5 {
            assert!((buf.returns[t] - (expected_adv[t] + values[t])).abs() < 1e-5);
        }
    }

    #[test]
    fn gae_with_lambda_one_and_no_dones_is_discounted_return_minus_value() {
        let mut buf = RolloutBuffer::new(3, 1, 1, 1);
        for t in 0..3 {
            buf.add(&[0.0], &[0.0], &[1.0], &[t == 0], &[0.0], &[0.0]);
        }
        buf.compute_returns_and_advantage(&[10.0], &[true], 0.5, 1.0);
        // Last step's episode ended: no bootstrap. Returns 1 + .5 + .25, 1 + .5, 1.
        assert_eq!(buf.returns, vec![1.75, 1.5, 1.0]);
    }

    #[test]
    fn minibatches_cover_every_transition_once_per_epoch() {
        let mut buf = RolloutBuffer::new(5, 2, 1, 1);
        for t in 0..5 {
            buf.add(
                &[t as f32, t as f32 + 0.5],
                &[0.0, 0.0],
                &[0.0, 0.0],
                &[false, false],
                &[0.0, 0.0],
                &[0.0, 0.0],
            );
        }
        buf.shuffle(&mut crate::rl::rng::seeded(1));
        assert_eq!(buf.n_minibatches(4), 3);
        let mut seen: Vec<f32> = (0..3).flat_map(|k| buf.minibatch(k, 4).obs.to_vec()).collect();
        seen.sort_by(f32::total_cmp);
        assert_eq!(seen, vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5]);
    }
}
