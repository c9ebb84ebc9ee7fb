//! Real Stable-Baselines3 `model.save()` zips (`tests/fixtures/sb3/`, written by
//! `make_fixtures.py`), read without unpickling and evaluated on Reforço's envs.
//!
//! The main check: SB3's PPO on CartPole-v1, evaluated by SB3's own `evaluate_policy` on 20 seeds
//! and by ours from the same start states, scores the same. Our CartPole reproduces Gymnasium's
//! dynamics bit for bit from a given state, but a seed gives other start states than Gymnasium's
//! (another RNG), so each episode starts from the state Gymnasium's `reset(seed)` drew, recorded
//! in the fixture.

use std::io::{Cursor, Read, Write};

use reforco::rl::env::MakeOptions;
use reforco::rl::eval::{evaluate_episodes, evaluate_on_seeds, EpisodeStart, PolicyAgent, RandomAgent};
use reforco::rl::sb3::{matching_envs, read_sb3_zip, resolve_env, Sb3Error, MAX_UPLOAD_BYTES};
use serde_json::{json, Value};

fn fixture(name: &str) -> Vec<u8> {
    let path = format!("{}/tests/fixtures/sb3/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}; run tests/fixtures/sb3/make_fixtures.py"))
}

fn expected() -> Value {
    serde_json::from_slice(&fixture("ppo_cartpole_expected.json")).unwrap()
}

/// A float64 from its big-endian bits in hex, as the fixture writes initial states.
fn f64_hex(v: &Value) -> f64 {
    f64::from_bits(u64::from_str_radix(v.as_str().unwrap(), 16).unwrap())
}

/// The message is Portuguese, and tells the student what to do next.
fn assert_helpful(e: &Sb3Error, code: &str) {
    assert_eq!(e.code(), code, "{e:?}");
    let msg = e.to_string();
    let portuguese = [" não ", " o ", " um ", " de ", "ção", "ões"];
    assert!(
        portuguese.iter().filter(|w| msg.contains(*w)).count() >= 2,
        "not Portuguese: {msg}"
    );
    let actions = ["Envie", "envie", "Treine", "treine", "Salve", "escolha", "Escolha"];
    assert!(actions.iter().any(|w| msg.contains(w)), "says nothing to do: {msg}");
}

#[test]
fn ppo_cartpole_scores_what_sb3_scores_on_the_same_starts() {
    let model = read_sb3_zip(&fixture("ppo_cartpole.zip")).unwrap();
    assert_eq!(model.algorithm, "PPO");
    assert_eq!(matching_envs(&model), ["CartPole-v1"]);
    assert_eq!(resolve_env(&model, None).unwrap(), "CartPole-v1");
    assert_eq!(resolve_env(&model, Some("CartPole-v1")).unwrap(), "CartPole-v1");

    let fx = expected();
    let episodes = fx["episodes"].as_array().unwrap();
    assert_eq!(episodes.len(), 20);
    let starts: Vec<EpisodeStart> = episodes
        .iter()
        .map(|e| EpisodeStart {
            seed: e["seed"].as_u64().unwrap(),
            options: Some(json!({
                "init_state": e["init_state_f64_hex"].as_array().unwrap().iter().map(f64_hex).collect::<Vec<_>>()
            })),
        })
        .collect();
    let mut agent = PolicyAgent::new(&model.policy, true, 0);
    let ours = evaluate_episodes(&mut agent, "CartPole-v1", &MakeOptions::default(), &starts, 0).unwrap();

    let sb3: Vec<f64> = episodes.iter().map(|e| e["reward"].as_f64().unwrap()).collect();
    let sb3_mean = fx["mean_reward"].as_f64().unwrap();
    let same = ours.episode_rewards.iter().zip(&sb3).filter(|(a, b)| a == b).count();
    let report = format!(
        "ours {:.2} vs SB3 {sb3_mean:.2}; {same}/20 episodes equal\n ours {:?}\n SB3  {sb3:?}",
        ours.mean_reward, ours.episode_rewards
    );
    // Below 500 on every episode: the policy drops the pole, so equality is not a ceiling effect.
    assert!(
        sb3.iter().all(|r| *r < 500.0) && sb3_mean > 100.0 && sb3_mean < 300.0,
        "{report}"
    );
    assert!((ours.mean_reward - sb3_mean).abs() <= 0.01 * sb3_mean, "{report}");
    // Same weights, same start, bit-exact dynamics: every episode should be the same; a single
    // flip of a near-tie argmax between torch's and our float rounding could change one.
    assert!(same >= 19, "{report}");
    println!("{report}");
}

#[test]
fn the_server_path_evaluates_on_its_own_seeds() {
    let model = read_sb3_zip(&fixture("ppo_cartpole.zip")).unwrap();
    let env_id = resolve_env(&model, None).unwrap();
    let seeds = [987_654_321u64, 5, 77, 2_024, 31_337, 8, 13, 21];
    let opts = MakeOptions::default();
    let trained = evaluate_on_seeds(&mut PolicyAgent::new(&model.policy, true, 0), env_id, &opts, &seeds, 0).unwrap();
    let random = evaluate_on_seeds(&mut RandomAgent::new(0), env_id, &opts, &seeds, 0).unwrap();
    assert_eq!(trained.episode_rewards.len(), seeds.len());
    // The SB3 policy balances for hundreds of steps where chance manages a couple of dozen.
    assert!(trained.mean_reward > 150.0, "{}", trained.mean_reward);
    assert!(random.mean_reward < 50.0, "{}", random.mean_reward);
}

#[test]
fn a2c_is_not_ppo() {
    let e = read_sb3_zip(&fixture("a2c_cartpole.zip")).unwrap_err();
    assert_eq!(
        e,
        Sb3Error::NotPpo {
            algorithm: "A2C".into()
        }
    );
    assert_helpful(&e, "upload_not_ppo");
    assert!(e.to_string().contains("A2C") && e.to_string().contains("PPO(\"MlpPolicy\", env)"));
}

#[test]
fn pendulum_matches_no_hosted_env() {
    let model = read_sb3_zip(&fixture("ppo_pendulum.zip")).unwrap();
    assert!(matching_envs(&model).is_empty());
    let e = resolve_env(&model, None).unwrap_err();
    assert!(matches!(e, Sb3Error::NoMatchingEnv { .. }), "{e:?}");
    assert_helpful(&e, "upload_spaces");
    assert!(e.to_string().contains("Box(-2.0, 2.0, (1,))"), "{e}");
    assert!(e.to_string().contains("CartPole-v1"), "{e}");

    let e = resolve_env(&model, Some("CartPole-v1")).unwrap_err();
    assert_helpful(&e, "upload_spaces");
    let msg = e.to_string();
    // Both spaces named: the model's and the env's.
    assert!(msg.contains("Box([-1.0, -1.0, -8.0], [1.0, 1.0, 8.0], (3,))"), "{msg}");
    assert!(
        msg.contains("Box([-4.8, -inf, -0.41887903, -inf], [4.8, inf, 0.41887903, inf], (4,))"),
        "{msg}"
    );
    assert!(msg.contains("Discrete(2)"), "{msg}");

    let e = resolve_env(&model, Some("Pendulum-v1")).unwrap_err();
    assert_eq!(e.code(), "upload_unknown_env");
}

#[test]
fn a_truncated_upload_is_corrupt() {
    let zip = fixture("ppo_cartpole.zip");
    let e = read_sb3_zip(&zip[..zip.len() / 2]).unwrap_err();
    assert!(matches!(e, Sb3Error::Corrupt { .. }), "{e:?}");
    assert_helpful(&e, "upload_corrupt");
}

#[test]
fn random_bytes_are_not_a_zip() {
    // A fixed pseudo-random sequence (xorshift), 10 KB.
    let mut x = 0x2545_f491_4f6c_dd1du64;
    let bytes: Vec<u8> = (0..10_000)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x as u8
        })
        .collect();
    let e = read_sb3_zip(&bytes).unwrap_err();
    assert_eq!(e, Sb3Error::NotAZip);
    assert_helpful(&e, "upload_not_zip");
    assert_eq!(read_sb3_zip(b"").unwrap_err(), Sb3Error::NotAZip);
}

#[test]
fn a_zip_without_policy_pth_is_not_sb3() {
    let zip = fixture("ppo_cartpole.zip");
    let mut archive = zip::ZipArchive::new(Cursor::new(&zip[..])).unwrap();
    let mut out = zip::ZipWriter::new(Cursor::new(Vec::new()));
    for i in 0..archive.len() {
        let mut f = archive.by_index(i).unwrap();
        if f.name() == "policy.pth" {
            continue;
        }
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).unwrap();
        out.start_file(f.name(), zip::write::SimpleFileOptions::default())
            .unwrap();
        out.write_all(&bytes).unwrap();
    }
    let without = out.finish().unwrap().into_inner();
    let e = read_sb3_zip(&without).unwrap_err();
    assert_eq!(
        e,
        Sb3Error::NotSb3 {
            missing: vec!["o arquivo policy.pth".into()]
        }
    );
    assert_helpful(&e, "upload_not_sb3");
    assert!(e.to_string().contains("policy.pth"));
}

#[test]
fn an_upload_over_the_limit_is_refused_before_reading() {
    let mut big = fixture("ppo_cartpole.zip");
    big.resize(MAX_UPLOAD_BYTES as usize + 1, 0);
    let e = read_sb3_zip(&big).unwrap_err();
    assert_eq!(
        e,
        Sb3Error::TooLarge {
            size: MAX_UPLOAD_BYTES + 1,
            limit: MAX_UPLOAD_BYTES
        }
    );
    assert_helpful(&e, "upload_too_large");
    assert!(e.to_string().contains("5 MB"), "{e}");
}
