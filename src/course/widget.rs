//! The interactive widgets a lesson places with a fenced block whose info string names the widget
//! and whose body is TOML:
//!
//! ````markdown
//! ```playground
//! env = "CartPole-v1"
//! preset = "course"
//! total_timesteps = 50000
//! controls = ["hyperparameters", "reward", "losses", "robot"]
//! ```
//! ````
//!
//! Each renders to a placeholder `<div class="widget <kind>" data-widget="<kind>" data-…>` that
//! `static/lesson.js` turns into the live widget. A new kind is a new [`Widget`] variant, its name
//! in [`Widget::KINDS`], a template in `templates/widgets/` and a module in `static/`.

use std::str::FromStr;

use askama::Template;
use serde::{Deserialize, Deserializer};

use crate::rl::env;
use crate::rl::ppo::Preset;

/// A widget, tagged by its kind: the block `{kind}` with body `{…}` is deserialized as the TOML
/// table `{kind = {…}}`, serde's external tag, so the body keeps its spans for error lines.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Widget {
    /// Train PPO on an env and watch it learn.
    Playground(Playground),
}

impl Widget {
    /// The info strings that place a widget (the variants' serde names); any other fenced block
    /// is code. A unit test keeps this list and the enum in step.
    pub const KINDS: &'static [&'static str] = &["playground"];

    /// The placeholder the page's script mounts the widget on.
    pub fn to_html(&self) -> askama::Result<String> {
        match self {
            Widget::Playground(w) => w.render(),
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
}

impl Control {
    pub const ALL: [Control; 4] = [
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
        }
    }
}

/// `playground`: an env, a starting preset and a training length, with the controls to show.
#[derive(Clone, Debug, PartialEq, Deserialize, Template)]
#[serde(deny_unknown_fields)]
#[template(path = "widgets/playground.html")]
pub struct Playground {
    /// A registered env id.
    #[serde(deserialize_with = "parse")]
    pub env: EnvId,
    /// `course` (the default) or `tuned`.
    #[serde(default = "course_preset", deserialize_with = "parse")]
    pub preset: Preset,
    /// The form's initial total; the server's default when absent.
    pub total_timesteps: Option<std::num::NonZeroU64>,
    #[serde(default = "all_controls")]
    pub controls: Vec<Control>,
}

impl Playground {
    pub(super) fn preset_name(&self) -> &'static str {
        match self.preset {
            Preset::Course => "course",
            Preset::Tuned => "tuned",
        }
    }

    /// `data-controls`: the names, space-separated.
    fn controls_attr(&self) -> String {
        self.controls.iter().map(|c| c.as_str()).collect::<Vec<_>>().join(" ")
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
    Control::ALL.to_vec()
}
