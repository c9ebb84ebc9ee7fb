//! The registry: `make("CartPole-v1", &options)` builds an env by id, wrapped in its
//! [`TimeLimit`], as Gymnasium's `gym.make` does.

use serde::Serialize;
use serde_json::{Map, Value};

use super::{CartPole, Env, EnvError, ObstacleAvoid, ReachGoalV0, ReachGoalV1, TimeLimit};
use crate::rl::script::{self, ScriptSource};

/// Builds an env from its keyword arguments.
type BuildFn = fn(&Map<String, Value>) -> Result<Box<dyn Env>, EnvError>;

/// What the registry knows of an env before building it.
#[derive(Clone, Debug, Serialize)]
pub struct EnvSpec {
    pub id: &'static str,
    /// One paragraph, in Portuguese, for the playground's env picker.
    pub description: &'static str,
    pub max_episode_steps: u32,
    /// The mean return at which the env counts as solved, where one is defined.
    pub reward_threshold: Option<f64>,
    #[serde(skip)]
    build: BuildFn,
}

/// Options for [`make`]: Gymnasium's `max_episode_steps` override, env keyword arguments, and a
/// student's script, which is the env when present (its id is the script's).
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
#[serde(default)]
pub struct MakeOptions {
    pub max_episode_steps: Option<u32>,
    pub kwargs: Map<String, Value>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub script: Option<ScriptSource>,
}

impl MakeOptions {
    /// The options that build `script`.
    pub fn script(script: ScriptSource) -> MakeOptions {
        MakeOptions {
            script: Some(script),
            ..MakeOptions::default()
        }
    }
}

fn boxed<E: Env + 'static>(env: Result<E, EnvError>) -> Result<Box<dyn Env>, EnvError> {
    env.map(|e| Box::new(e) as Box<dyn Env>)
}

static REGISTRY: &[EnvSpec] = &[
    EnvSpec {
        id: "CartPole-v1",
        description: "Equilibrar uma haste sobre um carrinho empurrando-o para a esquerda ou para a \
                  direita. O ambiente clássico do Gymnasium, reproduzido exatamente: +1 por passo \
                  com a haste de pé, até 500 passos.",
        max_episode_steps: 500,
        reward_threshold: Some(475.0),
        build: |kw| boxed(CartPole::from_kwargs(kw)),
    },
    EnvSpec {
        id: "ReachGoal-v0",
        description: "O robô do curso (RoboAlcancaObjetivo, Parte 3.2), reproduzido fielmente: um \
                  robô diferencial precisa chegar a um ponto do plano. Observa [x, y, θ, x do \
                  objetivo, y do objetivo]; recompensa -distância - 0,1 por passo, +100 ao chegar \
                  (a menos de 0,3 m), -50 ao sair da arena, até 200 passos. Com as configurações \
                  do curso, o PPO não aprende: 0 % de sucesso.",
        max_episode_steps: super::reach_goal::MAX_EPISODE_STEPS,
        reward_threshold: None,
        build: |kw| boxed(ReachGoalV0::from_kwargs(kw)),
    },
    EnvSpec {
        id: "ReachGoal-v1",
        description: "O mesmo robô, arena e objetivos do ReachGoal-v0, redesenhado para que o PPO \
                  aprenda: observa a distância ao objetivo e o erro de direção (cosseno e seno), \
                  e ganha a distância percorrida em direção ao objetivo a cada passo, +10 ao \
                  chegar e -10 ao sair da arena. O PPO passa de 94\u{a0}% de sucesso.",
        max_episode_steps: super::reach_goal::MAX_EPISODE_STEPS,
        reward_threshold: None,
        build: |kw| boxed(ReachGoalV1::from_kwargs(kw)),
    },
    EnvSpec {
        id: "ObstacleAvoid-v0",
        description: "O miniprojeto do curso: o mesmo robô diferencial precisa chegar ao objetivo \
                  desviando de 8 a 12 obstáculos aleatórios (círculos e caixas) entre a partida e o \
                  objetivo. Observa um LIDAR simulado de 16 raios em 360° (até 5 m, na ordem do \
                  LaserScan.ranges do ROS), o objetivo no referencial do robô e as velocidades; \
                  ganha o progresso em direção ao objetivo, +10 ao chegar, -10 ao colidir, com \
                  pequenas penalidades por tempo e por passar perto dos obstáculos; até 400 passos.",
        max_episode_steps: super::obstacle_avoid::MAX_EPISODE_STEPS,
        reward_threshold: None,
        build: |kw| boxed(ObstacleAvoid::from_kwargs(kw)),
    },
];

/// Every registered env, in the order the playground lists them.
pub fn registry() -> &'static [EnvSpec] {
    REGISTRY
}

/// The spec of `id`, or an error listing the ids that exist.
pub fn spec(id: &str) -> Result<&'static EnvSpec, EnvError> {
    REGISTRY.iter().find(|s| s.id == id).ok_or_else(|| {
        let ids: Vec<_> = REGISTRY.iter().map(|s| s.id).collect();
        EnvError::UnknownEnv(id.to_string(), ids.join(", "))
    })
}

/// Builds a student's script env somewhere other than this process (see `crate::sandbox`).
type ScriptHost = fn(&str, &ScriptSource) -> Result<Box<dyn Env>, EnvError>;

static SCRIPT_HOST: std::sync::OnceLock<ScriptHost> = std::sync::OnceLock::new();

/// From now on, [`make`] builds script envs with `host` instead of in this process. The first
/// call wins.
pub fn set_script_host(host: ScriptHost) {
    let _ = SCRIPT_HOST.set(host);
}

/// Builds the env `id` inside a [`TimeLimit`] of its registered length (or the override).
pub fn make(id: &str, options: &MakeOptions) -> Result<Box<dyn Env>, EnvError> {
    if let Some(source) = &options.script {
        if source.env_id != id {
            return Err(EnvError::InvalidOption {
                env: id.to_string(),
                message: format!("o código enviado é do ambiente {}", source.env_id),
            });
        }
        return match SCRIPT_HOST.get() {
            Some(host) => host(id, source),
            None => script::make_env(source),
        };
    }
    let spec = spec(id)?;
    let inner = (spec.build)(&options.kwargs)?;
    let steps = options.max_episode_steps.unwrap_or(spec.max_episode_steps);
    if steps == 0 {
        return Err(EnvError::InvalidOption {
            env: id.to_string(),
            message: "max_episode_steps precisa ser pelo menos 1".into(),
        });
    }
    Ok(Box::new(TimeLimit::new(inner, steps)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::env::layout::pt;
    use crate::rl::env::{obstacle_avoid as oa, reach_goal as rg};

    /// The descriptions are prose a student reads: every number they quote is the env's own.
    #[test]
    fn descriptions_quote_the_constants() {
        let text = |id: &str| {
            spec(id)
                .unwrap()
                .description
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ")
        };
        let quotes = [
            (
                "CartPole-v1",
                format!("até {} passos", spec("CartPole-v1").unwrap().max_episode_steps),
            ),
            ("ReachGoal-v0", format!("a menos de {} m", pt(rg::GOAL_RADIUS))),
            ("ReachGoal-v0", format!("até {} passos", rg::MAX_EPISODE_STEPS)),
            (
                "ObstacleAvoid-v0",
                format!("de {} a {} obstáculos", oa::MIN_OBSTACLES, oa::MAX_OBSTACLES),
            ),
            ("ObstacleAvoid-v0", format!("{} raios em 360°", oa::DEFAULT_RAYS)),
            ("ObstacleAvoid-v0", format!("até {} m", pt(oa::RANGE_MAX))),
            ("ObstacleAvoid-v0", format!("até {} passos", oa::MAX_EPISODE_STEPS)),
        ];
        for (id, quote) in quotes {
            assert!(
                text(id).contains(&quote),
                "{id}'s description should say \"{quote}\": {}",
                text(id)
            );
        }
    }
}
