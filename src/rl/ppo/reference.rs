//! The PPO loss written with candle's tensor ops and autograd: the reference that the fused pass
//! of [`super::policy`] is tested against, operation for operation as SB3's `PPO.train` writes it.

use candle_core::{DType, Device, Result, Tensor, Var, D};

use super::policy::{ActionKind, ActorCritic, LossCoefs, Minibatch};

/// The policy's parameters as candle `Var`s (SB3 state-dict order), and the loss on `mb`.
pub fn candle_loss(policy: &ActorCritic, mb: &Minibatch<'_>, c: LossCoefs) -> Result<(Vec<Var>, Tensor)> {
    let dev = Device::Cpu;
    let vars: Vec<Var> = policy
        .tensors()
        .iter()
        .map(|s| Var::from_slice(policy.tensor(s), s.shape.as_slice(), &dev))
        .collect::<Result<_>>()?;
    let by_name = |name: &str| -> &Var {
        let i = policy
            .tensors()
            .iter()
            .position(|s| s.name == name)
            .expect("tensor exists");
        &vars[i]
    };
    let b = mb.len();
    let obs = Tensor::from_slice(mb.obs, (b, policy.obs_dim), &dev)?;
    let mlp = |prefix: &str, head: &str| -> Result<Tensor> {
        let lin = |x: &Tensor, name: &str| -> Result<Tensor> {
            x.matmul(&by_name(&format!("{name}.weight")).t()?)?
                .broadcast_add(by_name(&format!("{name}.bias")))
        };
        let h = lin(&obs, &format!("{prefix}.0"))?.tanh()?;
        let h = lin(&h, &format!("{prefix}.2"))?.tanh()?;
        lin(&h, head)
    };
    let head = mlp("mlp_extractor.policy_net", "action_net")?;
    let values = mlp("mlp_extractor.value_net", "value_net")?.flatten_all()?;

    let (log_prob, entropy) = match &policy.kind {
        ActionKind::Categorical { .. } => {
            let logp_all = candle_nn::ops::log_softmax(&head, D::Minus1)?;
            let idx: Vec<u32> = mb.actions.iter().map(|a| *a as u32).collect();
            let idx = Tensor::from_vec(idx, (b, 1), &dev)?;
            let log_prob = logp_all.gather(&idx, 1)?.flatten_all()?;
            let entropy = (logp_all.exp()? * &logp_all)?.sum(1)?.neg()?;
            (log_prob, entropy)
        }
        ActionKind::Gaussian { .. } => {
            let d = policy.kind.head_dim();
            let log_std = by_name("log_std").as_tensor().reshape((1, d))?;
            let actions = Tensor::from_slice(mb.actions, (b, d), &dev)?;
            let var = (log_std.clone() * 2.0)?.exp()?;
            let sq = (actions - &head)?.sqr()?;
            let half_log_2pi = 0.5 * (2.0 * std::f64::consts::PI).ln();
            let lp = ((sq.broadcast_div(&(var * 2.0)?)?.neg()?.broadcast_sub(&log_std))? - half_log_2pi)?;
            let ent = (log_std + (0.5 + half_log_2pi))?.sum_all()?.broadcast_as(b)?;
            (lp.sum(1)?, ent)
        }
    };

    let mut adv = Tensor::from_slice(mb.advantages, b, &dev)?;
    if c.normalize_advantage && b > 1 {
        let mean = adv.mean_all()?;
        let centred = adv.broadcast_sub(&mean)?;
        let std = (centred.sqr()?.sum_all()? / (b as f64 - 1.0))?.sqrt()?;
        adv = centred.broadcast_div(&(std + 1e-8)?)?;
    }
    let old_log_prob = Tensor::from_slice(mb.old_log_prob, b, &dev)?;
    let ratio = (&log_prob - old_log_prob)?.exp()?;
    let surr1 = (&adv * &ratio)?;
    let clipped = ratio.clamp(1.0 - c.clip_range, 1.0 + c.clip_range)?;
    let surr2 = (&adv * clipped)?;
    let policy_loss = surr1.minimum(&surr2)?.mean_all()?.neg()?;

    let returns = Tensor::from_slice(mb.returns, b, &dev)?;
    let values_pred = match c.clip_range_vf {
        None => values,
        Some(cv) => {
            let old = Tensor::from_slice(mb.old_values, b, &dev)?;
            (&old + (values - &old)?.clamp(-cv, cv)?)?
        }
    };
    let value_loss = (returns - values_pred)?.sqr()?.mean_all()?;
    let entropy_loss = entropy.mean_all()?.neg()?;
    let loss = ((policy_loss + (entropy_loss * c.ent_coef as f64)?)? + (value_loss * c.vf_coef as f64)?)?;
    debug_assert_eq!(loss.dtype(), DType::F32);
    Ok((vars, loss))
}
