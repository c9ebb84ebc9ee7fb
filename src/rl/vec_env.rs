//! `n_envs` copies of an env stepped in lock-step with auto-reset: SB3's `DummyVecEnv` contract.
//!
//! When an episode ends, the env is reset at once and the observation returned for it is the
//! first of the new episode; the last observation of the finished episode is kept in
//! [`VecEnv::terminal_obs`] so that a truncated episode can be bootstrapped with V(terminal obs).
//! Copy `i` is reset with `seed + i` on the first reset, and continues its own RNG stream after.
//!
//! The copies are stepped on the caller's thread: our envs take well under a microsecond per
//! step, less than handing work to another thread costs, and a training job owns one core.

use super::env::{make, Env, EnvError, Info, MakeOptions};
use super::space::{Action, Space};

/// A finished episode, as SB3's `Monitor` reports it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeRecord {
    /// Which copy ran it.
    pub env_index: usize,
    /// Sum of rewards (SB3's `r`).
    #[serde(rename = "return")]
    pub ep_return: f64,
    /// Steps (SB3's `l`).
    pub length: u32,
    /// `info.is_success` of the last step, where the env reports it.
    pub is_success: Option<bool>,
    /// Whether it ended by time limit rather than termination.
    pub truncated: bool,
}

pub struct VecEnv {
    envs: Vec<Box<dyn Env>>,
    obs_dim: usize,
    /// Current observations, `[n_envs, obs_dim]`.
    pub obs: Vec<f32>,
    /// Rewards of the last step.
    pub rewards: Vec<f32>,
    /// `terminated || truncated` of the last step.
    pub dones: Vec<bool>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
    /// The observation on which env `i`'s episode ended, valid where `dones[i]`.
    pub terminal_obs: Vec<f32>,
    /// `info` of the last step of each env (before any auto-reset).
    pub infos: Vec<Info>,
    ep_return: Vec<f64>,
    ep_len: Vec<u32>,
}

impl VecEnv {
    /// `n_envs` copies of the registered env `id`.
    pub fn make(id: &str, options: &MakeOptions, n_envs: usize) -> Result<VecEnv, EnvError> {
        let envs = (0..n_envs).map(|_| make(id, options)).collect::<Result<Vec<_>, _>>()?;
        Ok(Self::new(envs))
    }

    pub fn new(envs: Vec<Box<dyn Env>>) -> VecEnv {
        assert!(!envs.is_empty(), "a VecEnv needs at least one env");
        let obs_dim = envs[0].observation_space().flat_dim();
        let n = envs.len();
        VecEnv {
            envs,
            obs_dim,
            obs: vec![0.0; n * obs_dim],
            rewards: vec![0.0; n],
            dones: vec![false; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            terminal_obs: vec![0.0; n * obs_dim],
            infos: vec![Info::default(); n],
            ep_return: vec![0.0; n],
            ep_len: vec![0; n],
        }
    }

    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }

    pub fn observation_space(&self) -> &Space {
        self.envs[0].observation_space()
    }

    pub fn action_space(&self) -> &Space {
        self.envs[0].action_space()
    }

    pub fn env(&self, i: usize) -> &dyn Env {
        self.envs[i].as_ref()
    }

    /// Resets every copy; with `Some(seed)`, copy `i` gets `seed + i`.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        let d = self.obs_dim;
        for (i, env) in self.envs.iter_mut().enumerate() {
            env.reset_into(
                seed.map(|s| s.wrapping_add(i as u64)),
                None,
                &mut self.obs[i * d..(i + 1) * d],
            )?;
            self.ep_return[i] = 0.0;
            self.ep_len[i] = 0;
        }
        Ok(())
    }

    /// Steps every copy with its action (`actions` is `[n_envs, action_dim]`; a `Discrete` action
    /// is its index as `f32`), auto-resetting finished episodes. Finished episodes are pushed to
    /// `finished`.
    pub fn step(&mut self, actions: &[f32], finished: &mut Vec<EpisodeRecord>) -> Result<(), EnvError> {
        let d = self.obs_dim;
        let discrete = matches!(self.action_space(), Space::Discrete { .. });
        let ad = if discrete { 1 } else { self.action_space().flat_dim() };
        for (i, env) in self.envs.iter_mut().enumerate() {
            let a = &actions[i * ad..(i + 1) * ad];
            let action = if discrete {
                Action::Discrete(a[0] as usize)
            } else {
                Action::Box(a)
            };
            let obs = &mut self.obs[i * d..(i + 1) * d];
            let t = env.step_into(action, obs)?;
            self.ep_return[i] += t.reward;
            self.ep_len[i] += 1;
            self.rewards[i] = t.reward as f32;
            self.terminated[i] = t.terminated;
            self.truncated[i] = t.truncated;
            self.dones[i] = t.terminated || t.truncated;
            if self.dones[i] {
                finished.push(EpisodeRecord {
                    env_index: i,
                    ep_return: self.ep_return[i],
                    length: self.ep_len[i],
                    is_success: t.info.is_success,
                    truncated: t.truncated && !t.terminated,
                });
                self.ep_return[i] = 0.0;
                self.ep_len[i] = 0;
                self.terminal_obs[i * d..(i + 1) * d].copy_from_slice(obs);
                env.reset_into(None, None, obs)?;
            }
            self.infos[i] = t.info;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_resets_and_keeps_the_terminal_observation() {
        let mut v = VecEnv::make("CartPole-v1", &MakeOptions::default(), 2).unwrap();
        v.reset(Some(3)).unwrap();
        let mut single = make("CartPole-v1", &MakeOptions::default()).unwrap();
        let (first, _) = single.reset(Some(4), None).unwrap();
        assert_eq!(&v.obs[4..8], first.as_slice(), "copy 1 is seeded with seed + 1");
        let mut finished = Vec::new();
        // Always pushing right topples the pole within a few dozen steps.
        let mut steps = 0;
        while finished.is_empty() {
            v.step(&[1.0, 1.0], &mut finished).unwrap();
            steps += 1;
            assert!(steps < 200);
        }
        let ep = &finished[0];
        assert!(v.dones[ep.env_index] && v.terminated[ep.env_index]);
        assert_eq!(ep.length as usize, steps);
        assert_eq!(ep.ep_return, steps as f64);
        let i = ep.env_index;
        let term = &v.terminal_obs[i * 4..i * 4 + 4];
        assert!(
            term[2].abs() > 0.2 || term[0].abs() > 2.4,
            "terminal obs is past a threshold: {term:?}"
        );
        assert!(v.obs[i * 4 + 2].abs() <= 0.05, "current obs is a fresh start");
    }
}
