//! Hand-written controllers that stand in for a trained policy wherever one is evaluated, so a
//! student can compare PPO with what a few lines of control theory achieve on the same seeds.

use super::env::{proportional_action, wrap_angle, Env, Pose};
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

/// What the LIDAR baselines read from an `ObstacleAvoid` env's `render_state`: the pose, the goal
/// and the scan as `(angle in the robot frame, range)` pairs.
struct Scan {
    pose: Pose,
    goal: [f64; 2],
    rays: Vec<(f64, f64)>,
}

impl Scan {
    fn read(env: &dyn Env) -> Scan {
        let s = env.render_state();
        let f = |v: &serde_json::Value| v.as_f64().unwrap_or(0.0);
        let lidar = &s["lidar"];
        let (a0, inc) = (f(&lidar["angle_min"]), f(&lidar["angle_increment"]));
        let rays = lidar["ranges"]
            .as_array()
            .map(|r| r.iter().enumerate().map(|(i, v)| (a0 + i as f64 * inc, f(v))).collect())
            .unwrap_or_default();
        Scan {
            pose: Pose {
                x: f(&s["x"]),
                y: f(&s["y"]),
                theta: f(&s["theta"]),
            },
            goal: [f(&s["goal"][0]), f(&s["goal"][1])],
            rays,
        }
    }

    /// The nearest return within `half_fov` of straight ahead, as `(angle, range)`.
    fn nearest_in_front(&self, half_fov: f64) -> Option<(f64, f64)> {
        self.rays
            .iter()
            .copied()
            .filter(|(a, _)| a.abs() <= half_fov + 1e-9)
            .min_by(|x, y| x.1.total_cmp(&y.1))
    }
}

/// Module 2.2's reactive controller for `ObstacleAvoid`: head for the goal with
/// [`proportional_action`]; when the nearest LIDAR return within ±60° of the heading is closer
/// than 1 m, turn away from it at full rate and slow down in proportion to how close it is.
pub struct ReactiveAgent;

/// Within this range (m) in front, [`ReactiveAgent`] avoids instead of seeking the goal.
pub const REACTIVE_SAFE: f64 = 1.0;

impl Agent for ReactiveAgent {
    fn act(&mut self, env: &dyn Env, _obs: &[f32], action: &mut [f32]) {
        let scan = Scan::read(env);
        match scan.nearest_in_front(std::f64::consts::FRAC_PI_3) {
            Some((a, r)) if r < REACTIVE_SAFE => {
                let slow = ((r - 0.3) / (REACTIVE_SAFE - 0.3)).clamp(0.0, 1.0);
                action[0] = (0.5 * slow) as f32;
                action[1] = if a >= 0.0 { -1.0 } else { 1.0 };
            }
            _ => action.copy_from_slice(&proportional_action(scan.pose, scan.goal, false)),
        }
    }
}

/// A potential-field controller for `ObstacleAvoid`: a unit attraction toward the goal plus, from
/// each LIDAR return nearer than 1.5 m, a repulsion `0.5·(1/c - 1/1.5)/c²` (c: the return's range
/// minus the robot's radius) pointing away from it, plus as much again turned 90° toward a
/// remembered side, so the robot slides around an obstacle instead of stopping where attraction
/// and repulsion cancel (the local minimum). The side is chosen when an obstacle first comes
/// within range (the side of the goal) and kept until the scan is clear again. The robot steers
/// toward the total force and slows when it points away or an obstacle is close ahead. When the
/// force points behind it turns in place, in one direction kept until the force is ahead again:
/// re-deciding every step, a force pointing nearly straight back flips side as a return slips
/// between two rays, and the robot twitched left-right on the spot until the time limit.
#[derive(Default)]
pub struct PotentialAgent {
    side: Option<f64>,
    goal: Option<[f64; 2]>,
    turn: Option<f32>,
}

const POT_RANGE: f64 = 1.5;
const POT_GAIN: f64 = 0.5;

impl Agent for PotentialAgent {
    fn act(&mut self, env: &dyn Env, _obs: &[f32], action: &mut [f32]) {
        let scan = Scan::read(env);
        if self.goal != Some(scan.goal) {
            self.goal = Some(scan.goal);
            self.side = None;
            self.turn = None;
        }
        let e = scan.pose.bearing_error(scan.goal);
        let d = scan.pose.distance_to(scan.goal);
        let (mut fx, mut fy) = (e.cos(), e.sin());
        let nearest = scan.rays.iter().copied().min_by(|x, y| x.1.total_cmp(&y.1));
        match nearest {
            Some((a, r)) if r < POT_RANGE && r < d && self.side.is_none() => {
                self.side = Some(if wrap_angle(e - a) > 0.0 { -1.0 } else { 1.0 });
            }
            Some((_, r)) if r > POT_RANGE + 0.3 => self.side = None,
            _ => {}
        }
        let side = self.side.unwrap_or(0.0);
        for &(a, r) in &scan.rays {
            if r >= POT_RANGE || r >= d {
                continue;
            }
            let c = (r - 0.2).max(0.05);
            let m = POT_GAIN * (1.0 / c - 1.0 / POT_RANGE) / (c * c);
            let (ux, uy) = (-a.cos(), -a.sin());
            fx += m * (ux - side * uy);
            fy += m * (uy + side * ux);
        }
        let phi = fy.atan2(fx);
        let front = scan.nearest_in_front(std::f64::consts::FRAC_PI_4).map_or(5.0, |x| x.1);
        let slow = ((front - 0.3) / 0.7).clamp(0.2, 1.0);
        action[0] = (phi.cos().max(0.0) * slow * (2.0 * d).min(1.0)) as f32;
        action[1] = if phi.cos() < 0.0 {
            *self.turn.get_or_insert(if phi >= 0.0 { 1.0 } else { -1.0 })
        } else {
            self.turn = None;
            (2.0 * phi).clamp(-1.0, 1.0) as f32
        };
    }
}

/// The baseline names the CLI and the API accept.
pub const BASELINES: &[&str] = &[
    "random",
    "proportional",
    "proportional-reverse",
    "reactive",
    "potential",
];

/// A baseline agent by name, for `env_id`; `None` if the name is unknown or does not fit the env.
pub fn baseline(name: &str, env_id: &str, seed: u64) -> Option<Box<dyn Agent + Send>> {
    let robot = env_id.starts_with("ReachGoal") || env_id.starts_with("ObstacleAvoid");
    let lidar = env_id.starts_with("ObstacleAvoid");
    match name {
        "random" => Some(Box::new(RandomAgent::new(seed))),
        "proportional" if robot => Some(Box::new(ProportionalAgent { allow_reverse: false })),
        "proportional-reverse" if robot => Some(Box::new(ProportionalAgent { allow_reverse: true })),
        "reactive" if lidar => Some(Box::new(ReactiveAgent)),
        "potential" if lidar => Some(Box::new(PotentialAgent::default())),
        _ => None,
    }
}

/// The names in [`BASELINES`] that fit `env_id`.
pub fn baselines_for(env_id: &str) -> Vec<&'static str> {
    BASELINES
        .iter()
        .filter(|b| baseline(b, env_id, 0).is_some())
        .copied()
        .collect()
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

    #[test]
    fn lidar_controllers_avoid_obstacles_and_beat_random() {
        let opts = MakeOptions::default();
        let id = "ObstacleAvoid-v0";
        let run = |name: &str| {
            let mut a = baseline(name, id, 0).unwrap();
            evaluate_policy(a.as_mut(), id, &opts, 100, 1_000_000, 0).unwrap()
        };
        let (pot, rea, rnd) = (run("potential"), run("reactive"), run("random"));
        // The room is crowded enough that reacting to the nearest return is clearly not enough
        // (1,000 seeds: potential 91.3 % / 0 % collisions, reactive 38.1 % / 4.5 %).
        assert!(pot.success_rate.unwrap() > 0.8, "{:?}", pot.success_rate);
        assert!(pot.collision_rate.unwrap() < 0.02, "{:?}", pot.collision_rate);
        assert!(rea.success_rate.unwrap() > 0.3, "{:?}", rea.success_rate);
        assert!(pot.success_rate.unwrap() > rea.success_rate.unwrap() + 0.2);
        assert!(rnd.success_rate.unwrap() < 0.05);
        assert!(baseline("reactive", "ReachGoal-v1", 0).is_none());
        // Starts facing away from the goal where, turning by the sign of the force each step, the
        // potential controller twitched left-right in place for all 400 steps.
        for seed in [1_000_002, 1_000_030, 1_000_036] {
            let mut a = baseline("potential", id, 0).unwrap();
            let r = evaluate_policy(a.as_mut(), id, &opts, 1, seed, 0).unwrap();
            assert_eq!(r.success_rate, Some(1.0), "seed {seed}");
        }
        assert!(baseline("potential", "CartPole-v1", 0).is_none());
    }
}
