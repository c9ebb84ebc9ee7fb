//! SB3's `ActorCriticPolicy` for `MlpPolicy`: separate policy and value MLPs (64-64, tanh), an
//! action head, a value head, and the action distribution.
//!
//! - Init (SB3's `ortho_init=True`): orthogonal weights with gain √2 for hidden layers, 0.01 for
//!   the action head, 1 for the value head; zero biases; `log_std` = 0 (`log_std_init=0.0`).
//! - `Discrete(n)` → categorical over `n` logits; `Box` → diagonal Gaussian whose mean is the action
//!   head's output and whose `log_std` is a free parameter, independent of the state.
//!
//! All parameters live in one flat `f32` vector in PyTorch's layout, named as SB3's state dict
//! ([`ActorCritic::tensors`]); the optimiser and the gradient clip work on that vector.

use nalgebra::DMatrix;
use rand::Rng;
use rand_distr::StandardNormal;

use std::sync::OnceLock;

use super::mlp::{Mlp, Tape, GEMM_BATCH};
use crate::rl::rng::EnvRng;
use crate::rl::space::Space;

/// Hidden layer sizes of SB3's default `net_arch` for PPO: `dict(pi=[64, 64], vf=[64, 64])`.
pub const HIDDEN: [usize; 2] = [64, 64];

const LOG_SQRT_2PI: f32 = 0.918_938_5;

/// The distribution over actions.
#[derive(Clone, Debug, PartialEq)]
pub enum ActionKind {
    /// Categorical over `n` actions.
    Categorical { n: usize },
    /// Diagonal Gaussian; sampled actions are clipped to `[low, high]` before `env.step`.
    Gaussian { low: Vec<f32>, high: Vec<f32> },
}

impl ActionKind {
    pub fn from_space(space: &Space) -> ActionKind {
        match space {
            Space::Discrete { n } => ActionKind::Categorical { n: *n },
            Space::Box { low, high, .. } => ActionKind::Gaussian {
                low: low.clone(),
                high: high.clone(),
            },
        }
    }

    /// Outputs of the action head: logits or means.
    pub fn head_dim(&self) -> usize {
        match self {
            ActionKind::Categorical { n } => *n,
            ActionKind::Gaussian { low, .. } => low.len(),
        }
    }

    /// Scalars per stored action: 1 (the index) or the action dimension.
    pub fn action_dim(&self) -> usize {
        match self {
            ActionKind::Categorical { .. } => 1,
            ActionKind::Gaussian { low, .. } => low.len(),
        }
    }
}

/// Where one named tensor sits in the flat parameter vector.
#[derive(Clone, Debug, PartialEq)]
pub struct TensorSlot {
    pub name: String,
    pub shape: Vec<usize>,
    pub offset: usize,
}

impl TensorSlot {
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The actor-critic: policy MLP + action head, value MLP + value head, and `log_std`.
#[derive(Clone, Debug)]
pub struct ActorCritic {
    pub obs_dim: usize,
    pub kind: ActionKind,
    /// `obs → 64 → 64 → head_dim`: `mlp_extractor.policy_net` then `action_net`.
    pub(crate) pi: Mlp,
    /// `obs → 64 → 64 → 1`: `mlp_extractor.value_net` then `value_net`.
    pub(crate) vf: Mlp,
    /// Offset of `log_std` (Gaussian only).
    pub(crate) log_std: Option<usize>,
    /// Every parameter, in the order of [`ActorCritic::tensors`]; changed only through
    /// [`ActorCritic::params_mut`], which drops `packed`.
    params: Vec<f32>,
    /// [`Mlp::pack`] of `pi` and of `vf`, made at the first small-batch forward after a change:
    /// once per rollout, not once per optimiser step (minibatches do not read it).
    packed: OnceLock<Packed>,
    slots: Vec<TensorSlot>,
}

/// The weights as a rollout's forward reads them.
#[derive(Clone, Debug)]
struct Packed {
    pi: Vec<f32>,
    vf: Vec<f32>,
}

/// The parameters, open for writing; the packed weights are dropped with it, to be packed again
/// by the next forward that needs them.
pub struct ParamsMut<'a>(&'a mut ActorCritic);

impl std::ops::Deref for ParamsMut<'_> {
    type Target = [f32];
    fn deref(&self) -> &[f32] {
        &self.0.params
    }
}

impl std::ops::DerefMut for ParamsMut<'_> {
    fn deref_mut(&mut self) -> &mut [f32] {
        &mut self.0.params
    }
}

impl Drop for ParamsMut<'_> {
    fn drop(&mut self) {
        self.0.packed.take();
    }
}

/// One action chosen during a rollout.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActOutput {
    pub value: f32,
    pub log_prob: f32,
}

/// A minibatch of rollout data, flattened row-major.
pub struct Minibatch<'a> {
    pub obs: &'a [f32],
    pub actions: &'a [f32],
    pub old_log_prob: &'a [f32],
    pub old_values: &'a [f32],
    pub advantages: &'a [f32],
    pub returns: &'a [f32],
}

impl Minibatch<'_> {
    pub fn len(&self) -> usize {
        self.old_log_prob.len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The coefficients of the PPO loss for one update.
#[derive(Clone, Copy, Debug)]
pub struct LossCoefs {
    pub clip_range: f32,
    pub clip_range_vf: Option<f32>,
    pub ent_coef: f32,
    pub vf_coef: f32,
    pub normalize_advantage: bool,
}

/// What one minibatch's loss reports, under SB3's logger names (without the `train/` prefix).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LossStats {
    pub policy_gradient_loss: f64,
    pub value_loss: f64,
    pub entropy_loss: f64,
    pub approx_kl: f64,
    pub clip_fraction: f64,
    pub loss: f64,
}

/// Scratch buffers of the fused pass, reused from one minibatch to the next.
#[derive(Default)]
pub struct Workspace {
    pi_tape: Tape,
    vf_tape: Tape,
    adv: Vec<f32>,
    d_head: Vec<f32>,
    d_value: Vec<f32>,
    log_probs: Vec<f32>,
}

fn orthogonal(rows: usize, cols: usize, gain: f32, rng: &mut EnvRng) -> Vec<f32> {
    // As torch.nn.init.orthogonal_: QR of a Gaussian matrix (transposed when wide), Q's columns
    // sign-corrected by diag(R), scaled by the gain.
    let (m, n) = if rows < cols { (cols, rows) } else { (rows, cols) };
    let a = DMatrix::<f64>::from_fn(m, n, |_, _| rng.sample(StandardNormal));
    let qr = a.qr();
    let (mut q, r) = (qr.q(), qr.r());
    for j in 0..n {
        if r[(j, j)] < 0.0 {
            q.column_mut(j).neg_mut();
        }
    }
    let q = if rows < cols { q.transpose() } else { q };
    // q is rows × cols; store row-major.
    let mut out = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        for j in 0..cols {
            out.push(q[(i, j)] as f32 * gain);
        }
    }
    out
}

impl ActorCritic {
    /// A freshly initialised policy for these spaces, with weights drawn from `rng`.
    pub fn new(observation_space: &Space, action_space: &Space, rng: &mut EnvRng) -> ActorCritic {
        let mut policy = Self::zeros(observation_space.flat_dim(), ActionKind::from_space(action_space));
        let gains = [2f32.sqrt(), 2f32.sqrt()];
        for (mlp, head_gain) in [(policy.pi.clone(), 0.01f32), (policy.vf.clone(), 1.0)] {
            for (l, layer) in mlp.layers.iter().enumerate() {
                let gain = gains.get(l).copied().unwrap_or(head_gain);
                let w = orthogonal(layer.n_out, layer.n_in, gain, rng);
                policy.params_mut()[layer.w..layer.w + w.len()].copy_from_slice(&w);
            }
        }
        policy
    }

    /// The architecture with every parameter 0 (log_std 0): the layout, to be filled by loading.
    pub fn zeros(obs_dim: usize, kind: ActionKind) -> ActorCritic {
        let head = kind.head_dim();
        let (pi, end) = Mlp::new(&[obs_dim, HIDDEN[0], HIDDEN[1], head], 0);
        let (vf, end) = Mlp::new(&[obs_dim, HIDDEN[0], HIDDEN[1], 1], end);
        let (log_std, len) = match kind {
            ActionKind::Gaussian { .. } => (Some(end), end + head),
            ActionKind::Categorical { .. } => (None, end),
        };
        let mut slots = Vec::new();
        for (mlp, hidden, head_name) in [
            (&pi, "mlp_extractor.policy_net", "action_net"),
            (&vf, "mlp_extractor.value_net", "value_net"),
        ] {
            for (l, layer) in mlp.layers.iter().enumerate() {
                let prefix = if l + 1 < mlp.layers.len() {
                    // nn.Sequential(Linear, Tanh, Linear, Tanh): Linear layers at 0 and 2.
                    format!("{hidden}.{}", 2 * l)
                } else {
                    head_name.to_string()
                };
                slots.push(TensorSlot {
                    name: format!("{prefix}.weight"),
                    shape: vec![layer.n_out, layer.n_in],
                    offset: layer.w,
                });
                slots.push(TensorSlot {
                    name: format!("{prefix}.bias"),
                    shape: vec![layer.n_out],
                    offset: layer.b,
                });
            }
        }
        if let Some(offset) = log_std {
            slots.push(TensorSlot {
                name: "log_std".into(),
                shape: vec![head],
                offset,
            });
        }
        ActorCritic {
            obs_dim,
            kind,
            pi,
            vf,
            log_std,
            params: vec![0.0; len],
            packed: OnceLock::new(),
            slots,
        }
    }

    /// The packed weights for a forward of `batch` rows: only the small-batch path reads them.
    fn packed_for(&self, batch: usize) -> (&[f32], &[f32]) {
        if batch >= GEMM_BATCH {
            return (&[], &[]);
        }
        let p = self.packed.get_or_init(|| {
            let (mut pi, mut vf) = (Vec::new(), Vec::new());
            self.pi.pack(&self.params, &mut pi);
            self.vf.pack(&self.params, &mut vf);
            Packed { pi, vf }
        });
        (&p.pi, &p.vf)
    }

    /// Every parameter, in the order of [`ActorCritic::tensors`].
    pub fn params(&self) -> &[f32] {
        &self.params
    }

    /// The parameters, to change them (an optimiser step, a load).
    pub fn params_mut(&mut self) -> ParamsMut<'_> {
        ParamsMut(self)
    }

    /// The named tensors, SB3's state-dict names and shapes.
    pub fn tensors(&self) -> &[TensorSlot] {
        &self.slots
    }

    /// The values of one named tensor.
    pub fn tensor(&self, slot: &TensorSlot) -> &[f32] {
        &self.params[slot.offset..slot.offset + slot.len()]
    }

    /// The action head's output for one observation: logits, or the Gaussian's mean.
    pub fn head(&self, obs: &[f32]) -> Vec<f32> {
        self.pi
            .forward(&self.params, self.packed_for(1).0, obs, 1, &mut Tape::default())
            .to_vec()
    }

    /// `log_std` of a Gaussian policy (empty for categorical).
    pub fn log_std_values(&self) -> &[f32] {
        match self.log_std {
            Some(o) => &self.params[o..o + self.kind.head_dim()],
            None => &[],
        }
    }

    /// Mean of the Gaussian's standard deviation (SB3's `train/std`), if Gaussian.
    pub fn mean_std(&self) -> Option<f64> {
        self.log_std.map(|_| {
            let s = self.log_std_values();
            s.iter().map(|v| (*v as f64).exp()).sum::<f64>() / s.len() as f64
        })
    }

    /// V(s) for a batch of observations.
    pub fn values(&self, obs: &[f32], tape: &mut Tape, out: &mut [f32]) {
        let batch = obs.len() / self.obs_dim;
        out[..batch].copy_from_slice(
            self.vf
                .forward(&self.params, self.packed_for(batch).1, obs, batch, tape),
        );
    }

    /// Chooses actions for a batch of observations (the rollout's `policy(obs)`): writes the
    /// actions (an index as `f32`, or the unclipped Gaussian sample) and returns value and log-prob.
    /// `deterministic` takes the mode (argmax or mean) instead of sampling.
    pub fn act(
        &self,
        obs: &[f32],
        deterministic: bool,
        rng: &mut EnvRng,
        ws: &mut Workspace,
        actions: &mut [f32],
        out: &mut [ActOutput],
    ) {
        self.choose(obs, deterministic, rng, ws, actions);
        let batch = obs.len() / self.obs_dim;
        let values = self
            .vf
            .forward(&self.params, self.packed_for(batch).1, obs, batch, &mut ws.vf_tape);
        for (i, o) in out.iter_mut().take(batch).enumerate() {
            *o = ActOutput {
                value: values[i],
                log_prob: ws.log_probs[i],
            };
        }
    }

    /// The policy half of [`Self::act`]: actions into `actions`, their log-probs into
    /// `ws.log_probs`; the value net is not run.
    fn choose(&self, obs: &[f32], deterministic: bool, rng: &mut EnvRng, ws: &mut Workspace, actions: &mut [f32]) {
        let batch = obs.len() / self.obs_dim;
        let head = self
            .pi
            .forward(&self.params, self.packed_for(batch).0, obs, batch, &mut ws.pi_tape);
        let h = self.kind.head_dim();
        ws.log_probs.clear();
        for i in 0..batch {
            let row = &head[i * h..(i + 1) * h];
            let log_prob = match &self.kind {
                ActionKind::Categorical { .. } => {
                    let lse = log_sum_exp(row);
                    let a = if deterministic {
                        argmax(row)
                    } else {
                        sample_categorical(row, lse, rng)
                    };
                    actions[i] = a as f32;
                    row[a] - lse
                }
                ActionKind::Gaussian { .. } => {
                    let mut lp = 0.0;
                    for (j, (&mu, &s)) in row.iter().zip(self.log_std_values()).enumerate() {
                        let eps: f32 = if deterministic { 0.0 } else { rng.sample(StandardNormal) };
                        actions[i * h + j] = mu + s.exp() * eps;
                        lp += -0.5 * eps * eps - s - LOG_SQRT_2PI;
                    }
                    lp
                }
            };
            ws.log_probs.push(log_prob);
        }
    }

    /// The PPO loss of SB3's `PPO.train` on one minibatch, and its gradient (written to `grads`,
    /// which has the layout of `params`):
    ///
    /// `loss = −mean(min(A·r, A·clip(r, 1 − ε, 1 + ε))) + ent_coef·(−mean(H)) + vf_coef·mean((R − V)²)`
    ///
    /// with `r = exp(log π(a|s) − log π_old(a|s))`, `A` normalised over the minibatch (mean 0,
    /// unbiased std 1, + 1e-8) when asked, and `V` optionally clipped to `V_old ± clip_range_vf`.
    pub fn loss_and_grad(&self, mb: &Minibatch<'_>, c: LossCoefs, ws: &mut Workspace, grads: &mut [f32]) -> LossStats {
        let b = mb.len();
        let bf = b as f32;
        normalised_advantages(mb.advantages, c.normalize_advantage, &mut ws.adv);
        let head = self
            .pi
            .forward(&self.params, self.packed_for(b).0, mb.obs, b, &mut ws.pi_tape);
        let h = self.kind.head_dim();
        ws.d_head.resize(b * h, 0.0);
        let mut stats = LossStats::default();
        let mut d_log_std = vec![0.0f32; if self.log_std.is_some() { h } else { 0 }];
        for i in 0..b {
            let row = &head[i * h..(i + 1) * h];
            let d_row = &mut ws.d_head[i * h..(i + 1) * h];
            // log-prob, entropy (and the categorical's log-normaliser), then ∂/∂head of each.
            let (log_prob, entropy, lse) = match &self.kind {
                ActionKind::Categorical { .. } => {
                    let a = mb.actions[i] as usize;
                    let lse = log_sum_exp(row);
                    let mut ent = 0.0;
                    for &z in row {
                        let l = z - lse;
                        ent -= l.exp() * l;
                    }
                    (row[a] - lse, ent, lse)
                }
                ActionKind::Gaussian { .. } => {
                    let mut lp = 0.0;
                    let mut ent = 0.0;
                    for (j, (&mu, &s)) in row.iter().zip(self.log_std_values()).enumerate() {
                        let z = (mb.actions[i * h + j] - mu) / s.exp();
                        lp += -0.5 * z * z - s - LOG_SQRT_2PI;
                        ent += 0.5 + LOG_SQRT_2PI + s;
                    }
                    (lp, ent, 0.0)
                }
            };
            let adv = ws.adv[i];
            let log_ratio = log_prob - mb.old_log_prob[i];
            let ratio = log_ratio.exp();
            // torch.clamp's order (max, then min), which stays defined when a linear schedule has
            // taken the clip range below 0 in the last update of a run that overshoots its total.
            let clipped = ratio.max(1.0 - c.clip_range).min(1.0 + c.clip_range);
            let (surr1, surr2) = (adv * ratio, adv * clipped);
            stats.policy_gradient_loss -= surr1.min(surr2) as f64;
            stats.approx_kl += ((ratio - 1.0) - log_ratio) as f64;
            if (ratio - 1.0).abs() > c.clip_range {
                stats.clip_fraction += 1.0;
            }
            stats.entropy_loss -= entropy as f64;
            // ∂loss/∂log π: through the unclipped term when it is the smaller one, else through
            // the clipped term, whose gradient vanishes outside [1 − ε, 1 + ε].
            let inside = ratio >= 1.0 - c.clip_range && ratio <= 1.0 + c.clip_range;
            let through = surr1 <= surr2 || inside;
            let d_logp = if through { -adv * ratio / bf } else { 0.0 };
            let d_ent = -c.ent_coef / bf;
            match &self.kind {
                ActionKind::Categorical { .. } => {
                    let a = mb.actions[i] as usize;
                    for (j, (d, &z)) in d_row.iter_mut().zip(row).enumerate() {
                        let l = z - lse;
                        let p = l.exp();
                        let dlogp = if j == a { 1.0 - p } else { -p };
                        let dent = -p * (l + entropy);
                        *d = d_logp * dlogp + d_ent * dent;
                    }
                }
                ActionKind::Gaussian { .. } => {
                    for (j, (d, (&mu, &s))) in d_row.iter_mut().zip(row.iter().zip(self.log_std_values())).enumerate() {
                        let var = (2.0 * s).exp();
                        let diff = mb.actions[i * h + j] - mu;
                        *d = d_logp * diff / var;
                        d_log_std[j] += d_logp * (diff * diff / var - 1.0) + d_ent;
                    }
                }
            }
        }
        self.pi
            .backward(&self.params, mb.obs, &mut ws.pi_tape, &ws.d_head, grads);
        if let Some(o) = self.log_std {
            grads[o..o + h].copy_from_slice(&d_log_std);
        }

        let values = self
            .vf
            .forward(&self.params, self.packed_for(b).1, mb.obs, b, &mut ws.vf_tape);
        ws.d_value.resize(b, 0.0);
        for (i, (&v, &old)) in values.iter().zip(mb.old_values).enumerate() {
            let (pred, passes) = match c.clip_range_vf {
                None => (v, true),
                Some(cv) => {
                    let d = v - old;
                    (old + d.clamp(-cv, cv), d >= -cv && d <= cv)
                }
            };
            let err = pred - mb.returns[i];
            stats.value_loss += (err * err) as f64;
            ws.d_value[i] = if passes { c.vf_coef * 2.0 * err / bf } else { 0.0 };
        }
        self.vf
            .backward(&self.params, mb.obs, &mut ws.vf_tape, &ws.d_value, grads);

        let n = b as f64;
        stats.policy_gradient_loss /= n;
        stats.value_loss /= n;
        stats.entropy_loss /= n;
        stats.approx_kl /= n;
        stats.clip_fraction /= n;
        stats.loss =
            stats.policy_gradient_loss + c.ent_coef as f64 * stats.entropy_loss + c.vf_coef as f64 * stats.value_loss;
        stats
    }

    /// The action the policy takes in `obs` (SB3's `predict`), written into `action`:
    /// argmax or mean when `deterministic`, a sample otherwise; Gaussian actions clipped to the space.
    pub fn predict(&self, obs: &[f32], deterministic: bool, rng: &mut EnvRng, ws: &mut Workspace, action: &mut [f32]) {
        self.choose(obs, deterministic, rng, ws, action);
        self.kind.clip(action);
    }
}

impl ActionKind {
    /// Clips Gaussian actions (a batch, flattened) to the space; what SB3 does before `env.step`.
    pub fn clip(&self, actions: &mut [f32]) {
        if let ActionKind::Gaussian { low, high } = self {
            for row in actions.chunks_exact_mut(low.len()) {
                for ((a, lo), hi) in row.iter_mut().zip(low).zip(high) {
                    *a = a.clamp(*lo, *hi);
                }
            }
        }
    }
}

/// Advantages normalised as SB3 does per minibatch: `(A − mean) / (std + 1e-8)` with PyTorch's
/// unbiased std; unchanged for a single sample or when normalisation is off.
fn normalised_advantages(adv: &[f32], normalize: bool, out: &mut Vec<f32>) {
    out.clear();
    out.extend_from_slice(adv);
    if !normalize || adv.len() < 2 {
        return;
    }
    let n = adv.len() as f64;
    let mean = adv.iter().map(|&a| a as f64).sum::<f64>() / n;
    let var = adv.iter().map(|&a| (a as f64 - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let (mean, denom) = (mean as f32, (var.sqrt() + 1e-8) as f32);
    out.iter_mut().for_each(|a| *a = (*a - mean) / denom);
}

fn log_sum_exp(row: &[f32]) -> f32 {
    let m = row.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    m + row.iter().map(|z| (z - m).exp()).sum::<f32>().ln()
}

fn argmax(row: &[f32]) -> usize {
    let mut best = 0;
    for (i, v) in row.iter().enumerate() {
        if *v > row[best] {
            best = i;
        }
    }
    best
}

fn sample_categorical(logits: &[f32], lse: f32, rng: &mut EnvRng) -> usize {
    let u: f32 = rng.random();
    let mut acc = 0.0;
    for (i, z) in logits.iter().enumerate() {
        acc += (z - lse).exp();
        if u < acc {
            return i;
        }
    }
    logits.len() - 1
}

/// Log-probability and entropy of an action under the policy's distribution in `obs`
/// (SB3's `evaluate_actions` for one sample), for tests and for the lessons.
pub fn log_prob_and_entropy(policy: &ActorCritic, obs: &[f32], action: &[f32]) -> (f32, f32) {
    let head = policy.head(obs);
    match &policy.kind {
        ActionKind::Categorical { .. } => {
            let lse = log_sum_exp(&head);
            let ent = -head.iter().map(|z| (z - lse).exp() * (z - lse)).sum::<f32>();
            (head[action[0] as usize] - lse, ent)
        }
        ActionKind::Gaussian { .. } => {
            let s = policy.log_std_values();
            let lp = head
                .iter()
                .zip(s)
                .zip(action)
                .map(|((mu, s), a)| {
                    let z = (a - mu) / s.exp();
                    -0.5 * z * z - s - LOG_SQRT_2PI
                })
                .sum();
            let ent = s.iter().map(|s| 0.5 + LOG_SQRT_2PI + s).sum();
            (lp, ent)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::ppo::reference::candle_loss;
    use crate::rl::rng::seeded;

    fn coefs() -> LossCoefs {
        LossCoefs {
            clip_range: 0.2,
            clip_range_vf: None,
            ent_coef: 0.01,
            vf_coef: 0.5,
            normalize_advantage: true,
        }
    }

    /// Owned minibatch data: obs, actions, old log-probs, old values, advantages, returns.
    type Batch = (Vec<f32>, Vec<f32>, Vec<f32>, Vec<f32>, Vec<f32>, Vec<f32>);

    /// A minibatch whose old log-probs put some ratios inside and some outside the clip range.
    fn batch(policy: &ActorCritic, b: usize, seed: u64) -> Batch {
        let mut rng = seeded(seed);
        let obs: Vec<f32> = (0..b * policy.obs_dim).map(|_| rng.random_range(-2.0..2.0)).collect();
        let ad = policy.kind.action_dim();
        let actions: Vec<f32> = match &policy.kind {
            ActionKind::Categorical { n } => (0..b).map(|_| rng.random_range(0..*n) as f32).collect(),
            ActionKind::Gaussian { .. } => (0..b * ad).map(|_| rng.random_range(-1.5..1.5)).collect(),
        };
        let mut old_lp = Vec::new();
        for i in 0..b {
            let (lp, _) = log_prob_and_entropy(
                policy,
                &obs[i * policy.obs_dim..(i + 1) * policy.obs_dim],
                &actions[i * ad..(i + 1) * ad],
            );
            old_lp.push(lp + rng.random_range(-0.5..0.5));
        }
        let old_v: Vec<f32> = (0..b).map(|_| rng.random_range(-1.0..1.0)).collect();
        let adv: Vec<f32> = (0..b).map(|_| rng.random_range(-2.0..2.0)).collect();
        let ret: Vec<f32> = (0..b).map(|_| rng.random_range(-3.0..3.0)).collect();
        (obs, actions, old_lp, old_v, adv, ret)
    }

    /// Both paths of the fused pass: a minibatch through `gemm`, and one below `GEMM_BATCH`
    /// through the loops a rollout's forward uses.
    fn check_against_candle(policy: &ActorCritic, c: LossCoefs) {
        for b in [GEMM_BATCH + 16, GEMM_BATCH / 2] {
            check_batch_against_candle(policy, c, b);
        }
    }

    fn check_batch_against_candle(policy: &ActorCritic, c: LossCoefs, b: usize) {
        let (obs, actions, old_lp, old_v, adv, ret) = batch(policy, b, 5);
        let mb = Minibatch {
            obs: &obs,
            actions: &actions,
            old_log_prob: &old_lp,
            old_values: &old_v,
            advantages: &adv,
            returns: &ret,
        };
        let mut grads = vec![0.0; policy.params().len()];
        let stats = policy.loss_and_grad(&mb, c, &mut Workspace::default(), &mut grads);
        assert!(
            stats.clip_fraction > 0.05 && stats.clip_fraction < 0.95,
            "test batch exercises both branches: {stats:?}"
        );

        let (vars, loss) = candle_loss(policy, &mb, c).unwrap();
        let reference = loss.to_scalar::<f32>().unwrap() as f64;
        assert!(
            (stats.loss - reference).abs() < 1e-4 * (1.0 + reference.abs()),
            "{} vs {reference}",
            stats.loss
        );
        let store = loss.backward().unwrap();
        for (slot, var) in policy.tensors().iter().zip(&vars) {
            let expected = store.get(var).unwrap().flatten_all().unwrap().to_vec1::<f32>().unwrap();
            let ours = &grads[slot.offset..slot.offset + slot.len()];
            let scale = expected.iter().fold(1e-3f32, |m, v| m.max(v.abs()));
            for (k, (a, e)) in ours.iter().zip(&expected).enumerate() {
                assert!(
                    (a - e).abs() <= 2e-4 * scale,
                    "{}[{k}]: fused {a} vs candle {e}",
                    slot.name
                );
            }
        }
    }

    #[test]
    fn categorical_gradients_match_candle_autograd() {
        let policy = ActorCritic::new(
            &Space::uniform_box(-5.0, 5.0, 4),
            &Space::Discrete { n: 3 },
            &mut seeded(1),
        );
        check_against_candle(&policy, coefs());
        check_against_candle(
            &policy,
            LossCoefs {
                clip_range_vf: Some(0.3),
                normalize_advantage: false,
                ..coefs()
            },
        );
    }

    #[test]
    fn gaussian_gradients_match_candle_autograd() {
        let mut policy = ActorCritic::new(
            &Space::uniform_box(-5.0, 5.0, 5),
            &Space::uniform_box(-1.0, 1.0, 2),
            &mut seeded(2),
        );
        // A non-zero log_std so that its gradient is exercised away from the initial point.
        let o = policy.log_std.unwrap();
        policy.params_mut()[o] = -0.3;
        policy.params_mut()[o + 1] = 0.2;
        check_against_candle(&policy, coefs());
        check_against_candle(
            &policy,
            LossCoefs {
                clip_range_vf: Some(0.1),
                ent_coef: 0.0,
                ..coefs()
            },
        );
    }

    #[test]
    fn log_prob_and_entropy_known_values() {
        // Zero weights: uniform categorical and a standard normal centred on 0.
        let cat = ActorCritic::zeros(3, ActionKind::Categorical { n: 4 });
        let (lp, ent) = log_prob_and_entropy(&cat, &[0.1, 0.2, 0.3], &[2.0]);
        assert!((lp - (0.25f32).ln()).abs() < 1e-6);
        assert!((ent - 4f32.ln()).abs() < 1e-6);

        let mut g = ActorCritic::zeros(
            3,
            ActionKind::Gaussian {
                low: vec![-1.0; 2],
                high: vec![1.0; 2],
            },
        );
        let o = g.log_std.unwrap();
        g.params_mut()[o] = 0.5f32.ln(); // σ₀ = 0.5
        let (lp, ent) = log_prob_and_entropy(&g, &[0.0; 3], &[0.5, -1.0]);
        // N(0.5; 0, 0.5²) and N(−1; 0, 1): −½·1² − ln 0.5 − ½ln2π  +  −½·1² − 0 − ½ln2π
        let half_ln_2pi = 0.5 * (2.0 * std::f32::consts::PI).ln();
        let expected = (-0.5 - 0.5f32.ln() - half_ln_2pi) + (-0.5 - half_ln_2pi);
        assert!((lp - expected).abs() < 1e-5, "{lp} vs {expected}");
        let expected_ent = (0.5 + half_ln_2pi + 0.5f32.ln()) + (0.5 + half_ln_2pi);
        assert!((ent - expected_ent).abs() < 1e-5);
    }

    #[test]
    fn clipped_surrogate_on_a_small_example() {
        // One-action categorical: log π = 0 always, so the ratio is exp(−old_log_prob).
        let policy = ActorCritic::zeros(1, ActionKind::Categorical { n: 1 });
        let ratios = [1.5f32, 0.5, 1.1, 0.9];
        let adv = [1.0f32, 1.0, -1.0, -1.0];
        let old_lp: Vec<f32> = ratios.iter().map(|r| -r.ln()).collect();
        let zeros = [0.0f32; 4];
        let mb = Minibatch {
            obs: &zeros,
            actions: &zeros,
            old_log_prob: &old_lp,
            old_values: &zeros,
            advantages: &adv,
            returns: &zeros,
        };
        let c = LossCoefs {
            ent_coef: 0.0,
            vf_coef: 0.0,
            normalize_advantage: false,
            ..coefs()
        };
        let stats = policy.loss_and_grad(&mb, c, &mut Workspace::default(), &mut vec![0.0; policy.params().len()]);
        // min(A·r, A·clip(r)): 1.5→1.2 clipped: 1.2; 0.5: min(0.5, 0.8) = 0.5; −1.1 (inside);
        // −0.9 vs −0.9 (inside). Loss = −mean = −(1.2 + 0.5 − 1.1 − 0.9)/4.
        assert!((stats.policy_gradient_loss - (-(1.2 + 0.5 - 1.1 - 0.9) / 4.0)).abs() < 1e-6);
        assert_eq!(stats.clip_fraction, 0.5);
    }

    #[test]
    fn init_is_orthogonal_with_sb3_gains_and_names() {
        let p = ActorCritic::new(
            &Space::uniform_box(-1.0, 1.0, 4),
            &Space::Discrete { n: 2 },
            &mut seeded(0),
        );
        let names: Vec<_> = p.tensors().iter().map(|s| (s.name.as_str(), s.shape.clone())).collect();
        assert_eq!(names[0], ("mlp_extractor.policy_net.0.weight", vec![64, 4]));
        assert_eq!(names[2], ("mlp_extractor.policy_net.2.weight", vec![64, 64]));
        assert_eq!(names[4], ("action_net.weight", vec![2, 64]));
        assert_eq!(names[10], ("value_net.weight", vec![1, 64]));
        let get = |n: &str| p.tensor(p.tensors().iter().find(|s| s.name == n).unwrap()).to_vec();
        // 64×64 hidden weight: W Wᵀ = 2 I.
        let w = get("mlp_extractor.value_net.2.weight");
        for i in 0..64 {
            for j in 0..64 {
                let dot: f32 = (0..64).map(|k| w[i * 64 + k] * w[j * 64 + k]).sum();
                assert!((dot - if i == j { 2.0 } else { 0.0 }).abs() < 1e-4);
            }
        }
        // Wide action head [2, 64]: orthonormal rows times 0.01.
        let a = get("action_net.weight");
        let norm: f32 = a[..64].iter().map(|v| v * v).sum::<f32>().sqrt();
        assert!((norm - 0.01).abs() < 1e-6);
        assert!(get("action_net.bias").iter().all(|b| *b == 0.0));
    }
}
