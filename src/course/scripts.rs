//! Students' scripts in the course: the env ids their versions train as (`meu/<name>-v<version>`,
//! which the grader and the server's routes share), and the starting points of the script editor
//! (lesson 03 and lesson 06's reward section): the module's 3.1 template, its 3.2
//! `RoboAlcancaObjetivo` (seeded through `self.np_random`), and ReachGoal-v0's observation and
//! reward over the robot. The files live in `lessons/scripts/`.

use serde::Serialize;

use crate::rl::script::ScriptKind;

/// The namespace of students' env ids: each student sees only their own.
pub const NAMESPACE: &str = "meu/";
/// The env id of version `version` of script `name`.
pub fn env_id(name: &str, version: u32) -> String {
    format!("{NAMESPACE}{name}-v{version}")
}

/// `meu/<name>-v<version>` split, if `id` is a script's env id.
pub fn parse_env_id(id: &str) -> Option<(&str, u32)> {
    let rest = id.strip_prefix(NAMESPACE)?;
    let (name, version) = rest.rsplit_once("-v")?;
    Some((name, version.parse().ok().filter(|v| *v >= 1)?))
}

/// One starting point.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct Template {
    /// Stable id, e.g. `robo_alcanca_objetivo`.
    pub id: &'static str,
    /// The name a script made from it gets by default.
    pub name: &'static str,
    /// What the student sees in the picker, in Portuguese.
    pub title: &'static str,
    pub kind: ScriptKind,
    pub source: &'static str,
}

pub const TEMPLATES: &[Template] = &[
    Template {
        id: "meu_ambiente",
        name: "MeuAmbiente",
        title: "Modelo da Parte 3.1 (MeuAmbiente)",
        kind: ScriptKind::Env,
        source: include_str!("../../lessons/scripts/meu_ambiente.py"),
    },
    Template {
        id: "robo_alcanca_objetivo",
        name: "RoboAlcancaObjetivo",
        title: "RoboAlcancaObjetivo da Parte 3.2",
        kind: ScriptKind::Env,
        source: include_str!("../../lessons/scripts/robo_alcanca_objetivo.py"),
    },
    Template {
        id: "recompensa_v0",
        name: "MinhaRecompensa",
        title: "Observação e recompensa do ReachGoal-v0, sobre o robô",
        kind: ScriptKind::ReachGoal,
        source: include_str!("../../lessons/scripts/recompensa_v0.py"),
    },
];
