//! PPO hyperparameters with SB3's names and defaults, their validation, and the presets.
//!
//! Defaults are SB3 2.x `PPO(...)`'s: `learning_rate=3e-4, n_steps=2048, batch_size=64,
//! n_epochs=10, gamma=0.99, gae_lambda=0.95, clip_range=0.2, clip_range_vf=None,
//! normalize_advantage=True, ent_coef=0.0, vf_coef=0.5, max_grad_norm=0.5, target_kl=None`, with
//! one env (`n_envs=1`) and seed 0.

use serde::{Deserialize, Serialize};
use serde_json::Value;

/// A value that may change over training, as SB3's schedules: a constant, or linear from an
/// initial value at the start to 0 at the end (rl-baselines3-zoo's `lin_<value>`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Schedule {
    Constant(f64),
    Linear { linear: f64 },
}

impl Schedule {
    /// The value at `progress_remaining` (1 at the start of training, 0 at the end; SB3's name).
    pub fn value(&self, progress_remaining: f64) -> f64 {
        match *self {
            Schedule::Constant(v) => v,
            Schedule::Linear { linear } => linear * progress_remaining,
        }
    }

    /// The value at the start of training.
    pub fn initial(&self) -> f64 {
        self.value(1.0)
    }
}

/// All PPO hyperparameters, named as in SB3.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Adam step size (default 3e-4), constant or linear.
    pub learning_rate: Schedule,
    /// Steps collected per env before each update (default 2048). The rollout holds
    /// `n_steps * n_envs` transitions.
    pub n_steps: usize,
    /// Minibatch size (default 64). Should divide `n_steps * n_envs`.
    pub batch_size: usize,
    /// Passes over the rollout per update (default 10).
    pub n_epochs: usize,
    /// Discount factor (default 0.99), in (0, 1].
    pub gamma: f64,
    /// GAE's λ (default 0.95), in [0, 1]: 0 is one-step TD, 1 is Monte Carlo.
    pub gae_lambda: f64,
    /// PPO's ε: the probability ratio is clipped to [1 − ε, 1 + ε] (default 0.2).
    pub clip_range: Schedule,
    /// Clip of the value update around the old value; `None` (the default) leaves it unclipped.
    pub clip_range_vf: Option<f64>,
    /// Normalise advantages per minibatch (default true).
    pub normalize_advantage: bool,
    /// Weight of the entropy bonus (default 0.0).
    pub ent_coef: f64,
    /// Weight of the value loss (default 0.5).
    pub vf_coef: f64,
    /// Global gradient-norm clip (default 0.5).
    pub max_grad_norm: f64,
    /// Stop an update early when the approximate KL passes 1.5 × this; `None` by default.
    pub target_kl: Option<f64>,
    /// Number of envs stepped together (default 1).
    pub n_envs: usize,
    /// Seed of every random draw: weights, actions, minibatches, env resets (default 0).
    pub seed: u64,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            learning_rate: Schedule::Constant(3e-4),
            n_steps: 2048,
            batch_size: 64,
            n_epochs: 10,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip_range: Schedule::Constant(0.2),
            clip_range_vf: None,
            normalize_advantage: true,
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            target_kl: None,
            n_envs: 1,
            seed: 0,
        }
    }
}

/// An invalid hyperparameter: which one, what it was, and what is allowed.
#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
#[error("{parameter} = {value} não é válido: {allowed}")]
pub struct ConfigError {
    pub parameter: String,
    pub value: String,
    pub allowed: String,
}

/// A legal but doubtful choice, e.g. a batch size that leaves a short last minibatch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConfigWarning {
    pub parameter: String,
    pub message: String,
}

/// One row of the hyperparameter table the playground shows: range and help text.
#[derive(Debug, Clone, Serialize)]
pub struct ParamHelp {
    pub name: &'static str,
    pub min: f64,
    /// `f64::INFINITY` (`null` in JSON) where there is no upper bound.
    pub max: f64,
    pub integer: bool,
    pub help: &'static str,
}

/// Most envs one job steps together.
pub const MAX_N_ENVS: usize = 256;

/// The hyperparameters a student can set, with their ranges and a pt-BR explanation.
pub const PARAMS: &[ParamHelp] = &[
    ParamHelp { name: "learning_rate", min: 1e-6, max: 1.0, integer: false,
        help: "Tamanho do passo do otimizador Adam. Padrão 3e-4; reduza (1e-4) se o treino ficar instável, aumente (1e-3) se estiver lento." },
    ParamHelp { name: "n_steps", min: 1.0, max: 1e6, integer: true,
        help: "Passos coletados em cada ambiente antes de cada atualização. O lote de coleta tem n_steps × n_envs transições." },
    ParamHelp { name: "batch_size", min: 1.0, max: 1e7, integer: true,
        help: "Tamanho de cada minibatch. Deve dividir n_steps × n_envs (o módulo diz \"múltiplo\", mas é o contrário)." },
    ParamHelp { name: "n_epochs", min: 1.0, max: 1000.0, integer: true,
        help: "Quantas vezes cada coleta é percorrida na atualização. Mais épocas = mais treino por dado, com risco de instabilidade." },
    ParamHelp { name: "gamma", min: 0.0, max: 1.0, integer: false,
        help: "Fator de desconto, em (0, 1]: quanto o agente valoriza recompensas futuras. Comum: 0.9 a 0.999." },
    ParamHelp { name: "gae_lambda", min: 0.0, max: 1.0, integer: false,
        help: "λ do GAE, em [0, 1]: equilibra viés (perto de 0) e variância (perto de 1) da vantagem." },
    ParamHelp { name: "clip_range", min: 0.0, max: 10.0, integer: false,
        help: "ε do PPO: a razão entre política nova e antiga fica em [1 − ε, 1 + ε]. Valor MENOR (0.1) deixa as atualizações mais conservadoras." },
    ParamHelp { name: "ent_coef", min: 0.0, max: 1.0, integer: false,
        help: "Peso do bônus de entropia: valores maiores incentivam exploração." },
    ParamHelp { name: "vf_coef", min: 0.0, max: 100.0, integer: false,
        help: "Peso da perda da função de valor na perda total." },
    ParamHelp { name: "max_grad_norm", min: 0.0, max: 1e6, integer: false,
        help: "Norma máxima do gradiente (corte global) a cada passo do otimizador." },
    ParamHelp { name: "n_envs", min: 1.0, max: MAX_N_ENVS as f64, integer: true,
        help: "Quantas cópias do ambiente rodam juntas; cada atualização usa n_steps × n_envs transições." },
    ParamHelp { name: "seed", min: 0.0, max: f64::INFINITY, integer: true,
        help: "Semente: a mesma semente reproduz o mesmo treino. Qualquer inteiro a partir de 0." },
];

fn err(parameter: &str, value: impl ToString, allowed: &str) -> ConfigError {
    ConfigError {
        parameter: parameter.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

fn check_schedule(name: &str, s: &Schedule, min_exclusive: f64, max: f64) -> Result<(), ConfigError> {
    let v = s.initial();
    if !v.is_finite() || v <= min_exclusive || v > max {
        return Err(err(
            name,
            v,
            &format!("precisa ser um número maior que {min_exclusive} e no máximo {max}"),
        ));
    }
    Ok(())
}

impl PpoConfig {
    /// Transitions per rollout: `n_steps * n_envs`.
    pub fn rollout_size(&self) -> usize {
        self.n_steps * self.n_envs
    }

    /// Checks every value; returns warnings for legal but doubtful ones.
    pub fn validate(&self) -> Result<Vec<ConfigWarning>, ConfigError> {
        check_schedule("learning_rate", &self.learning_rate, 0.0, 1.0)?;
        check_schedule("clip_range", &self.clip_range, 0.0, 10.0)?;
        for (name, v) in [
            ("n_steps", self.n_steps),
            ("batch_size", self.batch_size),
            ("n_epochs", self.n_epochs),
            ("n_envs", self.n_envs),
        ] {
            if v == 0 {
                return Err(err(name, v, "precisa ser um inteiro maior ou igual a 1"));
            }
        }
        if self.n_envs > MAX_N_ENVS {
            return Err(err(
                "n_envs",
                self.n_envs,
                &format!("precisa estar entre 1 e {MAX_N_ENVS}"),
            ));
        }
        if self.n_steps.checked_mul(self.n_envs).is_none_or(|n| n > 10_000_000) {
            return Err(err(
                "n_steps",
                self.n_steps,
                "n_steps × n_envs precisa caber na memória: no máximo 10.000.000 transições",
            ));
        }
        if self.batch_size > self.rollout_size() {
            return Err(err(
                "batch_size",
                self.batch_size,
                &format!(
                    "precisa ser no máximo n_steps × n_envs = {} × {} = {}",
                    self.n_steps,
                    self.n_envs,
                    self.rollout_size()
                ),
            ));
        }
        if !(self.gamma > 0.0 && self.gamma <= 1.0) {
            return Err(err("gamma", self.gamma, "precisa estar em (0, 1]"));
        }
        if !(0.0..=1.0).contains(&self.gae_lambda) {
            return Err(err("gae_lambda", self.gae_lambda, "precisa estar em [0, 1]"));
        }
        for (name, v) in [
            ("ent_coef", self.ent_coef),
            ("vf_coef", self.vf_coef),
            ("max_grad_norm", self.max_grad_norm),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(err(name, v, "precisa ser um número finito maior ou igual a 0"));
            }
        }
        for (name, v) in [("clip_range_vf", self.clip_range_vf), ("target_kl", self.target_kl)] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return Err(err(name, v, "precisa ser um número maior que 0, ou ausente"));
                }
            }
        }
        let mut warnings = Vec::new();
        if !self.rollout_size().is_multiple_of(self.batch_size) {
            warnings.push(ConfigWarning {
                parameter: "batch_size".into(),
                message: format!(
                    "batch_size = {} não divide n_steps × n_envs = {}: o último minibatch de cada \
                     época terá só {} transições. Escolha um divisor (por exemplo {}).",
                    self.batch_size,
                    self.rollout_size(),
                    self.rollout_size() % self.batch_size,
                    largest_divisor_at_most(self.rollout_size(), self.batch_size)
                ),
            });
        }
        if self.rollout_size() == 1 && self.normalize_advantage {
            warnings.push(ConfigWarning {
                parameter: "n_steps".into(),
                message: "com n_steps × n_envs = 1 a vantagem não pode ser normalizada.".into(),
            });
        }
        Ok(warnings)
    }

    /// Sets one hyperparameter from a JSON value (the API's and the CLI's form), by SB3 name.
    /// A schedule may be given as a number or as `{"linear": initial}`.
    pub fn set(&mut self, name: &str, value: &Value) -> Result<(), ConfigError> {
        let mut obj = serde_json::to_value(&*self).expect("config serialises");
        match obj.get_mut(name) {
            Some(slot) => *slot = value.clone(),
            None => {
                return Err(err(
                    name,
                    value,
                    &format!(
                        "hiperparâmetro desconhecido; os aceitos são: {}",
                        known_names().join(", ")
                    ),
                ))
            }
        }
        *self = serde_json::from_value(obj).map_err(|e| {
            let expected = PARAMS
                .iter()
                .find(|p| p.name == name)
                .map(|p| {
                    if p.integer {
                        "precisa ser um inteiro".to_string()
                    } else {
                        "precisa ser um número".to_string()
                    }
                })
                .unwrap_or_else(|| format!("tipo inesperado ({e})"));
            err(name, value, &expected)
        })?;
        Ok(())
    }
}

fn known_names() -> Vec<String> {
    match serde_json::to_value(PpoConfig::default()) {
        Ok(Value::Object(m)) => m.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

fn largest_divisor_at_most(n: usize, at_most: usize) -> usize {
    (1..=at_most.min(n)).rev().find(|d| n.is_multiple_of(*d)).unwrap_or(1)
}

/// Named sets of hyperparameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// The module's values: `learning_rate=3e-4, n_steps=2048, batch_size=64, n_epochs=10,
    /// gamma=0.99, gae_lambda=0.95, clip_range=0.2`, one env (SB3's defaults).
    Course,
    /// Values known to work well for the env (see [`preset`]).
    Tuned,
}

impl std::str::FromStr for Preset {
    type Err = ConfigError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "course" => Ok(Preset::Course),
            "tuned" => Ok(Preset::Tuned),
            _ => Err(err("preset", s, "use \"course\" ou \"tuned\"")),
        }
    }
}

/// Steps a quick `tuned` run of `env_id` takes to drive well (the lessons' "Treinar um agente
/// agora"): 50k for CartPole-v1 and ReachGoal-v1 (see [`preset`]), 200k for ObstacleAvoid-v0.
pub fn quick_timesteps(env_id: &str) -> u64 {
    match env_id {
        "ObstacleAvoid-v0" => 200_000,
        _ => 50_000,
    }
}

/// The hyperparameters of `preset` for `env_id`.
///
/// `tuned` for `CartPole-v1` is rl-baselines3-zoo's: 8 envs, `n_steps=32`, `batch_size=256`,
/// `gae_lambda=0.8`, `gamma=0.98`, `n_epochs=20`, `ent_coef=0`, learning rate linear from 1e-3,
/// clip range linear from 0.2.
///
/// `tuned` for `ReachGoal-v1` is the course's PPO with 8 envs, `n_steps=64`, `batch_size=128` and
/// `learning_rate=1e-3`: with SB3 it reached 95 % success on 1,000 evaluation episodes by 50k
/// steps on 3 of 3 seeds, about three times sooner than `course` (the figures are in the env's
/// docs). `ReachGoal-v0` has no `tuned`: no setting we tried makes PPO learn it (that is the
/// lesson), so it gets the course's values.
///
/// `tuned` for `ObstacleAvoid-v0` is ReachGoal-v1's with rollouts of 8 envs × 128 steps (its
/// episodes run to 400 steps), batches of 256, a longer horizon (`gamma=0.995`,
/// `gae_lambda=0.98`: a detour around a wall pays off only many steps later) and the learning rate
/// annealed (`lin_1e-3`). After 200k steps, on 1,000 evaluation episodes (seeds 1_000_000..),
/// success / collisions: seed 0 96.2 % / 0.3 %, 1 96.5 % / 0.1 %, 2 84.4 % / 0.2 %, 3 97.7 % /
/// 0.8 %, 4 98.3 % / 0.1 %, 5 99.1 % / 0.1 %, 6 92.6 % / 0.0 % (seeds 7–27: 82.5–99.1 %, ≤ 2.8 %);
/// `potential` gets 91.3 % / 0 %, `reactive` 38.1 % / 4.5 %, `random` 0 % / 1.5 %
/// (`bench/obstacle_avoid.sh`). On seeds 0–6 of the same env, the previous preset (constant 1e-3,
/// `gamma=0.99`, `gae_lambda=0.95`) gave 77–90 % success (mean 85 %), adding only the longer
/// horizon 81–98 % (mean 89 %); and with the env's old `r / range_max` LIDAR encoding this preset
/// gets 78–95 % but up to 11.5 % collisions. `n_epochs=5` (97 % mean on seeds 0–13) collapsed
/// on some of seeds 14–27 (12 %, 55 %); `clip_range=lin_0.2` and `gae_lambda=0.99` were less steady.
pub fn preset(preset: Preset, env_id: &str) -> PpoConfig {
    let course = PpoConfig::default();
    match (preset, env_id) {
        (Preset::Course, _) => course,
        (Preset::Tuned, "CartPole-v1") => PpoConfig {
            n_envs: 8,
            n_steps: 32,
            batch_size: 256,
            gae_lambda: 0.8,
            gamma: 0.98,
            n_epochs: 20,
            ent_coef: 0.0,
            learning_rate: Schedule::Linear { linear: 1e-3 },
            clip_range: Schedule::Linear { linear: 0.2 },
            ..course
        },
        (Preset::Tuned, "ReachGoal-v1") => PpoConfig {
            n_envs: 8,
            n_steps: 64,
            batch_size: 128,
            learning_rate: Schedule::Constant(1e-3),
            ..course
        },
        (Preset::Tuned, "ObstacleAvoid-v0") => PpoConfig {
            n_envs: 8,
            n_steps: 128,
            batch_size: 256,
            gamma: 0.995,
            gae_lambda: 0.98,
            learning_rate: Schedule::Linear { linear: 1e-3 },
            ..course
        },
        (Preset::Tuned, _) => course,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn defaults_and_presets_are_valid() {
        assert!(PpoConfig::default().validate().unwrap().is_empty());
        let tuned = preset(Preset::Tuned, "CartPole-v1");
        assert_eq!(tuned.rollout_size(), 256);
        assert!(tuned.validate().unwrap().is_empty());
        assert!((tuned.learning_rate.value(0.5) - 5e-4).abs() < 1e-12);
    }

    #[test]
    fn invalid_values_are_rejected_by_name() {
        let cases: Vec<(&str, Value)> = vec![
            ("n_steps", json!(0)),
            ("batch_size", json!(0)),
            ("batch_size", json!(4096)),
            ("n_epochs", json!(0)),
            ("n_envs", json!(0)),
            ("gamma", json!(0.0)),
            ("gamma", json!(1.5)),
            ("gae_lambda", json!(-0.1)),
            ("learning_rate", json!(-1e-3)),
            ("learning_rate", json!(0.0)),
            ("clip_range", json!(0.0)),
            ("ent_coef", json!(-0.01)),
            ("max_grad_norm", json!(-1.0)),
            ("target_kl", json!(0.0)),
        ];
        for (name, value) in cases {
            let mut c = PpoConfig::default();
            c.set(name, &value).unwrap();
            let e = c.validate().unwrap_err();
            assert_eq!(e.parameter, name, "{name} = {value}");
            assert!(!e.allowed.is_empty());
        }
        // NaN cannot come through JSON; it can through the library.
        let c = PpoConfig {
            gamma: f64::NAN,
            ..Default::default()
        };
        assert_eq!(c.validate().unwrap_err().parameter, "gamma");
        let c = PpoConfig {
            learning_rate: Schedule::Constant(f64::NAN),
            ..Default::default()
        };
        assert_eq!(c.validate().unwrap_err().parameter, "learning_rate");
    }

    #[test]
    fn wrong_types_and_unknown_names_name_the_parameter() {
        let mut c = PpoConfig::default();
        let e = c.set("n_steps", &json!(-5)).unwrap_err();
        assert_eq!(e.parameter, "n_steps");
        let e = c.set("n_steps", &json!("muitos")).unwrap_err();
        assert_eq!(e.parameter, "n_steps");
        let e = c.set("learnig_rate", &json!(0.1)).unwrap_err();
        assert!(e.allowed.contains("learning_rate"));
        c.set("learning_rate", &json!({"linear": 0.001})).unwrap();
        assert_eq!(c.learning_rate, Schedule::Linear { linear: 0.001 });
    }

    #[test]
    fn non_dividing_batch_size_is_a_warning() {
        let c = PpoConfig {
            batch_size: 100,
            ..Default::default()
        };
        let w = c.validate().unwrap();
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].parameter, "batch_size");
        assert!(w[0].message.contains("2048"));
    }
}
