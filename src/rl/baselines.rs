//! Hand-written controllers that stand in for a trained policy wherever one is evaluated, so a
//! student can compare PPO with what a few lines of control theory achieve on the same seeds.

use super::env::{proportional_action, Env, Pose};
use super::eval::{Agent, RandomAgent};

/// The course's proportional go-to-goal controller for the robot envs (forward only, or allowed
/// to drive backwards). It reads the pose and goal from the env's `render_state`, so it works on
/// any robot env whatever its observation.
pub struct ProportionalAgent {
    pub allow_reverse: bool,
}

impl Agent for ProportionalAgent {
    fn act(&mut self, env: &dyn Env, _obs: &[f32], action: &mut [f32]) {
        let s = env.render_state();
        let f = |k: &str| s[k].as_f64().unwrap_or(0.0);
        let goal = [
            s["goal"][0].as_f64().unwrap_or(0.0),
            s["goal"][1].as_f64().unwrap_or(0.0),
        ];
        let a = proportional_action(
            Pose {
                x: f("x"),
                y: f("y"),
                theta: f("theta"),
            },
            goal,
            self.allow_reverse,
        );
        action.copy_from_slice(&a);
    }
}

/// The baseline names the CLI and the API accept.
pub const BASELINES: &[&str] = &["random", "proportional", "proportional-reverse"];

/// A baseline agent by name, for `env_id`; `None` if the name is unknown or does not fit the env.
pub fn baseline(name: &str, env_id: &str, seed: u64) -> Option<Box<dyn Agent>> {
    let robot = env_id.starts_with("ReachGoal");
    match name {
        "random" => Some(Box::new(RandomAgent::new(seed))),
        "proportional" if robot => Some(Box::new(ProportionalAgent { allow_reverse: false })),
        "proportional-reverse" if robot => Some(Box::new(ProportionalAgent { allow_reverse: true })),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::env::MakeOptions;
    use crate::rl::eval::evaluate_policy;

    #[test]
    fn proportional_controller_reaches_most_goals_and_beats_random() {
        let opts = MakeOptions::default();
        let mut p = baseline("proportional", "ReachGoal-v1", 0).unwrap();
        let prop = evaluate_policy(p.as_mut(), "ReachGoal-v1", &opts, 200, 1_000_000, 0).unwrap();
        let mut r = baseline("random", "ReachGoal-v1", 0).unwrap();
        let rand = evaluate_policy(r.as_mut(), "ReachGoal-v1", &opts, 200, 1_000_000, 0).unwrap();
        assert!(prop.success_rate.unwrap() > 0.85, "{:?}", prop.success_rate);
        assert!(rand.success_rate.unwrap() < 0.05);
        assert!(baseline("proportional", "CartPole-v1", 0).is_none());
    }
}
