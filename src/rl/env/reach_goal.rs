//! `ReachGoal-v0` (the course's `RoboAlcancaObjetivo`, módulo 2.3, Parte 3.2) and `ReachGoal-v1`
//! (the same robot with an observation and a reward that PPO can learn from).
//!
//! A differential-drive (unicycle) robot on a 20 m × 20 m arena must drive to a goal point. The
//! Python reference of both envs, with the SB3 runs quoted below, is
//! `bench/reach_goal_reference.py`; this file follows it line by line.
//!
//! # Shared by v0 and v1
//!
//! - **Action space** `Box(-1, 1, (2,))` of `f32`: `a0` the linear speed (`v = 0.5·a0` m/s, so
//!   negative drives backwards), `a1` the angular speed (`ω = 1.0·a1` rad/s). A finite action
//!   outside [-1, 1] is **clipped** to [-1, 1], as SB3 clips the policy's actions before calling
//!   `step` (so an agent trained here sees the env an SB3 agent would see). An action of the wrong
//!   length, a non-finite value or a `Discrete` action is an [`EnvError::InvalidAction`].
//! - **Dynamics** one explicit-Euler step of `dt = 0.1` s ([`Pose::step`]): `x += v·cos θ·dt`,
//!   `y += v·sin θ·dt` with the heading *before* the turn, then `θ += ω·dt`, wrapped to [-π, π]
//!   with `atan2(sin θ, cos θ)`. The internal state is `f64`; observations are `f32`.
//! - **Start** `x, y` uniform in [-2, 2), `θ` uniform in [-π, π), goal `gx, gy` uniform in [3, 7),
//!   drawn in that order from the env's own RNG, re-seeded by `reset(Some(seed))`. The reset
//!   options `{"start": [x, y, theta], "goal": [gx, gy]}` set the pose and/or the goal exactly
//!   (`theta` is wrapped to [-π, π]); the random draws are still made, so the stream stays aligned.
//! - **Termination** on success, when the distance to the goal is `< 0.3` m, and when the robot
//!   leaves the arena, `|x| > 10` or `|y| > 10`.
//! - **Truncation** at 200 steps, by the [`super::TimeLimit`] the registry adds (the course counted
//!   steps inside the env; Gymnasium puts that in the wrapper). Not every episode can succeed: the
//!   robot drives at most 10 m in 200 steps and 3 % of the evaluation starts are farther than that.
//! - **Info** `distance` (metres, after the step) and `is_success` (true only on the step that
//!   reaches the goal; false on reset and on every other step).
//! - **Render state** `{"x", "y", "theta", "goal": [gx, gy], "goal_radius": 0.3, "arena": 10}`
//!   (`arena` is the half-width of the square, in metres).
//!
//! # `ReachGoal-v0`: the course's env
//!
//! - **Observation** `[x, y, θ, gx, gy]`, in the course's `Box([-10, -10, -π, -10, -10],
//!   [10, 10, π, 10, 10])`. Faithful to the course, so the terminal observation of an episode that
//!   leaves the arena lies outside that box (|x| up to 10.05).
//! - **Reward** per step `-distance - 0.1`; `+100` on the success step; `-50` on the step that
//!   leaves the arena (added in the course's order: `-d`, `+100`, `-50`, `-0.1`).
//! - **Kwarg** `unseeded_rng: true` reproduces the course's bug: its `reset` drew from the global
//!   `np.random`, which `super().reset(seed=seed)` does not seed, so the same seed did not give the
//!   same episode. With the kwarg, the env draws from an entropy-seeded RNG that `reset(Some(seed))`
//!   leaves alone, and the env checker shows the bug. Default `false`.
//!
//! Measured with SB3 2.9 PPO on 1,000 evaluation episodes (reset seeds 1_000_000..1_000_999,
//! deterministic policy): with the course's settings (lr 3e-4, n_steps 2048, batch 64, 10 epochs,
//! γ 0.99, λ 0.95, clip 0.2, 1 env) **0 % success** at 25k, 50k and 100k steps, mean return
//! -1,322 ± 352 at 100k; the random policy gets 0 % and -1,466 ± 332. The v1 `tuned` preset
//! (below) learns a little and unstably: 14.7 % at 200k, 45.7 % at 300k, 1.1 % at 400k, 43.9 % at
//! 500k steps (seed 0). Yet the task is easy: [`proportional_action`] reaches 93.9 % (-535 ± 276)
//! on the same episodes.
//!
//! Why PPO does not learn it: the reward is dominated by `-distance` (≈ -7 per step, returns in
//! the thousands, so the value function's targets are huge and noisy) and the +100 is never found
//! by random exploration; the observation is in world coordinates, so the policy must learn
//! `atan2` and the angle difference itself, from an angle that jumps at ±π; and per-step
//! `-distance` makes ending an episode early by leaving the arena (-50) cheaper than staying away.
//!
//! # `ReachGoal-v1`: what changed from v0 and why
//!
//! Same robot, action space, arena, start and goal distributions, 200-step limit and 0.3 m success
//! radius; only the observation and the reward change.
//!
//! - **Observation** `[min(d / 10, 1), cos e, sin e]` in `Box([0, -1, -1], [1, 1, 1])`, with `d`
//!   the distance to the goal and `e = wrap(atan2(gy - y, gx - x) - θ)` the bearing error, the
//!   angle from the robot's heading to the goal (positive: goal to the left). Egocentric: the
//!   policy needs no trigonometry, `cos e`/`sin e` have no jump at ±π, and every component is
//!   bounded, so the box truly contains every observation, the terminal one included.
//! - **Reward** `1.0·(d_prev - d) - 0.01` per step, `+10` on the success step, `-10` instead on the
//!   step that leaves the arena. Progress pays for every centimetre gained at once (a dense,
//!   correctly signed signal of order 0.05 per step, returns of order 15); it telescopes to
//!   `d_start - d_end`, so it cannot be farmed by circling, and leaving the arena is now a loss,
//!   not an escape. The time penalty and the discount favour short paths.
//!
//! Measured on the same 1,000 evaluation episodes (`bench/reach_goal_reference.py`):
//!
//! | policy on v1                                           | 10k    | 25k    | 50k    | 200k   |
//! |--------------------------------------------------------|--------|--------|--------|--------|
//! | random: 0 %, return -2.01 ± 0.28                       |        |        |        |        |
//! | [`proportional_action`] forward: 93.9 %, 14.80 ± 2.24  |        |        |        |        |
//! | [`proportional_action`] reverse: 96.4 %, 15.14 ± 1.86  |        |        |        |        |
//! | PPO course settings, seed 0                            | —      | 94.3 % | 95.2 % | 95.3 % |
//! | PPO course settings, seed 1 (stopped at 100k: 95.1 %)  | 1.8 %  | 92.8 % | 95.0 % | —      |
//! | PPO course settings, seed 2 (stopped at 100k: 95.3 %)  | 0.3 %  | 94.6 % | 95.3 % | —      |
//! | PPO `tuned`, seed 0                                    | 80.3 % | 93.5 % | 95.1 % | 95.1 % |
//! | PPO `tuned`, seed 1                                    | 94.8 % | 95.1 % | 95.1 % | 95.1 % |
//! | PPO `tuned`, seed 2                                    | 95.0 % | 95.3 % | 95.3 % | 95.3 % |
//!
//! `tuned` is the course's PPO with 8 envs × 64 steps (rollouts of 512), batch 128 and lr 1e-3.
//! PPO's final mean return is 15.0 ± 2.0, between the two controllers. About 3 % of the
//! evaluation goals are more than 10.3 m away, out of reach in 200 steps, so no policy can pass
//! 97 %. On this crate's RNG stream (seeds 0..400), the Rust controller scores 93.0 % forward and
//! 96.25 % with reverse (the unit test checks both against the Python numbers).

use rand::Rng;
use serde_json::{json, Map, Value};

use super::layout::{components, item, pt, ActionLayout, Applied, EnvLayout, Group, Limit, Reading, View};
use super::{invalid_action, Env, EnvError, Info, Transition};
use crate::rl::rng::{from_entropy, seeded, EnvRng};
use crate::rl::space::{Action, Space};

/// Seconds per step.
pub const DT: f64 = 0.1;
/// Linear speed for `a0 = 1`, in m/s.
pub const MAX_LINEAR: f64 = 0.5;
/// Angular speed for `a1 = 1`, in rad/s.
pub const MAX_ANGULAR: f64 = 1.0;
/// The robot leaves the arena when `|x|` or `|y|` exceeds this, in metres.
pub const ARENA: f64 = 10.0;
/// Success when the distance to the goal is below this, in metres.
pub const GOAL_RADIUS: f64 = 0.3;
/// The episode length the registry's `TimeLimit` enforces.
pub const MAX_EPISODE_STEPS: u32 = 200;

const START_LOW: f64 = -2.0;
const START_HIGH: f64 = 2.0;
const GOAL_LOW: f64 = 3.0;
const GOAL_HIGH: f64 = 7.0;

const V1_D_SCALE: f64 = 10.0;
const V1_PROGRESS_GAIN: f64 = 1.0;
const V1_SUCCESS_BONUS: f64 = 10.0;
const V1_TIME_PENALTY: f64 = 0.01;
const V1_OUT_PENALTY: f64 = 10.0;

/// Gain of [`proportional_action`]'s speed on distance: full speed beyond 0.5 m.
pub const P_K_DIST: f64 = 2.0;
/// Gain of [`proportional_action`]'s turn rate on heading error: full turn beyond 0.5 rad.
pub const P_K_HEAD: f64 = 2.0;

/// Wraps an angle to [-π, π] as the course does, with `atan2(sin a, cos a)`.
pub fn wrap_angle(a: f64) -> f64 {
    a.sin().atan2(a.cos())
}

/// The robot's pose: position in metres, heading in radians (0 along +x, counter-clockwise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

impl Pose {
    /// One step of the course's unicycle kinematics for an action `[a0, a1]` in [-1, 1]:
    /// `v = 0.5·a0`, `ω = 1.0·a1`, position moved along the current heading, then heading turned
    /// and wrapped.
    pub fn step(self, a0: f64, a1: f64) -> Pose {
        let v = a0 * MAX_LINEAR;
        let w = a1 * MAX_ANGULAR;
        Pose {
            x: self.x + v * self.theta.cos() * DT,
            y: self.y + v * self.theta.sin() * DT,
            theta: wrap_angle(self.theta + w * DT),
        }
    }

    pub fn distance_to(&self, goal: [f64; 2]) -> f64 {
        (self.x - goal[0]).hypot(self.y - goal[1])
    }

    /// Angle from the heading to the goal, wrapped to [-π, π] (positive: goal to the left).
    pub fn bearing_error(&self, goal: [f64; 2]) -> f64 {
        wrap_angle((goal[1] - self.y).atan2(goal[0] - self.x) - self.theta)
    }

    fn out_of_arena(&self) -> bool {
        self.x.abs() > ARENA || self.y.abs() > ARENA
    }
}

/// The proportional go-to-goal controller, a baseline for both envs.
///
/// `a0 = clip(2·d, 0, 1)·max(cos e, 0)` (forward speed ∝ distance, slowed when not facing the goal)
/// and `a1 = clip(2·e, -1, 1)` (turn ∝ heading error). With `allow_reverse`, when the goal is behind
/// (`|e| > π/2`) it drives backwards instead, turning its back towards the goal. On the 1,000
/// evaluation episodes of the Python reference: 93.9 % success forward only, 96.4 % with reverse.
pub fn proportional_action(pose: Pose, goal: [f64; 2], allow_reverse: bool) -> [f32; 2] {
    let d = pose.distance_to(goal);
    let e = pose.bearing_error(goal);
    let speed = (P_K_DIST * d).clamp(0.0, 1.0);
    if allow_reverse && e.abs() > std::f64::consts::FRAC_PI_2 {
        let e_back = wrap_angle(e - std::f64::consts::PI);
        [
            (-speed * e_back.cos()) as f32,
            (P_K_HEAD * e_back).clamp(-1.0, 1.0) as f32,
        ]
    } else {
        [
            (speed * e.cos().max(0.0)) as f32,
            (P_K_HEAD * e).clamp(-1.0, 1.0) as f32,
        ]
    }
}

/// The robot's action layout: `a0` the linear speed, `a1` the angular speed, each in [-1, 1].
fn robot_actions(space: &Space) -> ActionLayout {
    let mut c = components(
        space,
        0,
        [
            item("a0", "velocidade linear", None, Reading::Plain),
            item("a1", "velocidade angular", None, Reading::Plain),
        ],
    );
    c[0].applied = Some(Applied {
        symbol: "v",
        scale: MAX_LINEAR,
        unit: "m/s",
        sign: "negativa: ré",
    });
    c[1].applied = Some(Applied {
        symbol: "ω",
        scale: MAX_ANGULAR,
        unit: "rad/s",
        sign: "positiva: gira à esquerda",
    });
    ActionLayout::Box { components: c }
}

/// The layout of an env that drives the robot: `observation` over its action space, its pace and
/// its limits (the robot's, then `extra`).
pub(super) fn robot_layout(observation: Vec<Group>, actions: &Space, extra: Vec<Limit>) -> EnvLayout {
    let mut limits = robot_limits();
    limits.extend(extra);
    EnvLayout {
        observation,
        action: robot_actions(actions),
        dt: DT,
        view: View::Robot,
        limits,
    }
}

/// The limits every robot env quotes.
fn robot_limits() -> Vec<Limit> {
    vec![
        Limit {
            name: "arena",
            value: ARENA,
            unit: "m",
            label: format!("a arena vai de -{0} a {0} m em x e em y", pt(ARENA)),
        },
        Limit {
            name: "goal_radius",
            value: GOAL_RADIUS,
            unit: "m",
            label: format!("o robô chega ao objetivo a menos de {} m dele", pt(GOAL_RADIUS)),
        },
        Limit {
            name: "max_linear",
            value: MAX_LINEAR,
            unit: "m/s",
            label: format!("velocidade linear máxima, com a0 = ±1 ({} m/s)", pt(MAX_LINEAR)),
        },
        Limit {
            name: "max_angular",
            value: MAX_ANGULAR,
            unit: "rad/s",
            label: format!("velocidade angular máxima, com a1 = ±1 ({} rad/s)", pt(MAX_ANGULAR)),
        },
    ]
}

/// The goal as the robot sees it, `[min(d / 10, 1), cos e, sin e]` from index `first`.
pub(super) fn egocentric_goal(space: &Space, first: usize) -> Group {
    Group {
        title: "Objetivo visto do robô (egocêntrico)".into(),
        note: Some(format!(
            "d é a distância ao objetivo; e, o erro de direção: o ângulo da frente do robô até o \
             objetivo (positivo: objetivo à esquerda). A observação guarda d/{}, que fica em 1 a partir \
             de {} m.",
            pt(V1_D_SCALE),
            pt(V1_D_SCALE)
        )),
        components: components(
            space,
            first,
            [
                item(
                    &format!("min(d/{}, 1)", pt(V1_D_SCALE)),
                    &format!("distância ao objetivo ÷ {} m (no máximo 1)", pt(V1_D_SCALE)),
                    None,
                    Reading::Plain,
                ),
                item("cos e", "cosseno de e, o erro de direção", None, Reading::Plain),
                item(
                    "sin e",
                    "seno de e, o erro de direção (positivo: objetivo à esquerda)",
                    None,
                    Reading::Plain,
                ),
            ],
        ),
    }
}

/// Why a ReachGoal episode ended after reaching `pose`, if it did.
fn end_of(pose: Pose, goal: [f64; 2]) -> Option<String> {
    if pose.distance_to(goal) < GOAL_RADIUS {
        Some(format!("objetivo alcançado (a menos de {} m)", pt(GOAL_RADIUS)))
    } else if pose.out_of_arena() {
        Some(format!("o robô saiu da arena (|x| ou |y| > {} m)", pt(ARENA)))
    } else {
        None
    }
}

/// What v0 and v1 share: the RNG, the episode's pose and goal, reset and the checked move.
struct Core {
    id: &'static str,
    rng: EnvRng,
    /// When true, `reset(Some(seed))` does not re-seed `rng` (the course's bug, v0 only).
    unseeded: bool,
    state: Option<(Pose, [f64; 2])>,
    action_space: Space,
}

impl Core {
    fn new(id: &'static str) -> Self {
        Self {
            id,
            rng: from_entropy(),
            unseeded: false,
            state: None,
            action_space: Space::uniform_box(-1.0, 1.0, 2),
        }
    }

    fn option_error(&self, message: String) -> EnvError {
        EnvError::InvalidOption {
            env: self.id.into(),
            message,
        }
    }

    fn reset(&mut self, seed: Option<u64>, options: Option<&Value>) -> Result<(Pose, [f64; 2]), EnvError> {
        if let (Some(seed), false) = (seed, self.unseeded) {
            self.rng = seeded(seed);
        }
        let rng = &mut self.rng;
        let mut pose = Pose {
            x: rng.random_range(START_LOW..START_HIGH),
            y: rng.random_range(START_LOW..START_HIGH),
            theta: rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
        };
        let mut goal = [
            rng.random_range(GOAL_LOW..GOAL_HIGH),
            rng.random_range(GOAL_LOW..GOAL_HIGH),
        ];
        if let Some(v) = options.and_then(|o| o.get("start")) {
            let [x, y, theta] = self.numbers::<3>(v, "start", "[x, y, theta]")?;
            pose = Pose {
                x,
                y,
                theta: wrap_angle(theta),
            };
        }
        if let Some(v) = options.and_then(|o| o.get("goal")) {
            goal = self.numbers::<2>(v, "goal", "[gx, gy]")?;
        }
        self.state = Some((pose, goal));
        Ok((pose, goal))
    }

    fn numbers<const N: usize>(&self, v: &Value, key: &str, shape: &str) -> Result<[f64; N], EnvError> {
        let values: Option<Vec<f64>> = v.as_array().and_then(|a| a.iter().map(Value::as_f64).collect());
        values
            .filter(|xs| xs.iter().all(|x| x.is_finite()))
            .and_then(|xs| <[f64; N]>::try_from(xs).ok())
            .ok_or_else(|| self.option_error(format!("{key} precisa de {N} números finitos {shape}; recebeu {v}")))
    }

    /// Checks and clips the action, moves the robot; returns the pose before and after, and the goal.
    fn apply(&mut self, action: Action<'_>) -> Result<(Pose, Pose, [f64; 2]), EnvError> {
        let a = match action {
            Action::Box(a) if a.len() == 2 && a.iter().all(|v| v.is_finite()) => a,
            _ => return Err(invalid_action(self.id, action, &self.action_space)),
        };
        let (pose, goal) = self.state.ok_or_else(|| EnvError::NotReset(self.id.into()))?;
        let clip = |v: f32| f64::from(v).clamp(-1.0, 1.0);
        let next = pose.step(clip(a[0]), clip(a[1]));
        self.state = Some((next, goal));
        Ok((pose, next, goal))
    }

    fn end_reason(&self) -> Option<String> {
        self.state.and_then(|(pose, goal)| end_of(pose, goal))
    }

    fn render_state(&self) -> Value {
        match self.state {
            Some((p, g)) => json!({
                "x": p.x, "y": p.y, "theta": p.theta, "goal": [g[0], g[1]], "goal_radius": GOAL_RADIUS,
                "arena": ARENA
            }),
            None => Value::Null,
        }
    }
}

fn reset_info(distance: f64) -> Info {
    Info {
        is_success: Some(false),
        distance: Some(distance),
        ..Info::default()
    }
}

fn step_info(distance: f64, success: bool) -> Info {
    Info {
        is_success: Some(success),
        distance: Some(distance),
        ..Info::default()
    }
}

/// `ReachGoal-v0`: the course's `RoboAlcancaObjetivo`. See the module docs.
pub struct ReachGoalV0 {
    core: Core,
    observation_space: Space,
}

impl Default for ReachGoalV0 {
    fn default() -> Self {
        Self::new()
    }
}

impl ReachGoalV0 {
    pub fn new() -> Self {
        let pi = std::f32::consts::PI;
        Self {
            core: Core::new("ReachGoal-v0"),
            observation_space: Space::vector_box(
                vec![-10.0, -10.0, -pi, -10.0, -10.0],
                vec![10.0, 10.0, pi, 10.0, 10.0],
            ),
        }
    }

    /// Builds from registry keyword arguments: `unseeded_rng` (bool, default false).
    pub fn from_kwargs(kwargs: &Map<String, Value>) -> Result<Self, EnvError> {
        let mut env = Self::new();
        for (key, value) in kwargs {
            match (key.as_str(), value) {
                ("unseeded_rng", Value::Bool(b)) => env.core.unseeded = *b,
                _ => {
                    return Err(env.core.option_error(format!(
                        "{key} = {value} não é aceito; a única opção é unseeded_rng (true/false)"
                    )))
                }
            }
        }
        Ok(env)
    }

    /// The robot's pose and the goal, if reset.
    pub fn state(&self) -> Option<(Pose, [f64; 2])> {
        self.core.state
    }
}

fn write_v0_obs(pose: Pose, goal: [f64; 2], obs: &mut [f32]) {
    super::write_obs(obs, [pose.x, pose.y, pose.theta, goal[0], goal[1]]);
}

impl Env for ReachGoalV0 {
    fn id(&self) -> &str {
        self.core.id
    }
    fn observation_space(&self) -> &Space {
        &self.observation_space
    }
    fn action_space(&self) -> &Space {
        &self.core.action_space
    }

    fn reset_into(&mut self, seed: Option<u64>, options: Option<&Value>, obs: &mut [f32]) -> Result<Info, EnvError> {
        let (pose, goal) = self.core.reset(seed, options)?;
        write_v0_obs(pose, goal, obs);
        Ok(reset_info(pose.distance_to(goal)))
    }

    fn step_into(&mut self, action: Action<'_>, obs: &mut [f32]) -> Result<Transition, EnvError> {
        let (_, pose, goal) = self.core.apply(action)?;
        let d = pose.distance_to(goal);
        // In the course's order, so that the sums round the same.
        let mut reward = -d;
        let success = d < GOAL_RADIUS;
        if success {
            reward += 100.0;
        }
        let out = pose.out_of_arena();
        if out {
            reward -= 50.0;
        }
        reward -= 0.1;
        write_v0_obs(pose, goal, obs);
        Ok(Transition {
            reward,
            terminated: success || out,
            truncated: false,
            info: step_info(d, success),
        })
    }

    fn render_state(&self) -> Value {
        self.core.render_state()
    }

    fn layout(&self) -> EnvLayout {
        let space = &self.observation_space;
        let observation = vec![
            Group {
                title: "Robô, no referencial do mundo".into(),
                note: None,
                components: components(
                    space,
                    0,
                    [
                        item("x", "posição x do robô", Some("m"), Reading::Plain),
                        item("y", "posição y do robô", Some("m"), Reading::Plain),
                        item("θ", "direção do robô (0: olhando para +x)", Some("rad"), Reading::Angle),
                    ],
                ),
            },
            Group {
                title: "Objetivo, no referencial do mundo".into(),
                note: None,
                components: components(
                    space,
                    3,
                    [
                        item("gx", "posição x do objetivo", Some("m"), Reading::Plain),
                        item("gy", "posição y do objetivo", Some("m"), Reading::Plain),
                    ],
                ),
            },
        ];
        robot_layout(observation, &self.core.action_space, Vec::new())
    }

    fn end_reason(&self) -> Option<String> {
        self.core.end_reason()
    }
}

/// `ReachGoal-v1`: the course's robot with an egocentric observation and a progress reward.
/// See the module docs.
pub struct ReachGoalV1 {
    core: Core,
    prev_distance: f64,
    observation_space: Space,
}

impl Default for ReachGoalV1 {
    fn default() -> Self {
        Self::new()
    }
}

impl ReachGoalV1 {
    pub fn new() -> Self {
        Self {
            core: Core::new("ReachGoal-v1"),
            prev_distance: 0.0,
            observation_space: Space::vector_box(vec![0.0, -1.0, -1.0], vec![1.0, 1.0, 1.0]),
        }
    }

    /// Builds from registry keyword arguments; v1 takes none.
    pub fn from_kwargs(kwargs: &Map<String, Value>) -> Result<Self, EnvError> {
        let env = Self::new();
        if let Some((key, value)) = kwargs.iter().next() {
            return Err(env
                .core
                .option_error(format!("{key} = {value} não é aceito; ReachGoal-v1 não tem opções")));
        }
        Ok(env)
    }

    /// The robot's pose and the goal, if reset.
    pub fn state(&self) -> Option<(Pose, [f64; 2])> {
        self.core.state
    }
}

fn write_v1_obs(pose: Pose, goal: [f64; 2], obs: &mut [f32]) {
    let d = pose.distance_to(goal);
    let e = pose.bearing_error(goal);
    super::write_obs(obs, [(d / V1_D_SCALE).min(1.0), e.cos(), e.sin()]);
}

impl Env for ReachGoalV1 {
    fn id(&self) -> &str {
        self.core.id
    }
    fn observation_space(&self) -> &Space {
        &self.observation_space
    }
    fn action_space(&self) -> &Space {
        &self.core.action_space
    }

    fn reset_into(&mut self, seed: Option<u64>, options: Option<&Value>, obs: &mut [f32]) -> Result<Info, EnvError> {
        let (pose, goal) = self.core.reset(seed, options)?;
        self.prev_distance = pose.distance_to(goal);
        write_v1_obs(pose, goal, obs);
        Ok(reset_info(self.prev_distance))
    }

    fn step_into(&mut self, action: Action<'_>, obs: &mut [f32]) -> Result<Transition, EnvError> {
        let (_, pose, goal) = self.core.apply(action)?;
        let d = pose.distance_to(goal);
        let mut reward = V1_PROGRESS_GAIN * (self.prev_distance - d) - V1_TIME_PENALTY;
        self.prev_distance = d;
        let success = d < GOAL_RADIUS;
        let out = !success && pose.out_of_arena();
        if success {
            reward += V1_SUCCESS_BONUS;
        } else if out {
            reward -= V1_OUT_PENALTY;
        }
        write_v1_obs(pose, goal, obs);
        Ok(Transition {
            reward,
            terminated: success || out,
            truncated: false,
            info: step_info(d, success),
        })
    }

    fn render_state(&self) -> Value {
        self.core.render_state()
    }

    fn layout(&self) -> EnvLayout {
        robot_layout(
            vec![egocentric_goal(&self.observation_space, 0)],
            &self.core.action_space,
            Vec::new(),
        )
    }

    fn end_reason(&self) -> Option<String> {
        self.core.end_reason()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::env::{make, MakeOptions, TimeLimit};

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() < tol
    }

    fn options(start: [f64; 3], goal: [f64; 2]) -> Value {
        json!({ "start": start, "goal": goal })
    }

    #[test]
    fn one_step_of_kinematics_by_hand() {
        // From the origin facing +x, full speed and full left turn: moves 0.5·0.1 = 0.05 m along x
        // (the heading before the turn), then turns 1.0·0.1 = 0.1 rad.
        let p = Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        }
        .step(1.0, 1.0);
        assert!(close(p.x, 0.05, 1e-12) && close(p.y, 0.0, 1e-12), "{p:?}");
        assert!(close(p.theta, 0.1, 1e-12), "{p:?}");
        // Facing +y (θ = π/2) at (1, 2), half speed, full right turn: y += 0.25·0.1 = 0.025,
        // θ = π/2 - 0.1 = 1.4707963267948966.
        let p = Pose {
            x: 1.0,
            y: 2.0,
            theta: std::f64::consts::FRAC_PI_2,
        }
        .step(0.5, -1.0);
        assert!(close(p.x, 1.0, 1e-12) && close(p.y, 2.025, 1e-12), "{p:?}");
        assert!(close(p.theta, 1.4707963267948966, 1e-12), "{p:?}");
        // Backwards at full speed along θ = 3.1 (cos = -0.9991351503, sin = 0.0415806624):
        // x = -0.05·cos 3.1 = 0.0499567575, y = -0.05·sin 3.1 = -0.0020790331; the turn to
        // 3.2 > π wraps to 3.2 - 2π = -3.0831853071795862.
        let p = Pose {
            x: 0.0,
            y: 0.0,
            theta: 3.1,
        }
        .step(-1.0, 1.0);
        assert!(
            close(p.x, 0.0499567575, 1e-9) && close(p.y, -0.0020790331, 1e-9),
            "{p:?}"
        );
        assert!(close(p.theta, -3.083_185_307_179_586, 1e-12), "{p:?}");
    }

    #[test]
    fn trajectory_matches_the_python_reference() {
        // Printed by bench/reach_goal_reference.py (ReachGoalV0/V1, same start, goal and actions;
        // the last-but-one action is clipped to [1, -1]).
        type Expected = [(f64, [f32; 3]); 5];
        let actions: [[f32; 2]; 5] = [[1.0, 0.5], [0.3, -1.0], [-0.7, 0.2], [2.0, -3.0], [1.0, 1.0]];
        let v0: Expected = [
            (-7.894975509519803, [0.479_192_64, -0.954_535_1, 2.05]),
            (-7.886233547048411, [0.472_276_57, -0.941_224_7, 1.95]),
            (-7.909392640875137, [0.485_232_9, -0.973_738_25, 1.97]),
            (-7.87709374841911, [0.465_798_65, -0.927_669_76, 1.87]),
            (-7.841309493463821, [0.451_060_68, -0.879_891_16, 1.97]),
        ];
        let v1: Expected = [
            (0.02126241172946109, [0.779_497_56, 0.583_432_85, -0.812_161_4]),
            (-0.0012580375286079717, [0.778_623_3, 0.660_424_9, -0.750_892_1]),
            (-0.03315909382672654, [0.780_939_3, 0.647_843_24, -0.761_773_6]),
            (0.022298892456027238, [0.777_709_36, 0.717_253_15, -0.696_812_7]),
            (0.02578425495528936, [0.774_130_94, 0.640_655_46, -0.767_828_5]),
        ];
        let start = options([0.5, -1.0, 2.0], [4.0, 6.0]);
        let mut envs: [(Box<dyn Env>, &Expected); 2] =
            [(Box::new(ReachGoalV0::new()), &v0), (Box::new(ReachGoalV1::new()), &v1)];
        for (env, expected) in &mut envs {
            env.reset(None, Some(&start)).unwrap();
            for (a, (reward, obs)) in actions.iter().zip(expected.iter()) {
                let s = env.step(Action::Box(a)).unwrap();
                assert!(close(s.reward, *reward, 1e-12), "{} {} vs {reward}", env.id(), s.reward);
                for (o, e) in s.obs.iter().zip(obs) {
                    assert!((o - e).abs() < 1e-6, "{} {:?} vs {obs:?}", env.id(), s.obs);
                }
            }
        }
    }

    #[test]
    fn seeded_reset_reproduces_and_stays_in_the_start_distribution() {
        for env in [&mut ReachGoalV0::new() as &mut dyn Env, &mut ReachGoalV1::new()] {
            let (a, _) = env.reset(Some(7), None).unwrap();
            let s1 = env.render_state();
            env.step(Action::Box(&[1.0, 0.3])).unwrap();
            let (b, _) = env.reset(Some(7), None).unwrap();
            assert_eq!(a, b, "{}", env.id());
            assert_eq!(s1, env.render_state());
            let (c, _) = env.reset(Some(8), None).unwrap();
            assert_ne!(a, c);
            for seed in 0..200 {
                env.reset(Some(seed), None).unwrap();
                let s = env.render_state();
                let f = |k: &str| s[k].as_f64().unwrap();
                assert!((-2.0..2.0).contains(&f("x")) && (-2.0..2.0).contains(&f("y")));
                assert!(f("theta").abs() <= std::f64::consts::PI);
                let g = s["goal"].as_array().unwrap();
                assert!(g.iter().all(|v| (3.0..7.0).contains(&v.as_f64().unwrap())));
            }
        }
    }

    #[test]
    fn unseeded_rng_reproduces_the_course_bug() {
        let kw = json!({ "unseeded_rng": true }).as_object().unwrap().clone();
        let mut env = ReachGoalV0::from_kwargs(&kw).unwrap();
        let (a, _) = env.reset(Some(7), None).unwrap();
        let (b, _) = env.reset(Some(7), None).unwrap();
        assert_ne!(a, b, "reset(seed) must not re-seed with unseeded_rng");
        let bad = json!({ "unseeded": true }).as_object().unwrap().clone();
        assert!(ReachGoalV0::from_kwargs(&bad).is_err());
        assert!(ReachGoalV1::from_kwargs(&kw).is_err());
    }

    #[test]
    fn reset_options_set_the_episode_and_render_state_shows_it() {
        let mut env = ReachGoalV0::new();
        let (obs, info) = env
            .reset(Some(1), Some(&options([1.0, -1.0, 0.5], [4.0, 3.0])))
            .unwrap();
        assert_eq!(obs, vec![1.0, -1.0, 0.5, 4.0, 3.0]);
        assert_eq!(info.distance, Some(5.0));
        assert_eq!(info.is_success, Some(false));
        assert_eq!(
            env.render_state(),
            json!({ "x": 1.0, "y": -1.0, "theta": 0.5, "goal": [4.0, 3.0], "goal_radius": 0.3, "arena": 10.0 })
        );
        let mut v1 = ReachGoalV1::new();
        let (obs, _) = v1.reset(None, Some(&options([0.0, 0.0, 0.0], [0.0, 5.0]))).unwrap();
        // Goal straight to the left: d/10 = 0.5, cos e = 0, sin e = 1.
        assert!(close(obs[0] as f64, 0.5, 1e-7) && obs[1].abs() < 1e-7 && close(obs[2] as f64, 1.0, 1e-7));
        assert!(v1.reset(None, Some(&json!({ "start": [0.0, 1.0] }))).is_err());
        assert!(v1.reset(None, Some(&json!({ "goal": [0.0, "a"] }))).is_err());
        assert_eq!(ReachGoalV1::new().render_state(), Value::Null);
    }

    #[test]
    fn ordinary_step_rewards() {
        let mut v0 = ReachGoalV0::new();
        v0.reset(None, Some(&options([0.0, 0.0, 0.0], [3.0, 4.0]))).unwrap();
        let s = v0.step(Action::Box(&[0.0, 0.0])).unwrap();
        assert!(close(s.reward, -5.1, 1e-12) && !s.terminated && !s.truncated);
        assert_eq!((s.info.distance, s.info.is_success), (Some(5.0), Some(false)));
        let mut v1 = ReachGoalV1::new();
        v1.reset(None, Some(&options([0.0, 0.0, 0.0], [3.0, 4.0]))).unwrap();
        let s = v1.step(Action::Box(&[0.0, 0.0])).unwrap();
        assert!(close(s.reward, -0.01, 1e-12) && !s.terminated);
        // Full speed straight at a goal 5 m ahead: progress 0.05 m.
        v1.reset(None, Some(&options([0.0, 0.0, 0.0], [5.0, 0.0]))).unwrap();
        let s = v1.step(Action::Box(&[1.0, 0.0])).unwrap();
        assert!(close(s.reward, 0.05 - 0.01, 1e-12), "{}", s.reward);
    }

    #[test]
    fn success_terminates_with_the_bonus() {
        // 0.34 m ahead; one full-speed step covers 0.05 m, leaving 0.29 < 0.3.
        let start = options([0.0, 0.0, 0.0], [0.34, 0.0]);
        let mut v0 = ReachGoalV0::new();
        v0.reset(None, Some(&start)).unwrap();
        let s = v0.step(Action::Box(&[1.0, 0.0])).unwrap();
        assert!(s.terminated && !s.truncated && s.info.is_success == Some(true));
        assert!(close(s.reward, -0.29 + 100.0 - 0.1, 1e-9), "{}", s.reward);
        let mut v1 = ReachGoalV1::new();
        v1.reset(None, Some(&start)).unwrap();
        let s = v1.step(Action::Box(&[1.0, 0.0])).unwrap();
        assert!(s.terminated && s.info.is_success == Some(true));
        assert!(close(s.reward, 0.05 - 0.01 + 10.0, 1e-9), "{}", s.reward);
    }

    #[test]
    fn leaving_the_arena_terminates_with_the_penalty() {
        let start = options([9.98, 0.0, 0.0], [5.0, 5.0]);
        let (d0, d1) = (4.98f64.hypot(5.0), 5.03f64.hypot(5.0));
        let mut v0 = ReachGoalV0::new();
        v0.reset(None, Some(&start)).unwrap();
        let s = v0.step(Action::Box(&[1.0, 0.0])).unwrap();
        assert!(s.terminated && s.info.is_success == Some(false));
        assert!(close(s.reward, -d1 - 50.0 - 0.1, 1e-9), "{}", s.reward);
        // The course's box does not contain this terminal observation (x = 10.03).
        assert!(!v0.observation_space().contains_values(&s.obs));
        let mut v1 = ReachGoalV1::new();
        v1.reset(None, Some(&start)).unwrap();
        let s = v1.step(Action::Box(&[1.0, 0.0])).unwrap();
        assert!(s.terminated && s.info.is_success == Some(false));
        assert!(close(s.reward, (d0 - d1) - 0.01 - 10.0, 1e-9), "{}", s.reward);
        assert!(v1.observation_space().contains_values(&s.obs));
    }

    #[test]
    fn invalid_actions_are_errors_and_large_ones_are_clipped() {
        let mut env = ReachGoalV1::new();
        assert!(matches!(env.step(Action::Box(&[0.0, 0.0])), Err(EnvError::NotReset(_))));
        env.reset(Some(3), None).unwrap();
        for bad in [&[0.0f32][..], &[0.0, 0.0, 0.0], &[f32::NAN, 0.0], &[0.0, f32::INFINITY]] {
            assert!(matches!(
                env.step(Action::Box(bad)),
                Err(EnvError::InvalidAction { .. })
            ));
        }
        assert!(env.step(Action::Discrete(0)).is_err());
        let mut a = ReachGoalV0::new();
        let mut b = ReachGoalV0::new();
        a.reset(Some(5), None).unwrap();
        b.reset(Some(5), None).unwrap();
        assert_eq!(
            a.step(Action::Box(&[3.0, -7.5])).unwrap(),
            b.step(Action::Box(&[1.0, -1.0])).unwrap()
        );
    }

    #[test]
    fn registry_truncates_at_200_steps_and_observations_stay_in_v1_box() {
        for id in ["ReachGoal-v0", "ReachGoal-v1"] {
            let mut env = make(id, &MakeOptions::default()).unwrap();
            env.reset(Some(0), None).unwrap();
            let space = env.action_space().clone();
            let mut rng = crate::rl::rng::seeded(0);
            for t in 1..=200 {
                // Turning in place never reaches a goal 3+ m away nor leaves the arena.
                let s = env.step(Action::Box(&[0.0, 1.0])).unwrap();
                assert_eq!((s.terminated, s.truncated), (false, t == 200), "{id} step {t}");
            }
            // Random actions: v1 observations always lie in the box, terminal ones included.
            for seed in 0..20 {
                let (obs, _) = env.reset(Some(seed), None).unwrap();
                assert!(env.observation_space().contains_values(&obs));
                loop {
                    let a = space.sample(&mut rng);
                    let s = env.step(a.as_action()).unwrap();
                    if id == "ReachGoal-v1" {
                        assert!(env.observation_space().contains_values(&s.obs), "{:?}", s.obs);
                    }
                    if s.terminated || s.truncated {
                        break;
                    }
                }
            }
        }
    }

    /// Runs the controller for `episodes` seeded episodes of v1; returns the success rate.
    fn controller_success(allow_reverse: bool, episodes: u64) -> f64 {
        let mut env = TimeLimit::new(ReachGoalV1::new(), MAX_EPISODE_STEPS);
        let mut wins = 0;
        for seed in 0..episodes {
            env.reset(Some(seed), None).unwrap();
            loop {
                let (pose, goal) = env.inner().state().unwrap();
                let a = proportional_action(pose, goal, allow_reverse);
                let s = env.step(Action::Box(&a)).unwrap();
                if s.terminated || s.truncated {
                    wins += usize::from(s.info.is_success == Some(true));
                    break;
                }
            }
        }
        wins as f64 / episodes as f64
    }

    #[test]
    fn proportional_controller_matches_the_python_reference() {
        // Python, 1,000 seeds: 93.9 % forward only, 96.4 % with reverse. 400 seeds here, from a
        // different RNG stream: a standard error of about 1.2 points, so ±5 points is 4 σ.
        let forward = controller_success(false, 400);
        assert!((forward - 0.939).abs() < 0.05, "forward {forward}");
        let reverse = controller_success(true, 400);
        println!("proportional controller on 400 seeds: forward {forward}, reverse {reverse}");
        assert!((reverse - 0.964).abs() < 0.05, "reverse {reverse}");
    }
}
