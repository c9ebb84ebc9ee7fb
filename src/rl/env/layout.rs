//! What each number an env exchanges means: every observation and action index with its symbol,
//! label, unit, bounds and meaning, the env's pace, how the pages draw it, and the limits its
//! texts and pictures quote. Gymnasium keeps this as a table in each env's docstring; here each
//! env writes it once, beside its code ([`super::Env::layout`]), from the same constants the env
//! uses, and the server hands it to the browser (`GET /api/envs/{id}`), which keeps no copy.

use serde::Serialize;

use crate::rl::space::Space;

/// How a page should read one number.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Reading {
    /// As it is, with its unit.
    Plain,
    /// An angle in radians (also shown in degrees).
    Angle,
    /// One ray of a LIDAR, encoded as its group says (the scan in metres is in the render state).
    Ray,
}

/// One number of an observation or an action.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Component {
    /// Its index in the flat vector.
    pub index: usize,
    /// As the docs write it: `x`, `θ`, `cos e`.
    pub symbol: String,
    /// What it is, in Portuguese.
    pub label: String,
    /// The unit of the value as it is (not after a scale): `m`, `rad/s`; `None` for a pure number.
    pub unit: Option<&'static str>,
    pub reading: Reading,
    /// The space's bounds for this index (`None` where unbounded, or beyond `f32`'s range).
    pub low: Option<f64>,
    pub high: Option<f64>,
    /// For an action: what the env applies, `value · scale` in `unit` (the robot's `v = 0.5·a0` m/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub applied: Option<Applied>,
}

/// What an action component becomes in the env.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Applied {
    /// `v`, `ω`.
    pub symbol: &'static str,
    pub scale: f64,
    pub unit: &'static str,
    /// What the sign means, in Portuguese.
    pub sign: &'static str,
}

/// Components that belong together (the robot's pose, a LIDAR scan), in index order.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Group {
    pub title: String,
    /// How to read the group, in Portuguese, when the title does not say it all.
    pub note: Option<String>,
    pub components: Vec<Component>,
}

/// The action space's meaning.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type")]
pub enum ActionLayout {
    /// One label per action index.
    Discrete { choices: Vec<String> },
    /// One component per number.
    Box { components: Vec<Component> },
}

/// A number the env's texts and pictures quote (where an episode ends, a speed limit).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Limit {
    /// Stable, for the pages: `x_threshold`, `theta_threshold`.
    pub name: &'static str,
    pub value: f64,
    pub unit: &'static str,
    /// What it limits, in Portuguese.
    pub label: String,
}

/// How the pages draw an env's `render_state`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum View {
    /// Gymnasium's CartPole picture: `{"x", "theta"}`.
    Cartpole,
    /// The 2-D robot in its arena: `{"x", "y", "theta", "goal", …}`.
    Robot,
    /// Nothing to draw.
    None,
}

/// Everything [`super::Env::layout`] tells about an env.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnvLayout {
    /// In index order, covering the whole observation.
    pub observation: Vec<Group>,
    pub action: ActionLayout,
    /// Seconds of simulated time per step: the pace at which a page plays an episode in real time.
    pub dt: f64,
    pub view: View,
    pub limits: Vec<Limit>,
}

/// Builds a group's components from `(symbol, label, unit, reading)`, numbered from `first` and
/// bounded by `space`.
pub fn components(
    space: &Space,
    first: usize,
    items: impl IntoIterator<Item = (String, String, Option<&'static str>, Reading)>,
) -> Vec<Component> {
    items
        .into_iter()
        .enumerate()
        .map(|(k, (symbol, label, unit, reading))| {
            let index = first + k;
            let (low, high) = bounds(space, index);
            Component {
                index,
                symbol,
                label,
                unit,
                reading,
                low,
                high,
                applied: None,
            }
        })
        .collect()
}

/// A box space's bounds at `index`, as the pages should print them.
fn bounds(space: &Space, index: usize) -> (Option<f64>, Option<f64>) {
    let finite = |x: f32| (x.is_finite() && x.abs() < f32::MAX).then_some(f64::from(x));
    match space {
        Space::Box { low, high, .. } => (
            low.get(index).copied().and_then(finite),
            high.get(index).copied().and_then(finite),
        ),
        Space::Discrete { .. } => (None, None),
    }
}

/// `(symbol, label, unit, reading)` for [`components`].
pub fn item(
    symbol: &str,
    label: &str,
    unit: Option<&'static str>,
    reading: Reading,
) -> (String, String, Option<&'static str>, Reading) {
    (symbol.to_string(), label.to_string(), unit, reading)
}

/// The layout of an env that says nothing of its numbers: `obs[i]`, `a[i]`.
pub fn generic(observation: &Space, action: &Space) -> EnvLayout {
    let n = observation.flat_dim();
    EnvLayout {
        observation: vec![Group {
            title: "Observação".into(),
            note: None,
            components: components(
                observation,
                0,
                (0..n).map(|i| (format!("obs[{i}]"), format!("componente {i}"), None, Reading::Plain)),
            ),
        }],
        action: match action {
            Space::Discrete { n } => ActionLayout::Discrete {
                choices: (0..*n).map(|i| format!("ação {i}")).collect(),
            },
            Space::Box { .. } => ActionLayout::Box {
                components: components(
                    action,
                    0,
                    (0..action.flat_dim()).map(|i| (format!("a{i}"), format!("componente {i}"), None, Reading::Plain)),
                ),
            },
        },
        dt: 1.0,
        view: View::None,
        limits: Vec::new(),
    }
}

/// A number as the Portuguese texts write it: `0,5`, `2,4`, `12`.
pub fn pt(x: f64) -> String {
    let s = format!("{x}");
    s.replace('.', ",")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_come_from_the_space_and_unbounded_reads_none() {
        let space = Space::vector_box(vec![-1.0, -f32::MAX, f32::NEG_INFINITY], vec![1.0, f32::MAX, 2.0]);
        let c = components(&space, 0, ["a", "b", "c"].map(|s| item(s, s, None, Reading::Plain)));
        let b: Vec<_> = c.iter().map(|c| (c.low, c.high)).collect();
        assert_eq!(b, [(Some(-1.0), Some(1.0)), (None, None), (None, Some(2.0))]);
        assert_eq!(pt(0.5), "0,5");
        assert_eq!(pt(12.0), "12");
    }

    #[test]
    fn every_registered_env_describes_every_number() {
        for spec in crate::rl::env::registry() {
            let env = crate::rl::env::make(spec.id, &Default::default()).unwrap();
            let layout = env.layout();
            let indices: Vec<usize> = layout
                .observation
                .iter()
                .flat_map(|g| g.components.iter().map(|c| c.index))
                .collect();
            let n = env.observation_space().flat_dim();
            assert_eq!(indices, (0..n).collect::<Vec<_>>(), "{}", spec.id);
            for c in layout.observation.iter().flat_map(|g| &g.components) {
                assert!(
                    !c.label.starts_with("componente"),
                    "{}: {c:?} has no label of its own",
                    spec.id
                );
            }
            match (&layout.action, env.action_space()) {
                (ActionLayout::Discrete { choices }, Space::Discrete { n }) => assert_eq!(choices.len(), *n),
                (ActionLayout::Box { components }, Space::Box { .. }) => {
                    assert_eq!(components.len(), env.action_space().flat_dim())
                }
                other => panic!("{}: {other:?}", spec.id),
            }
            assert!(layout.dt > 0.0 && layout.view != View::None, "{}", spec.id);
        }
    }
}
