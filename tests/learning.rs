//! PPO learns: short runs on both kinds of action space must reach levels a broken gradient,
//! a sign error or a bad bootstrap would never reach. (The full figures are in bench/.)

use reforco::rl::env::MakeOptions;
use reforco::rl::eval::{evaluate_policy, PolicyAgent, RandomAgent};
use reforco::rl::logger::{CancelToken, NoObserver};
use reforco::rl::ppo::{preset, Ppo, Preset};
use reforco::rl::script::{ScriptKind, ScriptSource};

const REWARD_V0: &str = include_str!("../lessons/scripts/recompensa_v0.py");
const REWARD_V1: &str = include_str!("fixtures/scripts/recompensa_v1.py");

fn train(env: &str, options: MakeOptions, p: Preset, steps: u64, seed: u64) -> Ppo {
    let mut config = preset(p, env);
    config.seed = seed;
    let mut ppo = Ppo::new(env, options, config).unwrap();
    ppo.learn(steps, &mut NoObserver, &CancelToken::new(), None, None)
        .unwrap();
    ppo
}

/// A student's observation-and-reward script over ReachGoal's robot.
fn reach_goal_hooks(env_id: &str, source: &str) -> MakeOptions {
    MakeOptions::script(ScriptSource {
        env_id: env_id.into(),
        kind: ScriptKind::ReachGoal,
        source: source.into(),
    })
}

#[test]
fn cartpole_tuned_balances_after_50k_steps() {
    let ppo = train("CartPole-v1", MakeOptions::default(), Preset::Tuned, 50_000, 0);
    let mut agent = PolicyAgent::new(&ppo.policy, true, 0);
    let result = evaluate_policy(&mut agent, "CartPole-v1", &MakeOptions::default(), 10, 123, 0).unwrap();
    let random = evaluate_policy(
        &mut RandomAgent::new(0),
        "CartPole-v1",
        &MakeOptions::default(),
        10,
        123,
        0,
    )
    .unwrap();
    assert!(
        result.mean_reward >= 400.0,
        "mean {} (random {})",
        result.mean_reward,
        random.mean_reward
    );
}

#[test]
fn reach_goal_v1_tuned_reaches_most_goals_after_30k_steps() {
    let ppo = train("ReachGoal-v1", MakeOptions::default(), Preset::Tuned, 30_000, 1);
    let mut agent = PolicyAgent::new(&ppo.policy, true, 0);
    let result = evaluate_policy(&mut agent, "ReachGoal-v1", &MakeOptions::default(), 200, 5000, 0).unwrap();
    assert!(
        result.success_rate.unwrap() >= 0.85,
        "success {:?}",
        result.success_rate
    );
    assert!(
        ppo.policy.mean_std().unwrap() < 1.0,
        "the Gaussian narrowed as it learned"
    );
}

/// Lesson 06's claim, on scripts: the same robot learns with v1's observation and reward and not
/// with v0's, as the native envs do. Natively, `course` PPO after 200k steps (200 episodes from
/// seed 5000) reaches 94.5–97.5 % on ReachGoal-v1 on seeds 0–9, and 0–29 % on ReachGoal-v0 on
/// seeds 0–29 (median 4 %, above 25 % once). The scripts train step for step as the native envs
/// do, so each script's success is its native env's, on this machine; a CPU with other SIMD
/// kernels rounds differently and trains like another seed, which the v0 bound allows for.
#[test]
fn reach_goal_scripts_learn_with_v1s_reward_and_not_with_v0s_after_200k_course_steps() {
    let success = |env_id: &str, options: MakeOptions| {
        let ppo = train(env_id, options.clone(), Preset::Course, 200_000, 0);
        let mut agent = PolicyAgent::new(&ppo.policy, true, 0);
        let result = evaluate_policy(&mut agent, env_id, &options, 200, 5000, 0).unwrap();
        result.success_rate.expect("the robot reports its success")
    };
    let v1 = success(
        "meu/RecompensaV1-v1",
        reach_goal_hooks("meu/RecompensaV1-v1", REWARD_V1),
    );
    let v0 = success(
        "meu/RecompensaV0-v1",
        reach_goal_hooks("meu/RecompensaV0-v1", REWARD_V0),
    );
    let native = [
        success("ReachGoal-v1", MakeOptions::default()),
        success("ReachGoal-v0", MakeOptions::default()),
    ];
    assert!(
        v1 >= 0.90 && v0 <= 0.30,
        "success with v1's observation and reward {v1}, with v0's {v0}"
    );
    assert_eq!([v1, v0], native, "the scripts learn as the native envs do");
}
