//! The `reforco` binary, driven as a user would: train with every output switched on, resume,
//! evaluate, replay, check an env.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

fn reforco(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_reforco"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn train_writes_model_logs_checkpoints_and_tensorboard_then_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("m.safetensors");
    let log = dir.path().join("log.jsonl");
    let tb = dir.path().join("tb");
    let ckpt = dir.path().join("ckpt");
    let common = [
        "--env",
        "CartPole-v1",
        "--timesteps",
        "2048",
        "--seed",
        "1",
        "--log-interval",
        "0",
    ];
    let mut args: Vec<&str> = vec!["train"];
    args.extend(common);
    args.extend(["--out", p(&model), "--log-json", p(&log), "--tensorboard-log", p(&tb)]);
    args.extend([
        "--checkpoint-every",
        "1024",
        "--checkpoint-dir",
        p(&ckpt),
        "--n_steps",
        "256",
        "--batch_size",
        "64",
    ]);
    let (ok, _, err) = reforco(&args);
    assert!(ok, "{err}");
    assert!(model.exists());

    let lines: Vec<Value> = std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 8, "one record per rollout of 256 steps");
    for key in [
        "time/total_timesteps",
        "time/fps",
        "rollout/ep_rew_mean",
        "rollout/ep_len_mean",
        "train/policy_gradient_loss",
        "train/value_loss",
        "train/entropy_loss",
        "train/approx_kl",
        "train/clip_fraction",
        "train/explained_variance",
        "train/learning_rate",
    ] {
        assert!(lines[7].get(key).is_some(), "missing {key} in {}", lines[7]);
    }
    assert_eq!(lines[7]["time/total_timesteps"], 2048.0);
    assert!(tb.join("PPO_1").is_dir());
    assert!(std::fs::read_dir(tb.join("PPO_1")).unwrap().any(|e| e
        .unwrap()
        .file_name()
        .to_string_lossy()
        .starts_with("events.out.tfevents.")));

    let first = ckpt.join("ppo_model_1024_steps.safetensors");
    assert!(first.exists() && ckpt.join("ppo_model_2048_steps.safetensors").exists());
    let resumed_log = dir.path().join("resumed.jsonl");
    let resumed_model = dir.path().join("r.safetensors");
    let (ok, _, err) = reforco(&[
        "train",
        "--resume",
        p(&first),
        "--timesteps",
        "2048",
        "--log-interval",
        "0",
        "--out",
        p(&resumed_model),
        "--log-json",
        p(&resumed_log),
    ]);
    assert!(ok, "{err}");
    let resumed: Vec<Value> = std::fs::read_to_string(&resumed_log)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(
        resumed.first().unwrap()["time/total_timesteps"],
        1280.0,
        "the curve goes on from the checkpoint"
    );
    assert_eq!(resumed.first().unwrap()["time/iterations"], 5.0);

    let (ok, out, err) = reforco(&["eval", "--model", p(&model), "--episodes", "3", "--seed", "5"]);
    assert!(ok, "{err}");
    let summary: Value = serde_json::from_str(&out).unwrap();
    for key in [
        "mean_reward",
        "std_reward",
        "success_rate",
        "episode_rewards",
        "episode_lengths",
    ] {
        assert!(summary.get(key).is_some(), "missing {key}");
    }
    assert_eq!(summary["episode_rewards"].as_array().unwrap().len(), 3);
}

#[test]
fn invalid_hyperparameters_are_refused_by_name() {
    let (ok, _, err) = reforco(&["train", "--env", "CartPole-v1", "--gamma", "1.5", "--timesteps", "10"]);
    assert!(!ok);
    assert!(err.contains("gamma"), "{err}");
    let (ok, _, err) = reforco(&[
        "train",
        "--env",
        "CartPole-v1",
        "--batch_size",
        "4096",
        "--timesteps",
        "10",
    ]);
    assert!(!ok);
    assert!(err.contains("batch_size") && err.contains("2048"), "{err}");
    let (ok, _, err) = reforco(&["train", "--env", "Nope-v0"]);
    assert!(!ok);
    assert!(err.contains("CartPole-v1"), "lists the envs that exist: {err}");
}

#[test]
fn replay_prints_one_line_per_step_from_the_given_state() {
    let (ok, out, err) = reforco(&[
        "replay",
        "--env",
        "CartPole-v1",
        "--init-state",
        "0,0,0.2,0",
        "--actions",
        "0,0,0,0,0,0",
    ]);
    assert!(ok, "{err}");
    let lines: Vec<Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines[0]["obs"][2], 0.2f32 as f64);
    assert_eq!(lines.len(), 7);
    assert_eq!(lines[1]["reward"], 1.0);
    // θ = 0.2 is just inside 12°; pushing left tips it further within six steps.
    assert!(lines.iter().skip(1).any(|l| l["terminated"] == true));
}

#[test]
fn check_env_passes_cartpole_and_fails_the_course_original() {
    let (ok, out, _) = reforco(&["check-env", "--env", "CartPole-v1"]);
    assert!(ok, "{out}");
    let (ok, out, _) = reforco(&[
        "check-env",
        "--env",
        "ReachGoal-v0",
        "--kwargs",
        r#"{"unseeded_rng": true}"#,
        "--json",
    ]);
    assert!(!ok);
    let report: Value = serde_json::from_str(&out).unwrap();
    assert!(
        report["errors"]
            .as_array()
            .unwrap()
            .iter()
            .any(|e| e["check"] == "reset_determinism"),
        "{report}"
    );
}

/// `--eval-freq`/`--stop-at-reward`, SB3's `EvalCallback` and `StopTrainingOnRewardThreshold`: the run
/// stops once its evaluations reach the threshold, says so, logs `eval/mean_reward`, and leaves the best
/// model beside the model; a bad value is refused by name.
#[test]
fn train_stops_when_its_evaluations_reach_the_threshold() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("m.safetensors");
    let log = dir.path().join("log.jsonl");
    let (ok, _, err) = reforco(&[
        "train",
        "--env",
        "CartPole-v1",
        "--preset",
        "tuned",
        "--timesteps",
        "100000",
        "--eval-freq",
        "500",
        "--n-eval-episodes",
        "5",
        "--stop-at-reward",
        "500",
        "--log-interval",
        "0",
        "--out",
        p(&model),
        "--log-json",
        p(&log),
    ]);
    assert!(ok, "{err}");
    assert!(err.contains("resolvido: eval/mean_reward 500.0"), "{err}");
    assert!(dir.path().join("best_model.safetensors").exists());
    let records: Vec<Value> = std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let last = records.last().unwrap();
    assert_eq!(last["eval/mean_reward"], 500.0);
    assert!(last["time/total_timesteps"].as_f64().unwrap() < 100_000.0);
    assert!(records.iter().filter(|r| r.get("eval/mean_reward").is_some()).count() >= 1);

    let (ok, _, err) = reforco(&[
        "train",
        "--env",
        "CartPole-v1",
        "--n-eval-episodes",
        "0",
        "--out",
        p(&model),
    ]);
    assert!(!ok && err.contains("n_eval_episodes"), "{err}");
}

#[test]
fn a_weak_instructor_token_stops_the_server_before_it_listens() {
    use reforco::web::configuration::{MIN_INSTRUCTOR_TOKEN_CHARS, MIN_INSTRUCTOR_TOKEN_DISTINCT};
    let dir = tempfile::tempdir().unwrap();
    for weak in ["curto", "abababababababababab"] {
        let (ok, _, err) = reforco(&[
            "serve",
            "--addr",
            "127.0.0.1:0",
            "--data-dir",
            p(dir.path()),
            "--instructor-token",
            weak,
        ]);
        assert!(!ok, "{weak}: {err}");
        assert!(
            err.contains(&format!("{MIN_INSTRUCTOR_TOKEN_CHARS} caracteres"))
                && err.contains(&format!("{MIN_INSTRUCTOR_TOKEN_DISTINCT} caracteres diferentes")),
            "{weak}: {err}"
        );
        assert!(!err.contains(weak), "a refused secret is not printed: {err}");
    }
    assert!(
        !dir.path().join("reforco.sqlite3").exists(),
        "nothing started: {:?}",
        std::fs::read_dir(dir.path()).unwrap().collect::<Vec<_>>()
    );
}
