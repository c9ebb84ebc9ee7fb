//! The module's "Checklist de Conclusão": its 11 items, where each is done in the course, and the
//! numbers their rules use. The rules themselves are in [`super::grading`]; this is the one home
//! of the items, which lesson 09, the lesson pages' links, the progress page, the instructor's
//! grades and the CSV all read.

/// One item of the checklist.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Item {
    /// Stable, for the API, the CSV and overrides.
    pub id: &'static str,
    /// The module's wording.
    pub title: &'static str,
    /// The lesson where it is done, and the section's anchor.
    pub lesson: &'static str,
    pub anchor: &'static str,
    /// What counts as done, for the student.
    pub rule: &'static str,
}

impl Item {
    /// Where to do it: the lesson's section.
    pub fn href(&self) -> String {
        format!("/lessons/{}#{}", self.lesson, self.anchor)
    }
}

/// Mean reward over [`CARTPOLE_EPISODES`] held-out episodes that counts as solving CartPole-v1 (Gymnasium's
/// `reward_threshold`).
pub const CARTPOLE_SOLVED: f64 = 475.0;
/// Held-out episodes of a CartPole-v1 model.
pub const CARTPOLE_EPISODES: u32 = 20;
/// Held-out episodes of a model of any other env.
pub const HELDOUT_EPISODES: u32 = 50;
/// Share of held-out ReachGoal-v1 episodes that must reach the goal.
pub const REACH_SUCCESS: f64 = 0.90;
/// Fewest episodes of a student's own evaluation.
pub const EVAL_MIN_EPISODES: u32 = 10;
/// Fewest trajectories opened on the page.
pub const MIN_TRAJECTORIES: u32 = 5;
/// Fewest finished runs of one experiment.
pub const MIN_EXPERIMENT_RUNS: usize = 3;
/// The envs whose models the grader evaluates on held-out seeds (besides experiment runs).
pub const GRADED_ENVS: &[&str] = &["CartPole-v1", "ReachGoal-v1", "ObstacleAvoid-v0"];
/// The baseline the mini-project must beat.
pub const MINI_PROJECT_BASELINE: &str = "reactive";

pub const CONCEPTS: &str = "conceitos";
pub const SB3: &str = "instalar-sb3";
pub const CARTPOLE: &str = "treinar-cartpole";
pub const CUSTOM_ENV: &str = "ambiente-personalizado";
pub const REACH_GOAL: &str = "robo-alcanca-objetivo";
pub const EVALUATE: &str = "avaliar-evaluate-policy";
pub const CURVES: &str = "curvas-de-aprendizado";
pub const TRAJECTORIES: &str = "visualizar-trajetorias";
pub const ROS2: &str = "ros2-conceitual";
pub const TUNING: &str = "ajuste-de-hiperparametros";
pub const MINI_PROJECT: &str = "mini-projeto";

/// The quiz of each conceptual item.
pub const QUIZ_OF: &[(&str, &str)] = &[(CONCEPTS, "conceitos"), (CURVES, "curvas"), (ROS2, "ros2")];

/// The 11 items, in the module's order.
pub const ITEMS: [Item; 11] = [
    Item {
        id: CONCEPTS,
        title: "Compreender conceitos de RL (agente, ambiente, recompensa)",
        lesson: "01-o-que-e-aprendizado-por-reforco",
        anchor: "teste-o-que-voce-entendeu",
        rule: "passar no quiz de conceitos da lição 1",
    },
    Item {
        id: SB3,
        title: "Instalar Stable-Baselines3",
        lesson: "02-instalacao-e-primeiro-codigo",
        anchor: "instalando-o-sb3-na-sua-maquina",
        rule: "enviar o .zip que o model.save() do SB3 gravou na sua máquina; o servidor o lê e o avalia",
    },
    Item {
        id: CARTPOLE,
        title: "Treinar CartPole",
        lesson: "02-instalacao-e-primeiro-codigo",
        anchor: "treine-configuracoes-do-curso",
        rule: "um modelo seu de CartPole-v1 (um treino aqui ou o .zip do SB3) com média de pelo menos 475 em 20 \
               episódios que você nunca viu",
    },
    Item {
        id: CUSTOM_ENV,
        title: "Criar ambiente Gym personalizado",
        lesson: "03-ambiente-gym-personalizado",
        anchor: "escreva-o-seu-ambiente",
        rule: "um ambiente inteiro seu, escrito no editor da lição 3, que passa no check_env, e um treino do PPO nele \
               terminado cujo modelo vence o robô aleatório em 50 episódios que você nunca viu",
    },
    Item {
        id: REACH_GOAL,
        title: "Treinar “Robô Alcança Objetivo”",
        lesson: "03-ambiente-gym-personalizado",
        anchor: "treine-o-reachgoal-v1",
        rule: "um treino seu do ReachGoal-v0 terminado (para ver que não aprende) e um modelo do ReachGoal-v1 que \
               chega ao objetivo em pelo menos 90 % de 50 episódios que você nunca viu",
    },
    Item {
        id: EVALUATE,
        title: "Avaliar modelo com evaluate_policy",
        lesson: "04-entendendo-e-visualizando-resultados",
        anchor: "avaliando-o-modelo",
        rule: "uma avaliação de pelo menos 10 episódios de um modelo seu, ao lado do robô aleatório nos mesmos \
               episódios",
    },
    Item {
        id: CURVES,
        title: "Visualizar curvas de aprendizado (TensorBoard)",
        lesson: "04-entendendo-e-visualizando-resultados",
        anchor: "teste-o-que-voce-entendeu",
        rule: "passar no quiz das curvas da lição 4 (subindo, platô, descendo e ruidosa)",
    },
    Item {
        id: TRAJECTORIES,
        title: "Visualizar trajetórias",
        lesson: "04-entendendo-e-visualizando-resultados",
        anchor: "visualizando-trajetorias",
        rule: "abrir na página as trajetórias de uma avaliação sua com pelo menos 5 episódios gravados",
    },
    Item {
        id: ROS2,
        title: "Integrar Gym com ROS 2 (conceitual)",
        lesson: "05-integracao-com-ros-2",
        anchor: "teste-o-que-voce-entendeu",
        rule: "passar no quiz de ROS 2 da lição 5 (/scan, /odom, /cmd_vel e o reset)",
    },
    Item {
        id: TUNING,
        title: "Fazer tunning de hiperparâmetros",
        lesson: "06-hiperparametros-e-troubleshooting",
        anchor: "os-principais-hiperparametros-do-ppo",
        rule: "um experimento seu com pelo menos 3 treinos terminados que mudam um só hiperparâmetro, entre eles o \
               valor do preset, e um valor que vence o do preset em episódios que você nunca viu (ou, empatado com \
               ele, aprende mais cedo: mais área sob a curva)",
    },
    Item {
        id: MINI_PROJECT,
        title: "Mini-projeto “Desvio de Obstáculos” concluído",
        lesson: "07-mini-projeto-desvio-de-obstaculos",
        anchor: "9-documentar-os-resultados",
        rule: "um modelo seu do ObstacleAvoid-v0 que chega mais vezes e bate menos (ou nunca) que o controle \
               reativo nos mesmos 50 episódios que você nunca viu, e o relatório da seção 9 aprovado pelo instrutor",
    },
];

/// The item `id`.
pub fn item(id: &str) -> Option<&'static Item> {
    ITEMS.iter().find(|i| i.id == id)
}
