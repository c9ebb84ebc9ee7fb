//! The interactive widgets a lesson places with a fenced block whose info string names the widget
//! and whose body is TOML:
//!
//! ````markdown
//! ```playground
//! key = "cartpole"
//! env = "CartPole-v1"
//! preset = "course"
//! total_timesteps = 50000
//! controls = ["hyperparameters", "reward", "losses", "robot"]
//! ```
//! ````
//!
//! Every block has a `key`, unique in its lesson: the widget's id is `<lesson slug>/<key>`, and
//! what a student does in it (jobs, evaluations, comparisons, experiments) is recorded under that
//! id, so that the widget finds it again after a reload.
//!
//! Each renders to a placeholder `<div class="widget <kind>" data-widget="<kind>"
//! data-widget-id="<id>" data-…>` that `static/lesson.js` turns into the live widget by importing
//! `static/<kind>.js` and calling its `mount`. A new kind is a new [`Widget`] variant, its name in
//! [`Widget::KINDS`], and that module.

use std::str::FromStr;

use askama::Template;
use serde::{Deserialize, Deserializer};

use crate::rl::ppo::Preset;
use crate::rl::{callbacks, env};

/// A widget, tagged by its kind: the block `{kind}` with body `{…}` is deserialized as the TOML
/// table `{kind = {…}}`, serde's external tag, so the body keeps its spans for error lines.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Widget {
    /// Train PPO on an env and watch it learn.
    Playground(Playground),
    /// Drive an env by hand, step by step, or let a policy act (Parts 1 and 3).
    Stepper(Stepper),
    /// The env checker's report for a few envs (Part 3).
    CheckEnv(CheckEnv),
    /// Four kinds of learning curve, recorded from real runs (Part 4).
    Curves(Curves),
    /// Evaluate one of the student's finished jobs beside the random policy (Part 4).
    Evaluate(Evaluate),
    /// The ROS 2 messages the obstacle robot would exchange, live (Part 5).
    Ros2(Ros2),
    /// Jobs that differ in one hyperparameter, their curves overlaid (Part 6).
    Experiment(Experiment),
    /// Policies evaluated on the same seeds, side by side (the mini-project).
    Compare(Compare),
    /// A quiz of the checklist's conceptual items, graded on the server (Parts 1, 4 and 5).
    Quiz(QuizWidget),
    /// Upload the `.zip` that SB3's `model.save()` wrote on the student's machine (Part 2).
    Upload(Upload),
    /// The mini-project's written report, graded by the instructor (Part 7, section 9).
    Report(Report),
    /// The student's live checklist (the conclusion).
    Checklist(Checklist),
    /// The student writes an env, or an observation and a reward, checks and trains it (Parts 3 and 6).
    ScriptEditor(ScriptEditor),
}

impl Widget {
    /// The info strings that place a widget (the variants' serde names); any other fenced block
    /// is code. A unit test keeps this list and the enum in step.
    pub const KINDS: &'static [&'static str] = &[
        "playground",
        "stepper",
        "check-env",
        "curves",
        "evaluate",
        "ros2",
        "experiment",
        "compare",
        "quiz",
        "upload",
        "report",
        "checklist",
        "script-editor",
    ];

    /// The kind's name, as in the lesson's fence and `data-widget`.
    pub fn kind(&self) -> &'static str {
        match self {
            Widget::Playground(_) => "playground",
            Widget::Stepper(_) => "stepper",
            Widget::CheckEnv(_) => "check-env",
            Widget::Curves(_) => "curves",
            Widget::Evaluate(_) => "evaluate",
            Widget::Ros2(_) => "ros2",
            Widget::Experiment(_) => "experiment",
            Widget::Compare(_) => "compare",
            Widget::Quiz(_) => "quiz",
            Widget::Upload(_) => "upload",
            Widget::Report(_) => "report",
            Widget::Checklist(_) => "checklist",
            Widget::ScriptEditor(_) => "script-editor",
        }
    }

    /// The placeholder the page's script mounts the widget on.
    fn to_html(&self, id: &str) -> askama::Result<String> {
        match self {
            Widget::Playground(p) => PlaygroundHtml { id, p }.render(),
            Widget::Stepper(w) => Placeholder::new(id, "stepper", "o passo a passo de", w.env)
                .attr_opt("seed", w.seed)
                .attr("show-spaces", w.show_spaces)
                .render(),
            Widget::CheckEnv(w) => Placeholder::new(id, "check-env", "a verificação de", w.envs[0])
                .attr("envs", join(&w.envs))
                .render(),
            Widget::Curves(_) => Placeholder::new(id, "curves", "as curvas de aprendizado", None).render(),
            Widget::Evaluate(w) => Placeholder::new(id, "evaluate", "a avaliação de", w.env)
                .attr_opt("n-eval-episodes", w.n_eval_episodes)
                .render(),
            Widget::Ros2(w) => Placeholder::new(id, "ros2", "as mensagens ROS 2 de", w.env).render(),
            Widget::Experiment(w) => Placeholder::new(id, "experiment", "o experimento com", w.env)
                .attr("preset", w.preset_name())
                .attr("parameter", &w.parameter)
                .attr("values", join(&w.values))
                .attr("total-timesteps", total_or_default(w.total_timesteps))
                .render(),
            Widget::Compare(w) => Placeholder::new(id, "compare", "a comparação de políticas em", w.env)
                .attr("policies", w.policies.join(" "))
                .attr_opt("n-eval-episodes", w.n_eval_episodes)
                .attr_opt("seed", w.seed)
                .render(),
            Widget::Quiz(w) => Placeholder::new(id, "quiz", "o quiz", None)
                .attr("quiz", &w.quiz)
                .render(),
            Widget::Upload(_) => Placeholder::new(id, "upload", "o envio do modelo do SB3", None).render(),
            Widget::Report(_) => Placeholder::new(id, "report", "o relatório do mini-projeto", None).render(),
            Widget::Checklist(_) => Placeholder::new(id, "checklist", "o seu checklist", None).render(),
            Widget::ScriptEditor(w) => Placeholder::new(
                id,
                "script-editor",
                "o editor de código, que treina com o preset de",
                w.preset_env,
            )
            .attr("templates", w.templates.join(" "))
            .attr("compare", join(&w.compare))
            .attr("preset", preset_name(w.preset))
            .attr("total-timesteps", total_or_default(w.total_timesteps))
            .render(),
        }
    }

    /// The envs the widget names, for the tests that load every lesson.
    pub fn envs(&self) -> Vec<&'static str> {
        match self {
            Widget::Playground(w) => vec![w.env.0],
            Widget::Stepper(w) => vec![w.env.0],
            Widget::CheckEnv(w) => w.envs.iter().map(|e| e.0).collect(),
            Widget::Curves(_) => Vec::new(),
            Widget::Evaluate(w) => vec![w.env.0],
            Widget::Ros2(w) => vec![w.env.0],
            Widget::Experiment(w) => vec![w.env.0],
            Widget::Compare(w) => vec![w.env.0],
            Widget::ScriptEditor(w) => vec![w.preset_env.0],
            Widget::Quiz(_) | Widget::Upload(_) | Widget::Report(_) | Widget::Checklist(_) => Vec::new(),
        }
    }
}

fn join<T: std::fmt::Display>(items: &[T]) -> String {
    items.iter().map(ToString::to_string).collect::<Vec<_>>().join(" ")
}

/// The placeholder of a widget whose options all fit in `data-` attributes.
#[derive(Template)]
#[template(path = "widgets/placeholder.html")]
struct Placeholder<'a> {
    id: &'a str,
    kind: &'static str,
    /// What the fallback says is loading (followed by the env id, if any).
    what: &'static str,
    env: Option<EnvId>,
    attrs: Vec<(&'static str, String)>,
}

impl<'a> Placeholder<'a> {
    fn new(id: &'a str, kind: &'static str, what: &'static str, env: impl Into<Option<EnvId>>) -> Self {
        Self {
            id,
            kind,
            what,
            env: env.into(),
            attrs: Vec::new(),
        }
    }

    /// Adds `data-{name}`.
    fn attr(mut self, name: &'static str, value: impl std::fmt::Display) -> Self {
        self.attrs.push((name, value.to_string()));
        self
    }

    /// Adds `data-{name}` when the option is set.
    fn attr_opt(self, name: &'static str, value: Option<impl std::fmt::Display>) -> Self {
        match value {
            Some(v) => self.attr(name, v),
            None => self,
        }
    }
}

/// The parts of the playground a lesson can show; all by default.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Control {
    /// The hyperparameter form.
    Hyperparameters,
    /// The episode-return chart.
    Reward,
    /// The small charts of the losses, KL, entropy and fps.
    Losses,
    /// The live canvas of the env played by the current policy.
    Robot,
    /// The job's checkpoints, with a button to resume a stopped job (Part 6).
    Checkpoints,
}

impl Control {
    /// What a lesson gets when it names no controls; checkpoints only where a lesson asks.
    pub const DEFAULT: [Control; 4] = [
        Control::Hyperparameters,
        Control::Reward,
        Control::Losses,
        Control::Robot,
    ];

    /// The name used in lessons and in `data-controls`.
    pub fn as_str(self) -> &'static str {
        match self {
            Control::Hyperparameters => "hyperparameters",
            Control::Reward => "reward",
            Control::Losses => "losses",
            Control::Robot => "robot",
            Control::Checkpoints => "checkpoints",
        }
    }
}

/// `playground`: an env, a starting preset and a training length, with the controls to show and,
/// when the block sets `stop_at_reward`, the "Parar quando resolver" checkbox.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(try_from = "PlaygroundToml")]
pub struct Playground {
    /// A registered env id.
    pub env: EnvId,
    /// `course` (the default) or `tuned`.
    pub preset: Preset,
    /// The form's initial total; the server's default when absent.
    pub total_timesteps: Option<std::num::NonZeroU64>,
    pub controls: Vec<Control>,
    /// The evaluations during training that end the job once it is solved, if the block offers them.
    pub stop: Option<StopWhenSolved>,
}

/// "Parar quando resolver": SB3's `EvalCallback` with `StopTrainingOnRewardThreshold`, as the jobs API
/// takes them (`eval_freq`, `n_eval_episodes`, `stop_at_reward`). The block writes them with the API's
/// names:
///
/// ```toml
/// stop_at_reward = 500      # the mean evaluation return that ends training
/// n_eval_episodes = 20      # episodes per evaluation (default 5, as SB3)
/// eval_freq = 500           # steps of the vectorised env between evaluations (default 10000, as SB3)
/// stop_when_solved = true   # whether the checkbox starts ticked (default false)
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct StopWhenSolved {
    pub stop_at_reward: f64,
    pub n_eval_episodes: usize,
    /// Evaluations are `eval_freq × n_envs` timesteps apart.
    pub eval_freq: u64,
    /// Whether the checkbox starts ticked.
    pub checked: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlaygroundToml {
    #[serde(deserialize_with = "parse")]
    env: EnvId,
    #[serde(default = "course_preset", deserialize_with = "parse")]
    preset: Preset,
    total_timesteps: Option<std::num::NonZeroU64>,
    #[serde(default = "all_controls")]
    controls: Vec<Control>,
    stop_at_reward: Option<f64>,
    n_eval_episodes: Option<usize>,
    eval_freq: Option<u64>,
    stop_when_solved: Option<bool>,
}

impl TryFrom<PlaygroundToml> for Playground {
    type Error = String;
    fn try_from(t: PlaygroundToml) -> Result<Self, String> {
        let stop = match t.stop_at_reward {
            Some(stop_at_reward) => {
                // The jobs API's checks, so that what the lesson offers is what a job accepts.
                let asked = callbacks::EvalCallbackRequest {
                    eval_freq: t.eval_freq,
                    n_eval_episodes: t.n_eval_episodes,
                    stop_at_reward: Some(stop_at_reward),
                };
                let settings = asked
                    .settings(0)
                    .map_err(|e| e.message)?
                    .expect("stop_at_reward is set");
                Some(StopWhenSolved {
                    stop_at_reward,
                    n_eval_episodes: settings.n_eval_episodes,
                    eval_freq: settings.eval_freq,
                    checked: t.stop_when_solved.unwrap_or(false),
                })
            }
            None => {
                let given: Vec<&str> = [
                    ("n_eval_episodes", t.n_eval_episodes.is_some()),
                    ("eval_freq", t.eval_freq.is_some()),
                    ("stop_when_solved", t.stop_when_solved.is_some()),
                ]
                .into_iter()
                .filter_map(|(name, set)| set.then_some(name))
                .collect();
                if !given.is_empty() {
                    return Err(format!(
                        "{} só vale com stop_at_reward: o retorno médio de avaliação em que o treino para \
                         (\"Parar quando resolver\"), como stop_at_reward = 500 no CartPole-v1",
                        given.join(", ")
                    ));
                }
                None
            }
        };
        Ok(Playground {
            env: t.env,
            preset: t.preset,
            total_timesteps: t.total_timesteps,
            controls: t.controls,
            stop,
        })
    }
}

impl Playground {
    pub(super) fn preset_name(&self) -> &'static str {
        preset_name(self.preset)
    }

    /// `data-total-timesteps`: the form's initial total.
    fn total_attr(&self) -> u64 {
        total_or_default(self.total_timesteps)
    }

    /// `data-controls`: the names, space-separated.
    fn controls_attr(&self) -> String {
        self.controls.iter().map(|c| c.as_str()).collect::<Vec<_>>().join(" ")
    }

    /// `data-stop-at-reward`, `data-n-eval-episodes`, `data-eval-freq` and `data-stop-when-solved`, when
    /// the block offers "Parar quando resolver".
    fn stop_attrs(&self) -> Vec<(&'static str, String)> {
        let Some(s) = &self.stop else {
            return Vec::new();
        };
        vec![
            ("stop-at-reward", s.stop_at_reward.to_string()),
            ("n-eval-episodes", s.n_eval_episodes.to_string()),
            ("eval-freq", s.eval_freq.to_string()),
            ("stop-when-solved", s.checked.to_string()),
        ]
    }
}

/// A widget's `total_timesteps`, or what the server trains when a request gives none.
fn total_or_default(total: Option<std::num::NonZeroU64>) -> u64 {
    total.map_or(crate::jobs::DEFAULT_TIMESTEPS, std::num::NonZeroU64::get)
}

/// The playground's placeholder: its options are more than `data-` pairs can say plainly.
#[derive(Template)]
#[template(path = "widgets/playground.html")]
struct PlaygroundHtml<'a> {
    id: &'a str,
    p: &'a Playground,
}

/// A widget's name in its lesson: 1 to 40 lower-case ASCII letters, digits and hyphens.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WidgetKey(pub String);

impl<'de> Deserialize<'de> for WidgetKey {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let key = String::deserialize(d)?;
        let ok = (1..=40).contains(&key.len())
            && key
                .bytes()
                .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-');
        if !ok {
            return Err(serde::de::Error::custom(format!(
                "key = \"{key}\": use de 1 a 40 letras minúsculas sem acento, dígitos e hífens"
            )));
        }
        Ok(WidgetKey(key))
    }
}

impl PartialEq<WidgetKey> for String {
    fn eq(&self, other: &WidgetKey) -> bool {
        *self == other.0
    }
}

/// A widget placed in a lesson: its key there, its id (`<slug>/<key>`, what the student's work
/// in it is recorded under) and what it is.
#[derive(Clone, Debug, PartialEq)]
pub struct LessonWidget {
    pub id: String,
    pub key: String,
    pub widget: Widget,
}

impl LessonWidget {
    /// The placeholder the page's script mounts the widget on.
    pub fn to_html(&self) -> askama::Result<String> {
        self.widget.to_html(&self.id)
    }
}

/// An id of the env registry, checked when the lesson loads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EnvId(pub &'static str);

impl FromStr for EnvId {
    type Err = env::EnvError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        env::spec(s).map(|spec| EnvId(spec.id))
    }
}

impl std::fmt::Display for EnvId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

/// A string field parsed with `FromStr`, so the domain's own (Portuguese) message reaches the
/// author, at the value's line.
fn parse<'de, D, T>(d: D) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    T: FromStr,
    T::Err: std::fmt::Display,
{
    String::deserialize(d)?.parse().map_err(serde::de::Error::custom)
}

fn course_preset() -> Preset {
    Preset::Course
}

fn all_controls() -> Vec<Control> {
    Control::DEFAULT.to_vec()
}

/// `stepper`: the agent–environment loop by hand. The student picks each action (or lets a
/// policy pick) and sees the observation, reward and return after every step.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stepper {
    #[serde(deserialize_with = "parse")]
    pub env: EnvId,
    /// The first reset's seed; the widget picks one when absent.
    pub seed: Option<u64>,
    /// Also show the spaces and what `reset`/`step` return (Part 3's env structure).
    #[serde(default)]
    pub show_spaces: bool,
}

/// `check-env`: the env checker run on the server, one report per env.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckEnv {
    #[serde(deserialize_with = "env_list")]
    pub envs: Vec<EnvId>,
}

/// `quiz`: one of `lessons/quizzes/` by id (checked when the course loads).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuizWidget {
    pub quiz: String,
}

/// `upload`: the student's SB3 model, read and evaluated on the server.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Upload {}

/// `report`: the mini-project's report.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Report {}

/// `checklist`: the 11 items as the server grades them for the signed-in student.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checklist {}

/// `curves`: the four shapes of learning curve, from the runs recorded in `static/data/curves.json`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Curves {}

/// `evaluate`: one of the student's finished jobs on `env`, evaluated on the server beside the
/// random policy on the same seeds.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Evaluate {
    #[serde(deserialize_with = "parse")]
    pub env: EnvId,
    /// Episodes per evaluation; the API's default (10) when absent.
    #[serde(default, deserialize_with = "eval_episodes")]
    pub n_eval_episodes: Option<u64>,
}

/// `ros2`: while a policy drives a LIDAR robot, the messages it would exchange over ROS 2.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ros2 {
    #[serde(deserialize_with = "lidar_env")]
    pub env: EnvId,
}

/// `experiment`: one job per value of one hyperparameter, everything else from the preset.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(try_from = "ExperimentToml")]
pub struct Experiment {
    pub env: EnvId,
    pub preset: Preset,
    /// An SB3 hyperparameter name (`n_envs` included).
    pub parameter: String,
    /// 2 to 4 values, each valid with the preset's other values.
    pub values: Vec<serde_json::Value>,
    pub total_timesteps: Option<std::num::NonZeroU64>,
}

/// The most jobs an experiment starts; a student may have this many active jobs.
pub const MAX_EXPERIMENT_VALUES: usize = crate::jobs::pool::DEFAULT_MAX_ACTIVE_PER_OWNER;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExperimentToml {
    #[serde(deserialize_with = "parse")]
    env: EnvId,
    #[serde(default = "course_preset", deserialize_with = "parse")]
    preset: Preset,
    parameter: String,
    values: Vec<serde_json::Value>,
    total_timesteps: Option<std::num::NonZeroU64>,
}

impl TryFrom<ExperimentToml> for Experiment {
    type Error = String;
    fn try_from(t: ExperimentToml) -> Result<Self, String> {
        Experiment::new(t.env, t.preset, t.parameter, t.values, t.total_timesteps)
    }
}

impl Experiment {
    /// An experiment, if every value is valid with the preset's other hyperparameters and there are
    /// 2 to [`MAX_EXPERIMENT_VALUES`] of them; else what is wrong, in Portuguese.
    pub fn new(
        env: EnvId,
        preset: Preset,
        parameter: String,
        values: Vec<serde_json::Value>,
        total_timesteps: Option<std::num::NonZeroU64>,
    ) -> Result<Experiment, String> {
        if !(2..=MAX_EXPERIMENT_VALUES).contains(&values.len()) {
            return Err(format!(
                "values precisa de 2 a {MAX_EXPERIMENT_VALUES} valores (um treino por valor); há {}",
                values.len()
            ));
        }
        for v in &values {
            let mut config = crate::rl::ppo::preset(preset, env.0);
            config.set(&parameter, v).map_err(|e| e.to_string())?;
            config.validate().map_err(|e| e.to_string())?;
        }
        Ok(Experiment {
            env,
            preset,
            parameter,
            values,
            total_timesteps,
        })
    }

    pub fn preset_name(&self) -> &'static str {
        preset_name(self.preset)
    }
}

/// `compare`: policies evaluated on the same seeds: `random`, the baselines that fit the env, and
/// `trained` (one of the student's finished jobs on the env).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(try_from = "CompareToml")]
pub struct Compare {
    pub env: EnvId,
    pub policies: Vec<String>,
    pub n_eval_episodes: Option<u64>,
    /// The first episode's seed; the API's default when absent.
    pub seed: Option<u64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CompareToml {
    #[serde(deserialize_with = "parse")]
    env: EnvId,
    policies: Vec<String>,
    #[serde(default, deserialize_with = "eval_episodes")]
    n_eval_episodes: Option<u64>,
    seed: Option<u64>,
}

impl TryFrom<CompareToml> for Compare {
    type Error = String;
    fn try_from(t: CompareToml) -> Result<Self, String> {
        if t.policies.is_empty() {
            return Err("policies precisa de ao menos uma política".into());
        }
        for p in &t.policies {
            if p != "trained" && crate::rl::baselines::baseline(p, t.env.0, 0).is_none() {
                return Err(format!(
                    "a política \"{p}\" não existe para {}; use \"trained\" (um treino do aluno) ou uma de: {}",
                    t.env,
                    crate::rl::baselines::baselines_for(t.env.0).join(", ")
                ));
            }
        }
        Ok(Compare {
            env: t.env,
            policies: t.policies,
            n_eval_episodes: t.n_eval_episodes,
            seed: t.seed,
        })
    }
}

/// `script-editor`: the student's own env, or observation and reward over a course robot, in
/// Python syntax: the editor with its starting points, Verificar (check_env), Passo a passo,
/// Treinar, Comparar (the same training beside `compare`'s envs, same seed and hyperparameters)
/// and Baixar como Python.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(try_from = "ScriptEditorToml")]
pub struct ScriptEditor {
    /// Ids of [`crate::course::scripts::TEMPLATES`], the first the one a new script starts from.
    pub templates: Vec<&'static str>,
    /// The envs whose curves Comparar puts beside the student's (possibly none).
    pub compare: Vec<EnvId>,
    /// Every job of the widget trains with this preset of `preset_env` (`data-env`), sent as
    /// hyperparameters.
    pub preset: Preset,
    pub preset_env: EnvId,
    pub total_timesteps: Option<std::num::NonZeroU64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScriptEditorToml {
    templates: Vec<String>,
    #[serde(default)]
    compare: Vec<String>,
    #[serde(default = "course_preset", deserialize_with = "parse")]
    preset: Preset,
    #[serde(deserialize_with = "parse")]
    preset_env: EnvId,
    total_timesteps: Option<std::num::NonZeroU64>,
}

impl TryFrom<ScriptEditorToml> for ScriptEditor {
    type Error = String;
    fn try_from(t: ScriptEditorToml) -> Result<Self, String> {
        use crate::course::scripts::TEMPLATES;
        if t.templates.is_empty() {
            return Err("templates precisa de ao menos um ponto de partida".into());
        }
        let templates = t
            .templates
            .iter()
            .map(|id| {
                TEMPLATES
                    .iter()
                    .find(|tpl| tpl.id == id)
                    .map(|tpl| tpl.id)
                    .ok_or_else(|| {
                        let ids: Vec<&str> = TEMPLATES.iter().map(|tpl| tpl.id).collect();
                        format!("o modelo \"{id}\" não existe; os modelos são: {}", ids.join(", "))
                    })
            })
            .collect::<Result<_, _>>()?;
        let compare = t
            .compare
            .iter()
            .map(|e| e.parse().map_err(|e: env::EnvError| e.to_string()))
            .collect::<Result<_, _>>()?;
        Ok(ScriptEditor {
            templates,
            compare,
            preset: t.preset,
            preset_env: t.preset_env,
            total_timesteps: t.total_timesteps,
        })
    }
}

fn preset_name(preset: Preset) -> &'static str {
    match preset {
        Preset::Course => "course",
        Preset::Tuned => "tuned",
    }
}

fn env_list<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<EnvId>, D::Error> {
    let names = Vec::<String>::deserialize(d)?;
    if names.is_empty() {
        return Err(serde::de::Error::custom("envs precisa de ao menos um ambiente"));
    }
    names
        .iter()
        .map(|n| n.parse().map_err(serde::de::Error::custom))
        .collect()
}

fn eval_episodes<'de, D: Deserializer<'de>>(d: D) -> Result<Option<u64>, D::Error> {
    let n = u64::deserialize(d)?;
    let max = crate::jobs::evaluation::MAX_EVAL_EPISODES as u64;
    if n == 0 || n > max {
        return Err(serde::de::Error::custom(format!("n_eval_episodes vai de 1 a {max}")));
    }
    Ok(Some(n))
}

/// An env whose render state carries a LIDAR scan.
fn lidar_env<'de, D: Deserializer<'de>>(d: D) -> Result<EnvId, D::Error> {
    let id: EnvId = parse(d)?;
    let mut env = env::make(id.0, &env::MakeOptions::default()).map_err(serde::de::Error::custom)?;
    env.reset(Some(0), None).map_err(serde::de::Error::custom)?;
    if env.render_state().get("lidar").is_none() {
        return Err(serde::de::Error::custom(format!(
            "{id} não tem LIDAR; as mensagens ROS 2 precisam de um ambiente com LIDAR, como ObstacleAvoid-v0"
        )));
    }
    Ok(id)
}
