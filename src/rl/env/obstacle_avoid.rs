//! `ObstacleAvoid-v0`: the course's mini-project (módulo 2.3), the ReachGoal robot driving to a
//! goal through a field of random obstacles, seen through a simulated LIDAR.
//!
//! - **Robot, dynamics, action space, arena** exactly ReachGoal's (see [`super::reach_goal`]):
//!   `Box(-1, 1, (2,))`, `v = 0.5·a0` m/s, `ω = 1.0·a1` rad/s, one Euler step of `dt = 0.1` s by
//!   [`Pose::step`], finite out-of-range actions clipped to [-1, 1], the square `|x|, |y| ≤ 10` m.
//!   The robot is a disc of radius [`ROBOT_RADIUS`] = 0.2 m.
//! - **Start and goal** as ReachGoal's: `x, y` uniform in [-2, 2), `θ` uniform in [-π, π), goal
//!   uniform in [3, 7)², from the env's RNG re-seeded by `reset(Some(seed))`.
//! - **Obstacles** then [`MIN_OBSTACLES`] = 8 to [`MAX_OBSTACLES`] = 12 of them (uniform count),
//!   each a circle (radius in [0.3, 0.8) m) or an axis-aligned box (width and height in
//!   [0.4, 1.4) m), with probability ½ each, centred at `start + t·(goal - start) + s·n`, `t`
//!   uniform in [0.2, 0.8), `s` uniform in [-[`LATERAL`], [`LATERAL`]) = [-2, 2) m, `n` the unit
//!   normal of the start–goal line. A candidate whose surface is nearer than [`CLEAR_MARGIN`] =
//!   0.7 m to the start or to the goal is redrawn (up to 50 times, then dropped). Obstacles may
//!   overlap one another, never the start or the goal. The band is wide and crowded on purpose:
//!   obstacles strung along the start–goal line merge into one blob a controller simply drives
//!   around (with 4–8 obstacles, `reactive` succeeds 98 % for `s` in [-0.5, 0.5), 71 % in
//!   [-1.5, 1.5)), while a 4 m band of 8–12 leaves narrow gaps and dead ends, as in a furnished
//!   room (`reactive` 38 %, `potential` 91 % on 1,000 seeds).
//! - **Reset options** `{"start": [x, y, theta], "goal": [gx, gy]}` as ReachGoal's (the obstacles
//!   are then placed between the given start and goal), and `{"obstacles": [...]}` in the
//!   render-state format below, which replaces the random obstacles (`[]`: an empty arena).
//! - **LIDAR** `n_rays` rays (kwarg, default 16) over 360°, laid out like ROS
//!   `sensor_msgs/LaserScan.ranges`: ray `i` at `angle_min + i·angle_increment` in the robot frame,
//!   `angle_min = -π`, `angle_increment = 2π/N`, counter-clockwise (ray `N/2` looks straight
//!   ahead). Each range is the exact distance from the robot's centre to the first circle, box or
//!   arena wall along the ray, clamped to [`RANGE_MIN`] = 0.1 m, [`RANGE_MAX`] = 5 m (nothing
//!   within 5 m reads 5 m, where ROS would report `inf`).
//! - **Observation** `N + 5` values in a Box whose bounds every observation respects: the `N`
//!   ranges encoded as *nearness* [`nearness`]`(r) = min(1, 0.5 / (r + 0.1))` (in [0.098, 1],
//!   within the Box's [0, 1]; ray order kept), i.e. `0.5 / (g + 0.3)` with `g = r - 0.2` the free
//!   gap in front of the robot's edge: 1 when a return is within 0.2 m of the edge, 0.098 at
//!   `range_max`. Inverse range spends the resolution where a decision depends on it (10 cm
//!   change it by 0.12 at 0.5 m, by 0.003 at 4 m; `r / range_max` moves 0.02 everywhere), and an
//!   empty ray reads near 0, so the network's input is large exactly where danger is; with the
//!   plain `r / range_max` PPO learned the same room far less reliably (see
//!   [`crate::rl::ppo::preset`]). Then `min(d / 10, 1)` with `d` the distance to the goal;
//!   `cos e`, `sin e` with `e` the bearing of the goal in the robot frame (positive: to the left);
//!   the last action's `v / 0.5` and `ω / 1.0` (in [-1, 1]; 0 after reset).
//! - **Reward** as Part 6.3 teaches, each term dense or rare for a reason:
//!   - progress `1.0·(d_prev - d)`: pays every centimetre gained toward the goal, telescopes to
//!     `d_start - d_end` so it cannot be farmed;
//!   - time `-0.01` per step: favours short paths over dawdling;
//!   - goal `+10` on the step that reaches the goal (`d < 0.3` m);
//!   - collision `-10` on the step the robot touches an obstacle or a wall;
//!   - nearness `-0.1·max(0, 1 - c / 0.5)` per step, with `c` the exact clearance between the
//!     robot's edge and the nearest obstacle or wall: prices driving close to things *before* the
//!     crash, a signal the rare `-10` alone does not give. Linear from 0 at 0.5 m of clearance to
//!     -0.1 at contact (ten times the time penalty), so squeezing through a gap costs a little
//!     and grazing a wall for a few steps costs about as much as a detour. With the `tuned` preset
//!     on training seeds 0–6: at -0.05 PPO crashed up to 6.4 % of episodes on some seeds, at 0
//!     up to 24 % (mean 10 %), here at most 0.8 %; a clearance of 1 m made it shy of gaps
//!     (timeouts, success down to 73 % with the earlier preset).
//! - **Termination** on success (`d < 0.3` m) or on collision (the robot's disc touches an
//!   obstacle, or leaves the arena: `|x|` or `|y|` `> 10 - 0.2`). **Truncation** at 400 steps, by
//!   the registry's [`super::TimeLimit`] (200 steps leave detours timing out).
//! - **Info** `is_success`, `collision` (true on the crash step), `distance`, `path_length`.
//! - **Render state** `{"x", "y", "theta", "goal": [gx, gy], "goal_radius", "arena",
//!   "robot_radius", "obstacles": [{"type": "circle", "x", "y", "r"} | {"type": "box", "x", "y",
//!   "w", "h"}], "lidar": {"angle_min", "angle_increment", "range_min", "range_max", "ranges"}}`
//!   (box `x, y` is its centre).

use rand::Rng;
use serde_json::{json, Map, Value};

use super::layout::{components, item, pt, EnvLayout, Group, Limit, Reading};
use super::reach_goal::{egocentric_goal, robot_layout, ARENA, GOAL_RADIUS, MAX_ANGULAR, MAX_LINEAR};
use super::{invalid_action, wrap_angle, Env, EnvError, Info, Pose, Transition};
use crate::rl::rng::{from_entropy, seeded, EnvRng};
use crate::rl::space::{Action, Space};

/// Episode length the registry's `TimeLimit` enforces.
pub const MAX_EPISODE_STEPS: u32 = 400;
/// The robot's radius, in metres.
pub const ROBOT_RADIUS: f64 = 0.2;
/// LIDAR minimum range, in metres.
pub const RANGE_MIN: f64 = 0.1;
/// LIDAR maximum range, in metres.
pub const RANGE_MAX: f64 = 5.0;
/// Default number of LIDAR rays.
pub const DEFAULT_RAYS: usize = 16;
/// Minimum distance from an obstacle's surface to the start and to the goal, in metres.
pub const CLEAR_MARGIN: f64 = 0.7;
/// Fewest obstacles a reset draws.
pub const MIN_OBSTACLES: usize = 8;
/// Most obstacles a reset draws.
pub const MAX_OBSTACLES: usize = 12;
/// Half-width of the band around the start–goal line the obstacles' centres are drawn in, in metres.
pub const LATERAL: f64 = 2.0;

const D_SCALE: f64 = 10.0;
const PROGRESS_GAIN: f64 = 1.0;
const TIME_PENALTY: f64 = 0.01;
const SUCCESS_BONUS: f64 = 10.0;
const COLLISION_PENALTY: f64 = 10.0;
const NEAR_CLEARANCE: f64 = 0.5;
const NEAR_PENALTY: f64 = 0.1;

/// [`nearness`]'s numerator, in metres.
const NEARNESS_GAIN: f64 = 0.5;
/// [`nearness`]'s offset of the range, in metres.
const NEARNESS_OFFSET: f64 = 0.1;

/// The observation's encoding of a LIDAR range `r` (m): nearness `min(1, 0.5 / (r + 0.1))`.
pub fn nearness(r: f64) -> f64 {
    (NEARNESS_GAIN / (r + NEARNESS_OFFSET)).min(1.0)
}

/// An obstacle: a circle, or an axis-aligned box given by its centre and size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Obstacle {
    Circle { x: f64, y: f64, r: f64 },
    Box { x: f64, y: f64, w: f64, h: f64 },
}

impl Obstacle {
    /// Distance from the point to the obstacle's surface (negative inside a circle, 0 inside a box).
    pub fn distance(&self, px: f64, py: f64) -> f64 {
        match *self {
            Obstacle::Circle { x, y, r } => (px - x).hypot(py - y) - r,
            Obstacle::Box { x, y, w, h } => {
                let dx = ((px - x).abs() - w / 2.0).max(0.0);
                let dy = ((py - y).abs() - h / 2.0).max(0.0);
                dx.hypot(dy)
            }
        }
    }

    /// Distance along the ray from `(ox, oy)` in unit direction `(dx, dy)` to the first hit, if any.
    pub fn ray(&self, ox: f64, oy: f64, dx: f64, dy: f64) -> Option<f64> {
        match *self {
            Obstacle::Circle { x, y, r } => {
                let (fx, fy) = (ox - x, oy - y);
                let b = fx * dx + fy * dy;
                let c = fx * fx + fy * fy - r * r;
                if c <= 0.0 {
                    return Some(0.0);
                }
                let disc = b * b - c;
                if disc < 0.0 {
                    return None;
                }
                let t = -b - disc.sqrt();
                (t >= 0.0).then_some(t)
            }
            Obstacle::Box { x, y, w, h } => {
                let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
                for (o, d, lo, hi) in [(ox, dx, x - w / 2.0, x + w / 2.0), (oy, dy, y - h / 2.0, y + h / 2.0)] {
                    if d.abs() < 1e-12 {
                        if o < lo || o > hi {
                            return None;
                        }
                    } else {
                        let (a, b) = ((lo - o) / d, (hi - o) / d);
                        t0 = t0.max(a.min(b));
                        t1 = t1.min(a.max(b));
                    }
                }
                (t0 <= t1).then_some(t0)
            }
        }
    }

    fn to_json(self) -> Value {
        match self {
            Obstacle::Circle { x, y, r } => json!({"type": "circle", "x": x, "y": y, "r": r}),
            Obstacle::Box { x, y, w, h } => json!({"type": "box", "x": x, "y": y, "w": w, "h": h}),
        }
    }

    fn from_json(v: &Value) -> Option<Obstacle> {
        let f = |k: &str| v.get(k).and_then(Value::as_f64).filter(|x| x.is_finite());
        match v.get("type").and_then(Value::as_str)? {
            "circle" => Some(Obstacle::Circle {
                x: f("x")?,
                y: f("y")?,
                r: f("r").filter(|r| *r > 0.0)?,
            }),
            "box" => Some(Obstacle::Box {
                x: f("x")?,
                y: f("y")?,
                w: f("w").filter(|w| *w > 0.0)?,
                h: f("h").filter(|h| *h > 0.0)?,
            }),
            _ => None,
        }
    }
}

/// Distance along a ray from inside the arena to its wall.
fn wall_distance(ox: f64, oy: f64, dx: f64, dy: f64) -> f64 {
    let along = |o: f64, d: f64| {
        if d > 1e-12 {
            (ARENA - o) / d
        } else if d < -1e-12 {
            (-ARENA - o) / d
        } else {
            f64::INFINITY
        }
    };
    along(ox, dx).min(along(oy, dy)).max(0.0)
}

/// The LIDAR scan from `pose` with `n` rays, in LaserScan order (see the module docs).
pub fn lidar_scan(pose: Pose, obstacles: &[Obstacle], n: usize, out: &mut Vec<f64>) {
    out.clear();
    let inc = std::f64::consts::TAU / n as f64;
    for i in 0..n {
        let a = pose.theta - std::f64::consts::PI + i as f64 * inc;
        let (dx, dy) = (a.cos(), a.sin());
        let mut r = wall_distance(pose.x, pose.y, dx, dy);
        for o in obstacles {
            if let Some(t) = o.ray(pose.x, pose.y, dx, dy) {
                r = r.min(t);
            }
        }
        out.push(r.clamp(RANGE_MIN, RANGE_MAX));
    }
}

/// Clearance between the robot's edge and the nearest obstacle or wall (negative: overlapping).
fn clearance(pose: Pose, obstacles: &[Obstacle]) -> f64 {
    let wall = (ARENA - pose.x.abs()).min(ARENA - pose.y.abs());
    obstacles
        .iter()
        .map(|o| o.distance(pose.x, pose.y))
        .fold(wall, f64::min)
        - ROBOT_RADIUS
}

/// `ObstacleAvoid-v0`. See the module docs.
pub struct ObstacleAvoid {
    rng: EnvRng,
    n_rays: usize,
    pose: Option<Pose>,
    goal: [f64; 2],
    obstacles: Vec<Obstacle>,
    ranges: Vec<f64>,
    last_action: [f64; 2],
    prev_distance: f64,
    path_length: f64,
    observation_space: Space,
    action_space: Space,
}

const ID: &str = "ObstacleAvoid-v0";

impl Default for ObstacleAvoid {
    fn default() -> Self {
        Self::new(DEFAULT_RAYS)
    }
}

impl ObstacleAvoid {
    pub fn new(n_rays: usize) -> Self {
        let mut low = vec![0.0f32; n_rays];
        let mut high = vec![1.0f32; n_rays];
        low.extend([0.0, -1.0, -1.0, -1.0, -1.0]);
        high.extend([1.0, 1.0, 1.0, 1.0, 1.0]);
        Self {
            rng: from_entropy(),
            n_rays,
            pose: None,
            goal: [0.0; 2],
            obstacles: Vec::new(),
            ranges: Vec::new(),
            last_action: [0.0; 2],
            prev_distance: 0.0,
            path_length: 0.0,
            observation_space: Space::vector_box(low, high),
            action_space: Space::uniform_box(-1.0, 1.0, 2),
        }
    }

    fn option_error(message: String) -> EnvError {
        EnvError::InvalidOption {
            env: ID.into(),
            message,
        }
    }

    /// Builds from registry keyword arguments: `n_rays` (integer 4..=360, default 16).
    pub fn from_kwargs(kwargs: &Map<String, Value>) -> Result<Self, EnvError> {
        let mut n = DEFAULT_RAYS;
        for (key, value) in kwargs {
            match (key.as_str(), value.as_u64()) {
                ("n_rays", Some(v)) if (4..=360).contains(&v) => n = v as usize,
                _ => {
                    return Err(Self::option_error(format!(
                        "{key} = {value} não é aceito; a única opção é n_rays (inteiro de 4 a 360)"
                    )))
                }
            }
        }
        Ok(Self::new(n))
    }

    /// The robot's pose and the goal, if reset.
    pub fn state(&self) -> Option<(Pose, [f64; 2])> {
        self.pose.map(|p| (p, self.goal))
    }

    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The last LIDAR scan, in metres.
    pub fn ranges(&self) -> &[f64] {
        &self.ranges
    }

    fn place_obstacles(&mut self, start: Pose, goal: [f64; 2]) {
        let rng = &mut self.rng;
        let count = rng.random_range(MIN_OBSTACLES..=MAX_OBSTACLES);
        let (lx, ly) = (goal[0] - start.x, goal[1] - start.y);
        let len = lx.hypot(ly).max(1e-9);
        let (nx, ny) = (-ly / len, lx / len);
        self.obstacles.clear();
        for _ in 0..count {
            for _ in 0..50 {
                let t = rng.random_range(0.2..0.8);
                let s = rng.random_range(-LATERAL..LATERAL);
                let (x, y) = (start.x + t * lx + s * nx, start.y + t * ly + s * ny);
                let o = if rng.random_bool(0.5) {
                    Obstacle::Circle {
                        x,
                        y,
                        r: rng.random_range(0.3..0.8),
                    }
                } else {
                    Obstacle::Box {
                        x,
                        y,
                        w: rng.random_range(0.4..1.4),
                        h: rng.random_range(0.4..1.4),
                    }
                };
                if o.distance(start.x, start.y) >= CLEAR_MARGIN && o.distance(goal[0], goal[1]) >= CLEAR_MARGIN {
                    self.obstacles.push(o);
                    break;
                }
            }
        }
    }

    fn write_obs(&self, obs: &mut [f32]) {
        let pose = self.pose.expect("reset");
        let d = pose.distance_to(self.goal);
        let e = pose.bearing_error(self.goal);
        let values = self.ranges.iter().map(|&r| nearness(r)).chain([
            (d / D_SCALE).min(1.0),
            e.cos(),
            e.sin(),
            self.last_action[0],
            self.last_action[1],
        ]);
        super::write_obs(obs, values);
    }
}

fn numbers<const N: usize>(v: &Value, key: &str, shape: &str) -> Result<[f64; N], EnvError> {
    let values: Option<Vec<f64>> = v.as_array().and_then(|a| a.iter().map(Value::as_f64).collect());
    values
        .filter(|xs| xs.iter().all(|x| x.is_finite()))
        .and_then(|xs| <[f64; N]>::try_from(xs).ok())
        .ok_or_else(|| {
            ObstacleAvoid::option_error(format!("{key} precisa de {N} números finitos {shape}; recebeu {v}"))
        })
}

impl Env for ObstacleAvoid {
    fn id(&self) -> &str {
        ID
    }
    fn observation_space(&self) -> &Space {
        &self.observation_space
    }
    fn action_space(&self) -> &Space {
        &self.action_space
    }

    fn reset_into(&mut self, seed: Option<u64>, options: Option<&Value>, obs: &mut [f32]) -> Result<Info, EnvError> {
        if let Some(seed) = seed {
            self.rng = seeded(seed);
        }
        let pi = std::f64::consts::PI;
        let rng = &mut self.rng;
        let mut pose = Pose {
            x: rng.random_range(-2.0..2.0),
            y: rng.random_range(-2.0..2.0),
            theta: rng.random_range(-pi..pi),
        };
        let mut goal = [rng.random_range(3.0..7.0), rng.random_range(3.0..7.0)];
        if let Some(v) = options.and_then(|o| o.get("start")) {
            let [x, y, theta] = numbers::<3>(v, "start", "[x, y, theta]")?;
            pose = Pose {
                x,
                y,
                theta: wrap_angle(theta),
            };
        }
        if let Some(v) = options.and_then(|o| o.get("goal")) {
            goal = numbers::<2>(v, "goal", "[gx, gy]")?;
        }
        self.place_obstacles(pose, goal);
        if let Some(v) = options.and_then(|o| o.get("obstacles")) {
            let parsed: Option<Vec<Obstacle>> = v.as_array().and_then(|a| a.iter().map(Obstacle::from_json).collect());
            self.obstacles = parsed.ok_or_else(|| {
                Self::option_error(format!(
                    "obstacles precisa ser uma lista de {{\"type\": \"circle\", \"x\", \"y\", \"r\"}} ou \
                     {{\"type\": \"box\", \"x\", \"y\", \"w\", \"h\"}}; recebeu {v}"
                ))
            })?;
        }
        self.pose = Some(pose);
        self.goal = goal;
        self.last_action = [0.0; 2];
        self.path_length = 0.0;
        self.prev_distance = pose.distance_to(goal);
        let mut ranges = std::mem::take(&mut self.ranges);
        lidar_scan(pose, &self.obstacles, self.n_rays, &mut ranges);
        self.ranges = ranges;
        self.write_obs(obs);
        Ok(Info {
            is_success: Some(false),
            distance: Some(self.prev_distance),
            collision: Some(false),
            path_length: Some(0.0),
        })
    }

    fn step_into(&mut self, action: Action<'_>, obs: &mut [f32]) -> Result<Transition, EnvError> {
        let a = match action {
            Action::Box(a) if a.len() == 2 && a.iter().all(|v| v.is_finite()) => a,
            _ => return Err(invalid_action(ID, action, &self.action_space)),
        };
        let pose = self.pose.ok_or_else(|| EnvError::NotReset(ID.into()))?;
        let clip = |v: f32| f64::from(v).clamp(-1.0, 1.0);
        let (a0, a1) = (clip(a[0]), clip(a[1]));
        let next = pose.step(a0, a1);
        self.path_length += (next.x - pose.x).hypot(next.y - pose.y);
        self.pose = Some(next);
        self.last_action = [a0, a1];
        let mut ranges = std::mem::take(&mut self.ranges);
        lidar_scan(next, &self.obstacles, self.n_rays, &mut ranges);
        self.ranges = ranges;

        let d = next.distance_to(self.goal);
        let c = clearance(next, &self.obstacles);
        let collision = c <= 0.0;
        let success = !collision && d < GOAL_RADIUS;
        let mut reward = PROGRESS_GAIN * (self.prev_distance - d) - TIME_PENALTY;
        reward -= NEAR_PENALTY * (1.0 - c / NEAR_CLEARANCE).clamp(0.0, 1.0);
        if success {
            reward += SUCCESS_BONUS;
        } else if collision {
            reward -= COLLISION_PENALTY;
        }
        self.prev_distance = d;
        self.write_obs(obs);
        Ok(Transition {
            reward,
            terminated: success || collision,
            truncated: false,
            info: Info {
                is_success: Some(success),
                distance: Some(d),
                collision: Some(collision),
                path_length: Some(self.path_length),
            },
        })
    }

    fn layout(&self) -> EnvLayout {
        let space = &self.observation_space;
        let n = self.n_rays;
        let inc = 360.0 / n as f64;
        let rays = components(
            space,
            0,
            (0..n).map(|i| {
                let angle = -180.0 + i as f64 * inc;
                item(
                    &format!("p{i}"),
                    &format!("raio {i} ({}°)", pt((angle * 10.0).round() / 10.0)),
                    None,
                    Reading::Ray,
                )
            }),
        );
        // nearness(r) is 1 up to this range.
        let near = NEARNESS_GAIN - NEARNESS_OFFSET;
        let limits = vec![
            Limit {
                name: "range_max",
                value: RANGE_MAX,
                unit: "m",
                label: format!("alcance do LIDAR: nada até {} m lê {} m", pt(RANGE_MAX), pt(RANGE_MAX)),
            },
            Limit {
                name: "min_obstacles",
                value: MIN_OBSTACLES as f64,
                unit: "",
                label: format!("cada episódio sorteia de {MIN_OBSTACLES} a {MAX_OBSTACLES} obstáculos"),
            },
            Limit {
                name: "max_obstacles",
                value: MAX_OBSTACLES as f64,
                unit: "",
                label: format!("cada episódio sorteia de {MIN_OBSTACLES} a {MAX_OBSTACLES} obstáculos"),
            },
            Limit {
                name: "robot_radius",
                value: ROBOT_RADIUS,
                unit: "m",
                label: format!("o robô é um disco de {} m de raio", pt(ROBOT_RADIUS)),
            },
        ];
        let observation = vec![
            Group {
                title: format!(
                    "LIDAR: {n} raios em 360°, como proximidade min(1, {} / (r + {}))",
                    pt(NEARNESS_GAIN),
                    pt(NEARNESS_OFFSET)
                ),
                note: Some(format!(
                    "r é a distância medida pelo raio, em metros. A proximidade é 1 com um obstáculo a até {} m \
                         do centro do robô ({} m da borda) e cai para {} quando nada aparece até {} m. O raio 0 \
                         aponta para trás, o raio {} para a frente, no sentido anti-horário.",
                    pt(near),
                    pt(near - ROBOT_RADIUS),
                    pt((nearness(RANGE_MAX) * 1000.0).round() / 1000.0),
                    pt(RANGE_MAX),
                    n / 2
                )),
                components: rays,
            },
            egocentric_goal(space, n),
            Group {
                title: "Última ação aplicada (0 depois do reset)".into(),
                note: None,
                components: components(
                    space,
                    n + 3,
                    [
                        item(
                            &format!("v/{}", pt(MAX_LINEAR)),
                            &format!("velocidade linear ÷ {} m/s", pt(MAX_LINEAR)),
                            None,
                            Reading::Plain,
                        ),
                        item(
                            &format!("ω/{}", pt(MAX_ANGULAR)),
                            &format!("velocidade angular ÷ {} rad/s", pt(MAX_ANGULAR)),
                            None,
                            Reading::Plain,
                        ),
                    ],
                ),
            },
        ];
        robot_layout(observation, &self.action_space, limits)
    }

    fn end_reason(&self) -> Option<String> {
        let pose = self.pose?;
        let wall = (ARENA - pose.x.abs()).min(ARENA - pose.y.abs()) - ROBOT_RADIUS;
        if clearance(pose, &self.obstacles) <= 0.0 {
            Some(if wall <= 0.0 {
                "colisão: o robô bateu na parede da arena".to_string()
            } else {
                "colisão: o robô bateu num obstáculo".to_string()
            })
        } else if pose.distance_to(self.goal) < GOAL_RADIUS {
            Some(format!("objetivo alcançado (a menos de {} m)", pt(GOAL_RADIUS)))
        } else {
            None
        }
    }

    fn render_state(&self) -> Value {
        let Some(p) = self.pose else { return Value::Null };
        json!({
            "x": p.x, "y": p.y, "theta": p.theta, "goal": [self.goal[0], self.goal[1]],
            "goal_radius": GOAL_RADIUS, "arena": ARENA, "robot_radius": ROBOT_RADIUS,
            "obstacles": self.obstacles.iter().map(|o| o.to_json()).collect::<Vec<_>>(),
            "lidar": {
                "angle_min": -std::f64::consts::PI,
                "angle_increment": std::f64::consts::TAU / self.n_rays as f64,
                "range_min": RANGE_MIN,
                "range_max": RANGE_MAX,
                "ranges": self.ranges,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::env::check::check_env;
    use crate::rl::env::{make, MakeOptions};

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    fn at(x: f64, y: f64, theta: f64) -> Pose {
        Pose { x, y, theta }
    }

    #[test]
    fn lidar_hits_circles_boxes_and_walls_at_known_distances() {
        let n = 16;
        let mut r = Vec::new();
        // Ray N/2 looks ahead (+x): a circle of radius 1 centred 3 m ahead is hit at 2 m.
        let circle = Obstacle::Circle { x: 3.0, y: 0.0, r: 1.0 };
        lidar_scan(at(0.0, 0.0, 0.0), &[circle], n, &mut r);
        assert!(close(r[8], 2.0), "{r:?}");
        // Behind (ray 0, angle -π) nothing within 5 m: max range.
        assert!(close(r[0], RANGE_MAX));
        // Facing +y, the same circle is now to the right, ray N/2 - N/4 = 4 (angle -π/2).
        lidar_scan(at(0.0, 0.0, std::f64::consts::FRAC_PI_2), &[circle], n, &mut r);
        assert!(close(r[4], 2.0), "{r:?}");
        assert!(close(r[8], RANGE_MAX));
        // A 2 × 2 box centred at (0, 4): its bottom face at y = 3 is 3 m to the left (ray 12).
        let b = Obstacle::Box {
            x: 0.0,
            y: 4.0,
            w: 2.0,
            h: 2.0,
        };
        lidar_scan(at(0.0, 0.0, 0.0), &[b], n, &mut r);
        assert!(close(r[12], 3.0), "{r:?}");
        // Diagonal ray (45°, index 10) enters the box at its corner (1, 3)? No: at y = 3, x = 3 > 1;
        // it misses, and reads max range.
        assert!(close(r[10], RANGE_MAX), "{r:?}");
        // Walls: 1 m from the +x wall, facing it; 3 m from the +y wall on the left.
        lidar_scan(at(9.0, 7.0, 0.0), &[], n, &mut r);
        assert!(close(r[8], 1.0) && close(r[12], 3.0), "{r:?}");
        // Closer than range_min reads range_min.
        lidar_scan(at(9.95, 0.0, 0.0), &[], n, &mut r);
        assert!(close(r[8], RANGE_MIN));
        // Empty arena centre: everything at max range.
        lidar_scan(at(0.0, 0.0, 1.0), &[], n, &mut r);
        assert!(r.iter().all(|v| close(*v, RANGE_MAX)));
    }

    #[test]
    fn ray_geometry_edge_cases() {
        let c = Obstacle::Circle { x: 0.0, y: 0.0, r: 1.0 };
        assert_eq!(c.ray(0.0, 0.0, 1.0, 0.0), Some(0.0));
        assert_eq!(c.ray(2.0, 0.0, 1.0, 0.0), None);
        assert!(close(c.ray(-3.0, 0.5, 1.0, 0.0).unwrap(), 3.0 - 0.75f64.sqrt()));
        let b = Obstacle::Box {
            x: 0.0,
            y: 0.0,
            w: 2.0,
            h: 1.0,
        };
        assert!(close(b.ray(-4.0, 0.0, 1.0, 0.0).unwrap(), 3.0));
        assert_eq!(b.ray(-4.0, 2.0, 1.0, 0.0), None);
        assert_eq!(b.ray(2.0, 0.0, 1.0, 0.0), None);
        assert!(close(b.distance(3.0, 0.0), 2.0) && close(b.distance(0.0, 0.0), 0.0));
    }

    #[test]
    fn passes_check_env() {
        let report = check_env(&mut make(ID, &MakeOptions::default()).unwrap());
        assert!(report.is_ok(), "{}", report.to_text());
        assert!(report.warnings.is_empty(), "{}", report.to_text());
    }

    #[test]
    fn seeded_resets_are_deterministic_and_obstacles_clear_start_and_goal() {
        let mut env = ObstacleAvoid::default();
        let (a, _) = env.reset(Some(3), None).unwrap();
        let s = env.render_state();
        env.step(Action::Box(&[1.0, 0.2])).unwrap();
        let (b, _) = env.reset(Some(3), None).unwrap();
        assert_eq!(a, b);
        assert_eq!(s, env.render_state());
        assert_ne!(env.reset(Some(4), None).unwrap().0, a);
        for seed in 0..300 {
            let (obs, _) = env.reset(Some(seed), None).unwrap();
            assert!(env.observation_space().contains_values(&obs));
            let (p, g) = env.state().unwrap();
            let n = env.obstacles().len();
            assert!(n <= MAX_OBSTACLES, "seed {seed}: {n}");
            // The observation's first N values are the scan's ranges encoded as nearness.
            for (o, r) in obs.iter().zip(env.ranges()) {
                assert!((f64::from(*o) - nearness(*r)).abs() < 1e-6);
            }
            for o in env.obstacles() {
                assert!(o.distance(p.x, p.y) >= CLEAR_MARGIN && o.distance(g[0], g[1]) >= CLEAR_MARGIN);
            }
        }
    }

    #[test]
    fn collision_and_success_terminate() {
        let mut env = make(ID, &MakeOptions::default()).unwrap();
        // A circle whose edge is 0.21 m ahead of the robot's edge: 5 full-speed steps (0.25 m) hit it.
        let opts = json!({"start": [0.0, 0.0, 0.0], "goal": [5.0, 5.0],
            "obstacles": [{"type": "circle", "x": 1.0, "y": 0.0, "r": 0.59}]});
        env.reset(None, Some(&opts)).unwrap();
        let mut last = None;
        for _ in 0..5 {
            let s = env.step(Action::Box(&[1.0, 0.0])).unwrap();
            if s.terminated {
                last = Some(s);
                break;
            }
        }
        let s = last.expect("collided");
        assert_eq!(s.info.collision, Some(true));
        assert_eq!(s.info.is_success, Some(false));
        assert!(s.reward < -9.0, "{}", s.reward);
        // The goal 0.32 m ahead: one step of 0.05 m reaches it.
        let opts = json!({"start": [0.0, 0.0, 0.0], "goal": [0.32, 0.0], "obstacles": []});
        env.reset(None, Some(&opts)).unwrap();
        let s = env.step(Action::Box(&[1.0, 0.0])).unwrap();
        assert!(s.terminated && s.info.is_success == Some(true) && s.info.collision == Some(false));
        assert!(close(s.info.path_length.unwrap(), 0.05));
        assert!(s.reward > 9.0);
        // Driving into the wall is a collision too.
        let opts = json!({"start": [9.76, 0.0, 0.0], "goal": [0.0, 0.0], "obstacles": []});
        env.reset(None, Some(&opts)).unwrap();
        let s = env.step(Action::Box(&[1.0, 0.0])).unwrap();
        assert!(s.terminated && s.info.collision == Some(true));
        // And the registry truncates at 400 steps when turning in place.
        env.reset(Some(0), None).unwrap();
        for t in 1..=400 {
            let s = env.step(Action::Box(&[0.0, 1.0])).unwrap();
            assert_eq!((s.terminated, s.truncated), (false, t == 400));
        }
    }
}
