//! The starting points of the script editor (lesson 03 and lesson 06's reward section): the
//! module's 3.1 template, its 3.2 `RoboAlcancaObjetivo` (seeded through `self.np_random`), and
//! ReachGoal-v0's observation and reward over the robot. The files live in `lessons/scripts/`.

use serde::Serialize;

use crate::rl::script::ScriptKind;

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
