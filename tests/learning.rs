//! PPO learns: short runs on both kinds of action space must reach levels a broken gradient,
//! a sign error or a bad bootstrap would never reach. (The full figures are in bench/.)

use reforco::rl::env::MakeOptions;
use reforco::rl::eval::{evaluate_policy, PolicyAgent, RandomAgent};
use reforco::rl::logger::{CancelToken, NoObserver};
use reforco::rl::ppo::{preset, Ppo, Preset};

fn train(env: &str, steps: u64, seed: u64) -> Ppo {
    let mut config = preset(Preset::Tuned, env);
    config.seed = seed;
    let mut ppo = Ppo::new(env, MakeOptions::default(), config).unwrap();
    ppo.learn(steps, &mut NoObserver, &CancelToken::new(), None).unwrap();
    ppo
}

#[test]
fn cartpole_tuned_balances_after_50k_steps() {
    let ppo = train("CartPole-v1", 50_000, 0);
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
    let ppo = train("ReachGoal-v1", 30_000, 1);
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
