//! `CartPole-v1`, reproduced from Gymnasium 1.x `classic_control/cartpole.py`.
//!
//! A pole is attached by an unactuated joint to a cart moving on a frictionless track. The pole
//! starts upright and the goal is to keep it up by pushing the cart left or right.
//!
//! - **Action space** `Discrete(2)`: 0 pushes the cart left, 1 right, with a fixed force of 10 N.
//! - **Observation space** `Box(4)` of `f32`: cart position `x` (−4.8..4.8 m), cart velocity
//!   (unbounded), pole angle `θ` (−0.418..0.418 rad, about ±24°), pole angular velocity (unbounded).
//!   The internal state is `f64`; the observation is that state cast to `f32`.
//! - **Reward** 1.0 for every step, the terminating one included. Steps taken after termination
//!   (without a reset) return 0.0, where Gymnasium also logs a warning. With the option
//!   `sutton_barto_reward`, 0.0 per step and −1.0 on termination instead.
//! - **Start** every state variable uniform in (−0.05, 0.05), drawn from the env's own seeded RNG;
//!   reset options `low`/`high` change those bounds (as Gymnasium's), and `init_state`
//!   `[x, x_dot, theta, theta_dot]` sets the state exactly.
//! - **Termination** when |θ| > 12° (0.2095 rad) or |x| > 2.4 m.
//! - **Truncation** at 500 steps, by the [`super::TimeLimit`] wrapper the registry adds (v0 used 200).
//! - **Dynamics** explicit Euler with τ = 0.02 s, in Gymnasium's order: accelerations from the
//!   current state, then `x += τ·ẋ; ẋ += τ·ẍ; θ += τ·θ̇; θ̇ += τ·θ̈`. The option
//!   `kinematics_integrator: "semi-implicit euler"` updates velocities first.

use rand::Rng;
use serde_json::{json, Value};

use super::layout::{components, item, pt, ActionLayout, EnvLayout, Group, Limit, Reading, View};
use super::{invalid_action, Env, EnvError, Info, Transition};
use crate::rl::rng::{from_entropy, seeded, EnvRng};
use crate::rl::space::{Action, Space};

const GRAVITY: f64 = 9.8;
const MASSCART: f64 = 1.0;
const MASSPOLE: f64 = 0.1;
const TOTAL_MASS: f64 = MASSPOLE + MASSCART;
/// Half the pole's length, in metres.
const LENGTH: f64 = 0.5;
const POLEMASS_LENGTH: f64 = MASSPOLE * LENGTH;
const FORCE_MAG: f64 = 10.0;
/// Seconds between state updates.
const TAU: f64 = 0.02;
const THETA_THRESHOLD_RADIANS: f64 = 12.0 * 2.0 * std::f64::consts::PI / 360.0;
const X_THRESHOLD: f64 = 2.4;

pub struct CartPole {
    state: Option<[f64; 4]>,
    rng: EnvRng,
    steps_beyond_terminated: Option<u32>,
    semi_implicit: bool,
    sutton_barto_reward: bool,
    observation_space: Space,
    action_space: Space,
}

impl Default for CartPole {
    fn default() -> Self {
        Self::new()
    }
}

impl CartPole {
    pub fn new() -> Self {
        let high = vec![
            (X_THRESHOLD * 2.0) as f32,
            f32::MAX,
            (THETA_THRESHOLD_RADIANS * 2.0) as f32,
            f32::MAX,
        ];
        let low = high.iter().map(|h| -h).collect();
        Self {
            state: None,
            rng: from_entropy(),
            steps_beyond_terminated: None,
            semi_implicit: false,
            sutton_barto_reward: false,
            observation_space: Space::vector_box(low, high),
            action_space: Space::Discrete { n: 2 },
        }
    }

    /// Builds from registry keyword arguments: `sutton_barto_reward` (bool) and
    /// `kinematics_integrator` (`"euler"`, the default, or `"semi-implicit euler"`).
    pub fn from_kwargs(kwargs: &serde_json::Map<String, Value>) -> Result<Self, EnvError> {
        let mut env = Self::new();
        for (key, value) in kwargs {
            match (key.as_str(), value) {
                ("sutton_barto_reward", Value::Bool(b)) => env.sutton_barto_reward = *b,
                ("kinematics_integrator", Value::String(s)) if s == "euler" => {}
                ("kinematics_integrator", Value::String(s)) if s == "semi-implicit euler" => env.semi_implicit = true,
                _ => {
                    return Err(option_error(format!(
                        "{key} = {value} não é aceito; use sutton_barto_reward (true/false) ou \
                         kinematics_integrator (\"euler\" ou \"semi-implicit euler\")"
                    )))
                }
            }
        }
        Ok(env)
    }

    /// The internal `f64` state `[x, x_dot, theta, theta_dot]`, if reset.
    pub fn state(&self) -> Option<[f64; 4]> {
        self.state
    }

    fn write_obs(&self, obs: &mut [f32]) {
        super::write_obs(obs, self.state.expect("state set by reset"));
    }
}

fn option_error(message: String) -> EnvError {
    EnvError::InvalidOption {
        env: "CartPole-v1".into(),
        message,
    }
}

/// Reads reset options: `init_state` (exact state) or `low`/`high` (uniform bounds).
fn initial_state(rng: &mut EnvRng, options: Option<&Value>) -> Result<[f64; 4], EnvError> {
    let get = |key: &str| options.and_then(|o| o.get(key));
    if let Some(v) = get("init_state") {
        let values: Option<Vec<f64>> = v
            .as_array()
            .map(|a| a.iter().map(Value::as_f64).collect::<Option<Vec<_>>>())
            .unwrap_or(None);
        return match values.as_deref() {
            Some(&[a, b, c, d]) if [a, b, c, d].iter().all(|x| x.is_finite()) => Ok([a, b, c, d]),
            _ => Err(option_error(format!(
                "init_state precisa de 4 números finitos [x, x_dot, theta, theta_dot]; recebeu {v}"
            ))),
        };
    }
    let bound = |key: &str, default: f64| -> Result<f64, EnvError> {
        match get(key) {
            None => Ok(default),
            Some(v) => v
                .as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| option_error(format!("{key} precisa ser um número; recebeu {v}"))),
        }
    };
    let (low, high) = (bound("low", -0.05)?, bound("high", 0.05)?);
    if low > high {
        return Err(option_error(format!("low = {low} é maior que high = {high}")));
    }
    let mut s = [0.0; 4];
    for v in &mut s {
        *v = if low == high { low } else { rng.random_range(low..high) };
    }
    Ok(s)
}

impl Env for CartPole {
    fn id(&self) -> &str {
        "CartPole-v1"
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
        self.state = Some(initial_state(&mut self.rng, options)?);
        self.steps_beyond_terminated = None;
        self.write_obs(obs);
        Ok(Info::default())
    }

    fn step_into(&mut self, action: Action<'_>, obs: &mut [f32]) -> Result<Transition, EnvError> {
        let push_right = match action {
            Action::Discrete(a @ 0..=1) => a == 1,
            _ => return Err(invalid_action(self.id(), action, &self.action_space)),
        };
        let [mut x, mut x_dot, mut theta, mut theta_dot] =
            self.state.ok_or_else(|| EnvError::NotReset(self.id().into()))?;

        let force = if push_right { FORCE_MAG } else { -FORCE_MAG };
        let costheta = theta.cos();
        let sintheta = theta.sin();
        let temp = (force + POLEMASS_LENGTH * (theta_dot * theta_dot) * sintheta) / TOTAL_MASS;
        let thetaacc = (GRAVITY * sintheta - costheta * temp)
            / (LENGTH * (4.0 / 3.0 - MASSPOLE * (costheta * costheta) / TOTAL_MASS));
        let xacc = temp - POLEMASS_LENGTH * thetaacc * costheta / TOTAL_MASS;

        if self.semi_implicit {
            x_dot += TAU * xacc;
            x += TAU * x_dot;
            theta_dot += TAU * thetaacc;
            theta += TAU * theta_dot;
        } else {
            x += TAU * x_dot;
            x_dot += TAU * xacc;
            theta += TAU * theta_dot;
            theta_dot += TAU * thetaacc;
        }
        self.state = Some([x, x_dot, theta, theta_dot]);

        // Written as Gymnasium writes it, so that a NaN state does not terminate there either.
        #[allow(clippy::manual_range_contains)]
        let terminated =
            x < -X_THRESHOLD || x > X_THRESHOLD || theta < -THETA_THRESHOLD_RADIANS || theta > THETA_THRESHOLD_RADIANS;

        let reward = match (terminated, self.steps_beyond_terminated) {
            (false, _) => {
                if self.sutton_barto_reward {
                    0.0
                } else {
                    1.0
                }
            }
            (true, None) => {
                self.steps_beyond_terminated = Some(0);
                if self.sutton_barto_reward {
                    -1.0
                } else {
                    1.0
                }
            }
            (true, Some(n)) => {
                self.steps_beyond_terminated = Some(n + 1);
                if self.sutton_barto_reward {
                    -1.0
                } else {
                    0.0
                }
            }
        };
        self.write_obs(obs);
        Ok(Transition {
            reward,
            terminated,
            truncated: false,
            info: Info::default(),
        })
    }

    fn render_state(&self) -> Value {
        match self.state {
            Some([x, _, theta, _]) => json!({ "x": x, "theta": theta }),
            None => Value::Null,
        }
    }

    fn layout(&self) -> EnvLayout {
        let space = &self.observation_space;
        EnvLayout {
            observation: vec![Group {
                title: "Carrinho e haste".into(),
                note: None,
                components: components(
                    space,
                    0,
                    [
                        item("x", "posição do carrinho", Some("m"), Reading::Plain),
                        item("ẋ", "velocidade do carrinho", Some("m/s"), Reading::Plain),
                        item(
                            "θ",
                            "ângulo da haste (positivo: inclinada para a direita)",
                            Some("rad"),
                            Reading::Angle,
                        ),
                        item("θ̇", "velocidade angular da haste", Some("rad/s"), Reading::Plain),
                    ],
                ),
            }],
            action: ActionLayout::Discrete {
                choices: vec![
                    format!("empurrar o carrinho para a esquerda, com {} N", pt(FORCE_MAG)),
                    format!("empurrar o carrinho para a direita, com {} N", pt(FORCE_MAG)),
                ],
            },
            dt: TAU,
            view: View::Cartpole,
            limits: vec![
                Limit {
                    name: "x_threshold",
                    value: X_THRESHOLD,
                    unit: "m",
                    label: format!(
                        "o episódio termina com o carrinho a mais de {} m do centro",
                        pt(X_THRESHOLD)
                    ),
                },
                Limit {
                    name: "theta_threshold",
                    value: THETA_THRESHOLD_RADIANS,
                    unit: "rad",
                    label: format!(
                        "o episódio termina com a haste a mais de {}° da vertical",
                        pt(THETA_THRESHOLD_RADIANS.to_degrees().round())
                    ),
                },
            ],
        }
    }

    fn end_reason(&self) -> Option<String> {
        let [x, _, theta, _] = self.state?;
        if x.abs() > X_THRESHOLD {
            Some(format!("o carrinho saiu da pista (|x| > {} m)", pt(X_THRESHOLD)))
        } else if theta.abs() > THETA_THRESHOLD_RADIANS {
            Some(format!(
                "a haste caiu (|θ| > {}°)",
                pt(THETA_THRESHOLD_RADIANS.to_degrees().round())
            ))
        } else {
            None
        }
    }
}
