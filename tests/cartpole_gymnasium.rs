//! Replays reference CartPole-v1 trajectories recorded from Gymnasium
//! (`tests/fixtures/cartpole_gymnasium.json`, written by `tests/fixtures/gen_cartpole.py`) and
//! checks that Reforço's `CartPole-v1` gives bit-identical observations and the same rewards,
//! `terminated` and `truncated` flags.

use reforco::rl::env::{make, Env, EnvError, MakeOptions};
use reforco::rl::space::Action;
use serde_json::{json, Map, Value};

fn fixture() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/cartpole_gymnasium.json");
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {path}: {e}; run tests/fixtures/gen_cartpole.py"));
    serde_json::from_str(&text).expect("fixture is valid JSON")
}

fn make_cartpole(kwargs: &Map<String, Value>) -> Box<dyn Env> {
    make(
        "CartPole-v1",
        &MakeOptions {
            kwargs: kwargs.clone(),
            ..MakeOptions::default()
        },
    )
    .expect("CartPole-v1 builds")
}

/// The initial state from its float64 bit patterns (exact, unlike decimal parsing).
fn init_state(case: &Value) -> Vec<f64> {
    case["init_state_f64_hex"]
        .as_array()
        .expect("init_state_f64_hex")
        .iter()
        .map(|h| f64::from_bits(u64::from_str_radix(h.as_str().unwrap(), 16).unwrap()))
        .collect()
}

/// A float32 written as the exact value of the float32, or "nan" / "inf" / "-inf" (see the
/// generator).
fn f32s(v: &Value) -> Vec<f32> {
    v.as_array()
        .expect("array of numbers")
        .iter()
        .map(|x| match x {
            Value::String(s) if s == "nan" => f32::NAN,
            Value::String(s) if s == "inf" => f32::INFINITY,
            Value::String(s) if s == "-inf" => f32::NEG_INFINITY,
            _ => x.as_f64().expect("number") as f32,
        })
        .collect()
}

/// Bit-identical values; any NaN matches any NaN (payloads are not part of the contract).
fn assert_obs_bits(got: &[f32], want: &[f32], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            g.to_bits() == w.to_bits() || (g.is_nan() && w.is_nan()),
            "{what}: obs[{i}] = {g:e} ({:#010x}), Gymnasium {w:e} ({:#010x})",
            g.to_bits(),
            w.to_bits()
        );
    }
}

#[test]
fn fixture_covers_what_it_should() {
    let fx = fixture();
    assert!(
        fx["gymnasium_version"].as_str().unwrap().starts_with("1."),
        "fixture recorded with Gymnasium 1.x"
    );
    let cases = fx["cases"].as_array().unwrap();
    let steps = |c: &Value| c["steps"].as_array().unwrap().clone();
    // A 500-step episode that truncates without terminating.
    assert!(cases.iter().any(|c| {
        let s = steps(c);
        s.len() == 500
            && s[499]["truncated"] == json!(true)
            && s[499]["terminated"] == json!(false)
            && s[..499].iter().all(|t| t["truncated"] == json!(false))
    }));
    // Steps after termination.
    assert!(cases.iter().any(|c| {
        let s = steps(c);
        s.windows(2)
            .any(|w| w[0]["terminated"] == json!(true) && w[1]["reward"] == json!(0.0))
    }));
    // A NaN state, which Gymnasium does not count as terminated.
    assert!(cases.iter().any(|c| {
        steps(c)
            .iter()
            .any(|t| t["obs"][0] == json!("nan") && t["terminated"] == json!(false))
    }));
    for key in ["sutton_barto_reward", "kinematics_integrator"] {
        assert!(cases.iter().any(|c| c["kwargs"].get(key).is_some()), "{key}");
    }
}

#[test]
fn matches_gymnasium_bit_for_bit() {
    let fx = fixture();
    let cases = fx["cases"].as_array().unwrap();
    assert!(cases.len() >= 10);
    let mut total_steps = 0;
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let kwargs = case["kwargs"].as_object().unwrap();
        let mut env = make_cartpole(kwargs);
        let state = init_state(case);
        // The decimals written beside the bits are the same numbers, up to serde_json's decimal
        // parsing, which (without its `float_roundtrip` feature) may be one ulp off: why the
        // test takes the bits.
        let decimals = case["init_state"].as_array().unwrap();
        for (s, d) in state.iter().zip(decimals) {
            let d = d.as_f64().unwrap();
            assert!(s.to_bits().abs_diff(d.to_bits()) <= 1, "{name}: init_state {s} vs {d}");
        }
        let options = json!({ "init_state": state });
        let (obs, _) = env.reset(Some(0), Some(&options)).unwrap();
        assert_obs_bits(&obs, &f32s(&case["reset_obs"]), &format!("{name} reset"));

        let actions = case["actions"].as_array().unwrap();
        let steps = case["steps"].as_array().unwrap();
        assert_eq!(actions.len(), steps.len(), "{name}");
        for (i, (a, want)) in actions.iter().zip(steps).enumerate() {
            let what = format!("{name} step {}", i + 1);
            let a = a.as_u64().unwrap() as usize;
            let got = env.step(Action::Discrete(a)).unwrap();
            assert_obs_bits(&got.obs, &f32s(&want["obs"]), &what);
            assert_eq!(
                got.reward.to_bits(),
                want["reward"].as_f64().unwrap().to_bits(),
                "{what}: reward {} vs {}",
                got.reward,
                want["reward"]
            );
            assert_eq!(
                got.terminated,
                want["terminated"].as_bool().unwrap(),
                "{what}: terminated"
            );
            assert_eq!(got.truncated, want["truncated"].as_bool().unwrap(), "{what}: truncated");
            total_steps += 1;
        }
    }
    assert!(total_steps > 500);
}

#[test]
fn invalid_action_is_an_error_where_gymnasium_asserts() {
    let fx = fixture();
    let a = fx["invalid_action"]["action"].as_u64().unwrap() as usize;
    assert!(fx["invalid_action"]["gymnasium"]
        .as_str()
        .unwrap()
        .starts_with("AssertionError"));
    let mut env = make_cartpole(&Map::new());
    let (obs0, _) = env.reset(Some(1), None).unwrap();
    match env.step(Action::Discrete(a)) {
        Err(EnvError::InvalidAction { env: id, action, .. }) => {
            assert_eq!(id, "CartPole-v1");
            assert_eq!(action, a.to_string());
        }
        other => panic!("action {a} should be rejected, got {other:?}"),
    }
    assert!(matches!(
        env.step(Action::Box(&[0.5])),
        Err(EnvError::InvalidAction { .. })
    ));
    // The rejected actions did not advance the env: the next valid step matches a fresh env's.
    let mut fresh = make_cartpole(&Map::new());
    let (obs1, _) = fresh.reset(Some(1), None).unwrap();
    assert_eq!(obs0, obs1);
    let s0 = env.step(Action::Discrete(1)).unwrap();
    let s1 = fresh.step(Action::Discrete(1)).unwrap();
    assert_eq!(s0, s1);
}

#[test]
fn seeded_reset_is_reproducible_and_small() {
    let mut env = make_cartpole(&Map::new());
    let (a, _) = env.reset(Some(42), None).unwrap();
    // Steps in between must not matter: the seed restarts the stream.
    env.step(Action::Discrete(0)).unwrap();
    let (b, _) = env.reset(Some(42), None).unwrap();
    assert_eq!(a, b);
    let mut other = make_cartpole(&Map::new());
    assert_eq!(other.reset(Some(42), None).unwrap().0, a);
    assert!(a.iter().all(|v| *v > -0.05 && *v < 0.05), "{a:?}");

    let (c, _) = env.reset(Some(43), None).unwrap();
    assert_ne!(a, c);
    assert!(c.iter().all(|v| *v > -0.05 && *v < 0.05), "{c:?}");
    // Unseeded resets continue the stream, so they differ from each other.
    let (d, _) = env.reset(None, None).unwrap();
    let (e, _) = env.reset(None, None).unwrap();
    assert_ne!(d, e);
}
