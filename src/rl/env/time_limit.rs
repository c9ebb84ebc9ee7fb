//! Gymnasium's `TimeLimit` wrapper: truncation after a number of steps belongs here, not to the env.

use serde_json::Value;

use super::{Env, EnvError, Info, Transition};
use crate::rl::space::{Action, Space};

/// Sets `truncated = true` on the step that reaches `max_episode_steps`. As in Gymnasium, this
/// happens even when that same step terminated; learners bootstrap only on `truncated && !terminated`.
pub struct TimeLimit<E> {
    inner: E,
    max_episode_steps: u32,
    elapsed: u32,
}

impl<E: Env> TimeLimit<E> {
    pub fn new(inner: E, max_episode_steps: u32) -> Self {
        Self {
            inner,
            max_episode_steps,
            elapsed: 0,
        }
    }

    pub fn max_episode_steps(&self) -> u32 {
        self.max_episode_steps
    }

    /// Steps taken in the current episode.
    pub fn elapsed_steps(&self) -> u32 {
        self.elapsed
    }

    pub fn inner(&self) -> &E {
        &self.inner
    }
}

impl<E: Env> Env for TimeLimit<E> {
    fn id(&self) -> &str {
        self.inner.id()
    }
    fn observation_space(&self) -> &Space {
        self.inner.observation_space()
    }
    fn action_space(&self) -> &Space {
        self.inner.action_space()
    }

    fn reset_into(&mut self, seed: Option<u64>, options: Option<&Value>, obs: &mut [f32]) -> Result<Info, EnvError> {
        self.elapsed = 0;
        self.inner.reset_into(seed, options, obs)
    }

    fn step_into(&mut self, action: Action<'_>, obs: &mut [f32]) -> Result<Transition, EnvError> {
        let mut t = self.inner.step_into(action, obs)?;
        self.elapsed += 1;
        if self.elapsed >= self.max_episode_steps {
            t.truncated = true;
        }
        Ok(t)
    }

    fn render_state(&self) -> Value {
        self.inner.render_state()
    }

    fn max_episode_steps(&self) -> Option<u32> {
        Some(self.max_episode_steps)
    }
    fn layout(&self) -> super::EnvLayout {
        self.inner.layout()
    }

    fn end_reason(&self) -> Option<String> {
        self.inner.end_reason().or_else(|| {
            (self.elapsed >= self.max_episode_steps).then(|| {
                format!(
                    "o tempo acabou, no limite de {} passos (truncated, o TimeLimit do registro)",
                    self.max_episode_steps
                )
            })
        })
    }
    fn prints(&self) -> Vec<String> {
        self.inner.prints()
    }
    fn observation_source(&self, call: &str) -> Option<crate::rl::script::Location> {
        self.inner.observation_source(call)
    }
}
