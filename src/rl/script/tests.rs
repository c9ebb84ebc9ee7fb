//! The scripts of the lessons against the native envs, and every hostile script the sandbox must
//! stop, each with its code and line.

use super::*;
use crate::rl::env::check::check_env;
use crate::rl::env::{make, MakeOptions};
use crate::rl::space::Action;

const ROBO: &str = include_str!("../../../lessons/scripts/robo_alcanca_objetivo.py");
const TEMPLATE: &str = include_str!("../../../lessons/scripts/meu_ambiente.py");
const V0: &str = include_str!("../../../lessons/scripts/recompensa_v0.py");
const V1: &str = include_str!("../../../tests/fixtures/scripts/recompensa_v1.py");

fn source(kind: ScriptKind, text: &str) -> ScriptSource {
    ScriptSource {
        env_id: "meu/Teste-v1".into(),
        kind,
        source: text.into(),
    }
}

fn env(kind: ScriptKind, text: &str) -> Box<dyn Env> {
    make_env(&source(kind, text)).unwrap_or_else(|e| panic!("{e}"))
}

/// Steps `a` and `b` with the same seed and actions; returns the largest difference of
/// observations and of rewards.
fn compare(a: &mut dyn Env, b: &mut dyn Env, steps: usize) -> (f64, f64) {
    let (mut obs_diff, mut rew_diff) = (0.0f64, 0.0f64);
    let mut rng = crate::rl::rng::seeded(7);
    for episode in 0..3u64 {
        let (oa, _) = a.reset(Some(episode), None).unwrap();
        let (ob, _) = b.reset(Some(episode), None).unwrap();
        assert_eq!(oa.len(), ob.len());
        for _ in 0..steps {
            let act: Vec<f32> = (0..2).map(|_| rand::Rng::random_range(&mut rng, -1.0..1.0)).collect();
            let sa = a.step(Action::Box(&act)).unwrap();
            let sb = b.step(Action::Box(&act)).unwrap();
            for (x, y) in sa.obs.iter().zip(&sb.obs) {
                obs_diff = obs_diff.max((x - y).abs() as f64);
            }
            rew_diff = rew_diff.max((sa.reward - sb.reward).abs());
            assert_eq!((sa.terminated, sa.truncated), (sb.terminated, sb.truncated));
            if sa.terminated || sa.truncated {
                break;
            }
        }
    }
    (obs_diff, rew_diff)
}

#[test]
fn the_modules_robot_env_passes_check_env_and_drives_like_reach_goal_v0() {
    let mut scripted = env(ScriptKind::Env, ROBO);
    let report = check_env(scripted.as_mut());
    assert!(report.is_ok(), "{}", report.to_text());
    let mut native = make("ReachGoal-v0", &MakeOptions::default()).unwrap();
    let (obs, reward) = compare(scripted.as_mut(), native.as_mut(), 250);
    assert!(obs < 1e-5 && reward < 1e-9, "obs differ by {obs}, rewards by {reward}");
}

#[test]
fn the_modules_template_passes_check_env() {
    let mut e = env(ScriptKind::Env, TEMPLATE);
    let report = check_env(e.as_mut());
    assert!(report.is_ok(), "{}", report.to_text());
}

#[test]
fn v1s_observation_and_reward_as_a_script_match_the_native_v1_exactly() {
    let mut scripted = env(ScriptKind::ReachGoal, V1);
    let mut native = make("ReachGoal-v1", &MakeOptions::default()).unwrap();
    assert_eq!(compare(scripted.as_mut(), native.as_mut(), 250), (0.0, 0.0));
    let mut v0 = env(ScriptKind::ReachGoal, V0);
    let mut native0 = make("ReachGoal-v0", &MakeOptions::default()).unwrap();
    let (obs, reward) = compare(v0.as_mut(), native0.as_mut(), 250);
    assert!(
        obs == 0.0 && reward < 1e-12,
        "v0: obs differ by {obs}, rewards by {reward}"
    );
    assert!(check_env(scripted.as_mut()).is_ok());
}

/// Builds and steps `text` (a whole env whose `step` body is `body`), returning the error.
fn failing_step(body: &str) -> ScriptError {
    let text = format!(
        "observation_space = spaces.Box(low=-1.0, high=1.0, shape=(2,))\n\
         action_space = spaces.Discrete(2)\n\
         def reset(self, seed=None, options=None):\n    return np.zeros(2), {{}}\n\
         def deep(n):\n    return deep(n + 1)\n\
         def step(self, action):\n{body}\n    return np.zeros(2), 0.0, False, False, {{}}\n"
    );
    let mut e = env(ScriptKind::Env, &text);
    e.reset(Some(0), None).unwrap();
    match e.step(Action::Discrete(0)) {
        Err(EnvError::Script(s)) => s,
        other => panic!("expected a script error for {body:?}, got {other:?}"),
    }
}

#[test]
fn hostile_steps_fail_alone_with_their_code_and_line() {
    // Line 8 is the first line of step's body.
    let cases = [
        (
            "    for i in range(100000):\n        for j in range(100000):\n            pass",
            "ticks",
            8,
        ),
        ("    deep(0)", "recursion", 6),
        ("    x = [0] * 1000000000", "sequence", 8),
        ("    x = \"x\" * 1000000000", "sequence", 8),
        ("    x = list(range(1000000000))", "sequence", 8),
        ("    x = 1 / 0", "exception", 8),
        ("    fail(\"ação recusada\")", "exception", 8),
    ];
    for (body, code, line) in cases {
        let e = failing_step(body);
        assert_eq!(e.code, code, "{body:?}: {}", e.text());
        assert_eq!(e.location.map(|l| l.line), Some(line), "{body:?}: {}", e.text());
        assert!(e.snippet.is_some(), "{body:?} quotes the line");
    }
}

#[test]
fn a_growing_list_is_stopped_by_a_limit() {
    // The heap limit, the tick budget or, on a loaded machine, the per-step time: whichever comes
    // first, the call fails with a script error and nothing else does.
    let e = failing_step("    x = []\n    for i in range(100000):\n        x.append(\"a\" * 1000)");
    assert!(matches!(e.code.as_str(), "memory" | "ticks" | "time"), "{}", e.text());
}

#[test]
fn an_observation_outside_its_space_fails_the_check_at_its_return() {
    let anchor = "    return np.array([min(state.distance / 10.0, 1.0), np.cos(e), np.sin(e)])";
    assert!(V1.contains(anchor));
    // The distance unscaled: up to about 14 m in a space whose first bound is 1.
    let text = V1.replace(anchor, "    return np.array([state.distance, np.cos(e), np.sin(e)])");
    let line = text.lines().position(|l| l.contains("[state.distance,")).unwrap() as u32 + 1;
    let report = check_env(env(ScriptKind::ReachGoal, &text).as_mut());
    let finding = report
        .errors
        .iter()
        .find(|f| f.check.ends_with("_obs_in_space"))
        .unwrap_or_else(|| panic!("{}", report.to_text()));
    assert_eq!(finding.location.map(|l| l.line), Some(line), "{}", finding.message);
}

#[test]
fn bad_results_point_at_the_return() {
    let text = "observation_space = spaces.Box(low=-1.0, high=1.0, shape=(2,))\n\
                action_space = spaces.Discrete(2)\n\
                def reset(self, seed=None, options=None):\n    return np.zeros(3), {}\n\
                def step(self, action):\n    return np.zeros(2), float(\"nan\"), False, False, {}\n";
    let mut e = env(ScriptKind::Env, text);
    let err = e.reset(Some(0), None).unwrap_err();
    let EnvError::Script(s) = err else { panic!("{err:?}") };
    assert_eq!(
        (s.code.as_str(), s.location.map(|l| l.line)),
        ("result", Some(4)),
        "{}",
        s.text()
    );
    assert!(s.message.contains("3 números"), "{}", s.message);
}

#[test]
fn nan_rewards_and_syntax_errors_are_located() {
    let text = "observation_space = spaces.Box(low=-1.0, high=1.0, shape=(2,))\n\
                action_space = spaces.Discrete(2)\n\
                def reset(self, seed=None, options=None):\n    return np.zeros(2), {}\n\
                def step(self, action):\n    r = float(\"nan\")\n    return np.zeros(2), r, False, False, {}\n";
    let mut e = env(ScriptKind::Env, text);
    e.reset(Some(0), None).unwrap();
    let EnvError::Script(s) = e.step(Action::Discrete(1)).unwrap_err() else {
        panic!()
    };
    assert_eq!(
        (s.code.as_str(), s.location.map(|l| l.line)),
        ("result", Some(7)),
        "{}",
        s.text()
    );

    let bad = "import numpy as np\ndef reset(self):\n    pass\n";
    let Err(EnvError::Script(s)) = make_env(&source(ScriptKind::Env, bad)) else {
        panic!()
    };
    assert_eq!(
        (s.code.as_str(), s.location.map(|l| l.line)),
        ("syntax", Some(1)),
        "{}",
        s.text()
    );
    assert!(s.message.contains("import"), "{}", s.message);
}

#[test]
fn the_same_seed_gives_the_same_episode_and_print_is_captured() {
    let text = format!("{ROBO}\ndef _unused():\n    pass\n");
    let mut a = env(ScriptKind::Env, &text);
    let mut b = env(ScriptKind::Env, &text);
    assert_eq!(a.reset(Some(3), None).unwrap().0, b.reset(Some(3), None).unwrap().0);
    assert_ne!(a.reset(Some(4), None).unwrap().0, b.reset(Some(3), None).unwrap().0);

    let printing = ROBO.replace(
        "    self.steps += 1\n",
        "    self.steps += 1\n    print(\"passo\", self.steps)\n",
    );
    let mut p = env(ScriptKind::Env, &printing);
    p.reset(Some(0), None).unwrap();
    for _ in 0..3 {
        p.step(Action::Box(&[0.5, 0.0])).unwrap();
    }
    assert_eq!(p.prints(), vec!["passo 1", "passo 2", "passo 3"]);
}

/// A whole env with a 1-number observation, `max_episode_steps` long enough never to truncate,
/// and `body` as `step`'s body before it returns `obs, reward, False, False, {}`.
fn kept_env(init: &str, body: &str) -> Box<dyn Env> {
    let text = format!(
        "observation_space = spaces.Box(low=-1e9, high=1e9, shape=(1,))\n\
         action_space = spaces.Discrete(2)\n\
         max_episode_steps = 1000000\n\
         def __init__(self):\n{init}\n\
         def reset(self, seed=None, options=None):\n    return np.zeros(1), {{}}\n\
         def step(self, action):\n{body}\n    return np.array([obs]), reward, False, False, {{}}\n"
    );
    let mut e = env(ScriptKind::Env, &text);
    e.reset(Some(0), None).unwrap();
    e
}

#[test]
fn self_and_its_aliases_are_kept_from_step_to_step_through_collections() {
    // Each step leaves ~20 KB of garbage, so the session's heap is collected every few dozen
    // steps; what self keeps, and that two of its names are one list, survive each collection.
    let mut e = kept_env(
        "    self.n = 0\n    self.history = []\n    self.same = self.history",
        "    garbage = [float(i) for i in range(2000)]\n    self.n += 1\n    self.history.append(self.n)\n    \
         obs = len(self.same)\n    reward = float(self.history[-1] + garbage[1])",
    );
    let steps = 3 * (session::COLLECT_AT / 20_000);
    for n in 1..=steps {
        let s = e.step(Action::Discrete(0)).unwrap();
        assert_eq!((s.obs[0], s.reward), (n as f32, n as f64 + 1.0), "step {n}");
    }
}

#[test]
fn ticks_are_a_budget_per_call_not_per_env() {
    // 60 % of the tick budget in each step: a budget summed over calls would stop the second.
    let loops = Limits::default().ticks * 6 / 10;
    let mut e = kept_env(
        "    self.n = 0",
        &format!("    for i in range({loops}):\n        pass\n    self.n += 1\n    obs = self.n\n    reward = 0.0"),
    );
    for n in 1..=5 {
        assert_eq!(e.step(Action::Discrete(0)).unwrap().obs[0], n as f32);
    }
}

#[test]
fn a_self_that_grows_every_step_is_stopped_at_the_heap_limit() {
    let mut e = kept_env(
        "    self.log = []",
        "    self.log.append(\"x\" * 1000)\n    obs = len(self.log)\n    reward = 0.0",
    );
    // 1 KB a step: the limit is reached within twice its size in steps, whatever the overheads.
    let most = 2 * Limits::default().heap_bytes / 1000;
    let error = (0..most).find_map(|_| match e.step(Action::Discrete(0)) {
        Ok(_) => None,
        Err(EnvError::Script(s)) => Some(s),
        Err(other) => panic!("{other}"),
    });
    let error = error.expect("the limit stops a self that grows without end");
    assert_eq!(error.code, "memory", "{}", error.text());
    assert!(error.message.contains("step"), "{}", error.message);
}

#[test]
fn after_a_failed_step_the_env_resets_and_steps_again() {
    let mut e = kept_env(
        "    self.n = 0",
        "    self.n += 1\n    if action == 1:\n        fail(\"ação recusada\")\n    obs = self.n\n    reward = 0.0",
    );
    assert!(matches!(e.step(Action::Discrete(1)), Err(EnvError::Script(s)) if s.code == "exception"));
    e.reset(Some(1), None).unwrap();
    // What the failed step changed before it failed stays, as a Python exception leaves it.
    assert_eq!(e.step(Action::Discrete(0)).unwrap().obs[0], 2.0);
}
