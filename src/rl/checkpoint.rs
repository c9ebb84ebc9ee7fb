//! Saving and loading policies and checkpoints as safetensors.
//!
//! A **model** file holds the policy's tensors under SB3's `MlpPolicy` state-dict names and
//! shapes (`mlp_extractor.policy_net.0.weight` [64, obs_dim], …, `action_net.*`, `value_net.*`,
//! and `log_std` for Box actions), so that
//! `policy.load_state_dict(safetensors.torch.load_file(path), strict=True)` loads it into SB3's
//! `PPO("MlpPolicy", env).policy`. The env id, spaces and hyperparameters are in the metadata.
//!
//! A **checkpoint** file is a model file plus Adam's moments (`optimizer.exp_avg.<name>`,
//! `optimizer.exp_avg_sq.<name>`) and, in the metadata, the counters, the RNG states and the
//! recent episodes: everything [`Ppo::from_checkpoint`] needs to go on with a continuous curve.
//! Files are written atomically (temporary name, fsync, rename).

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use candle_core::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::rl::callbacks::EvalPoint;
use crate::rl::env::MakeOptions;
use crate::rl::ppo::adam::Adam;
use crate::rl::ppo::policy::{ActionKind, ActorCritic};
use crate::rl::ppo::train::{Ppo, Rngs, TrainError};
use crate::rl::ppo::PpoConfig;
use crate::rl::space::Space;
use crate::rl::vec_env::{EpisodeRecord, VecEnv};

const MODEL_FORMAT: &str = "reforco-ppo-mlp-1";
const CHECKPOINT_FORMAT: &str = "reforco-ppo-checkpoint-1";

/// What a model file says about itself.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelMeta {
    pub env_id: String,
    pub observation_space: Space,
    pub action_space: Space,
    pub hyperparameters: PpoConfig,
    pub num_timesteps: u64,
}

/// The training state a checkpoint adds to a model.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct RunState {
    make_options: MakeOptions,
    total_timesteps: u64,
    iteration: u64,
    n_updates: u64,
    adam_step: u64,
    rngs: Rngs,
    episodes: Vec<EpisodeRecord>,
    /// The best evaluation of an `EvalCallback` so far (absent in checkpoints of runs without one).
    #[serde(default)]
    best_evaluation: Option<EvalPoint>,
}

fn err(msg: impl std::fmt::Display) -> TrainError {
    TrainError::Checkpoint(msg.to_string())
}

fn tensors_of(policy: &ActorCritic) -> Result<Vec<(String, Tensor)>, TrainError> {
    policy
        .tensors()
        .iter()
        .map(|s| {
            Ok((
                s.name.clone(),
                Tensor::from_slice(policy.tensor(s), s.shape.as_slice(), &Device::Cpu).map_err(err)?,
            ))
        })
        .collect()
}

/// Writes `bytes` to `path` under a temporary name, fsyncs, then renames it into place.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = path.with_extension(format!("tmp.{}", std::process::id()));
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        // A full disk must not keep the half-written file too.
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

fn save(path: &Path, tensors: Vec<(String, Tensor)>, metadata: HashMap<String, String>) -> Result<(), TrainError> {
    let bytes = safetensors::serialize(tensors, Some(metadata)).map_err(err)?;
    write_atomically(path, &bytes)?;
    Ok(())
}

fn model_metadata(meta: &ModelMeta, format: &str) -> HashMap<String, String> {
    let mut m = HashMap::new();
    m.insert("format".into(), format.into());
    m.insert("env_id".into(), meta.env_id.clone());
    m.insert("reforco".into(), serde_json::to_string(meta).expect("meta serialises"));
    m
}

/// Writes the policy as an SB3-loadable safetensors file.
pub fn save_model(path: &Path, policy: &ActorCritic, meta: &ModelMeta) -> Result<(), TrainError> {
    save(path, tensors_of(policy)?, model_metadata(meta, MODEL_FORMAT))
}

struct Loaded {
    tensors: HashMap<String, Tensor>,
    metadata: HashMap<String, String>,
}

fn read(path: &Path) -> Result<Loaded, TrainError> {
    let bytes = std::fs::read(path).map_err(|e| err(format!("não consegui ler {}: {e}", path.display())))?;
    let (_, st_meta) = safetensors::SafeTensors::read_metadata(&bytes)
        .map_err(|e| err(format!("{} não é um arquivo safetensors válido: {e}", path.display())))?;
    let metadata = st_meta.metadata().clone().unwrap_or_default();
    let tensors = candle_core::safetensors::load_buffer(&bytes, &Device::Cpu).map_err(err)?;
    Ok(Loaded { tensors, metadata })
}

/// Why named tensors cannot fill an [`ActorCritic`] (see [`policy_from_state_dict`]).
#[derive(Clone, Debug, PartialEq)]
pub enum StateDictError {
    /// A tensor the architecture needs is not there.
    Missing { name: String },
    /// A tensor has the wrong shape.
    Shape {
        name: String,
        got: Vec<usize>,
        expected: Vec<usize>,
    },
    /// A tensor's values cannot be read as `f32`.
    Values { name: String, message: String },
}

/// Builds the policy for these spaces from tensors named and shaped as SB3's `MlpPolicy` state
/// dict (`mlp_extractor.policy_net.0.weight` [64, obs_dim], …, `action_net.*`, `value_net.*`,
/// `log_std` for Box actions), converting them to `f32`. Tensors the architecture does not have
/// are ignored: the caller decides whether extra names are an error.
///
/// Shared by Reforço's own model files and by Stable-Baselines3 `policy.pth` uploads
/// ([`crate::rl::sb3`]): both use SB3's names, which is what makes our files loadable by SB3.
pub fn policy_from_state_dict(
    observation_space: &Space,
    action_space: &Space,
    tensors: &HashMap<String, Tensor>,
) -> Result<ActorCritic, StateDictError> {
    let mut policy = ActorCritic::zeros(observation_space.flat_dim(), ActionKind::from_space(action_space));
    for slot in policy.tensors().to_vec() {
        let t = tensors.get(&slot.name).ok_or_else(|| StateDictError::Missing {
            name: slot.name.clone(),
        })?;
        if t.dims() != slot.shape.as_slice() {
            return Err(StateDictError::Shape {
                name: slot.name.clone(),
                got: t.dims().to_vec(),
                expected: slot.shape.clone(),
            });
        }
        let values = t
            .flatten_all()
            .and_then(|t| t.to_dtype(candle_core::DType::F32))
            .and_then(|t| t.to_vec1::<f32>())
            .map_err(|e| StateDictError::Values {
                name: slot.name.clone(),
                message: e.to_string(),
            })?;
        policy.params_mut()[slot.offset..slot.offset + slot.len()].copy_from_slice(&values);
    }
    Ok(policy)
}

fn policy_from(loaded: &Loaded, path: &Path) -> Result<(ActorCritic, ModelMeta), TrainError> {
    let meta: ModelMeta = loaded
        .metadata
        .get("reforco")
        .and_then(|s| serde_json::from_str(s).ok())
        .ok_or_else(|| {
            err(format!(
                "{} não tem os metadados de um modelo do Reforço (env, espaços, hiperparâmetros)",
                path.display()
            ))
        })?;
    let policy =
        policy_from_state_dict(&meta.observation_space, &meta.action_space, &loaded.tensors).map_err(|e| match e {
            StateDictError::Missing { name } => err(format!("falta o tensor {name} em {}", path.display())),
            StateDictError::Shape { name, got, expected } => {
                err(format!("o tensor {name} tem forma {got:?}; esperado {expected:?}"))
            }
            StateDictError::Values { message, .. } => err(message),
        })?;
    Ok((policy, meta))
}

/// Reads a model file (or a checkpoint, whose policy part is the same).
pub fn load_model(path: &Path) -> Result<(ActorCritic, ModelMeta), TrainError> {
    policy_from(&read(path)?, path)
}

impl Ppo {
    pub fn model_meta(&self) -> ModelMeta {
        let (observation_space, action_space) = self.policy_spaces();
        ModelMeta {
            env_id: self.env_id.clone(),
            observation_space,
            action_space,
            hyperparameters: self.config.clone(),
            num_timesteps: self.num_timesteps,
        }
    }

    /// Writes the policy alone (see [`save_model`]).
    pub fn save_model(&self, path: &Path) -> Result<(), TrainError> {
        save_model(path, &self.policy, &self.model_meta())
    }

    /// Writes policy, optimiser state, counters and RNG states.
    pub fn save_checkpoint(&self, path: &Path, total_timesteps: u64) -> Result<(), TrainError> {
        let mut tensors = tensors_of(&self.policy)?;
        for slot in self.policy.tensors() {
            let range = slot.offset..slot.offset + slot.len();
            for (prefix, moments) in [("exp_avg", &self.adam.exp_avg), ("exp_avg_sq", &self.adam.exp_avg_sq)] {
                let t =
                    Tensor::from_slice(&moments[range.clone()], slot.shape.as_slice(), &Device::Cpu).map_err(err)?;
                tensors.push((format!("optimizer.{prefix}.{}", slot.name), t));
            }
        }
        let state = RunState {
            make_options: self.make_options.clone(),
            total_timesteps,
            iteration: self.iteration,
            n_updates: self.n_updates,
            adam_step: self.adam.step,
            rngs: self.rngs.clone(),
            episodes: self.ep_info_buffer.iter().cloned().collect(),
            best_evaluation: self.best_evaluation.clone(),
        };
        let mut metadata = model_metadata(&self.model_meta(), CHECKPOINT_FORMAT);
        metadata.insert(
            "run_state".into(),
            serde_json::to_string(&state).expect("state serialises"),
        );
        save(path, tensors, metadata)
    }

    /// Rebuilds a run from a checkpoint; returns it with the `total_timesteps` it was aiming for.
    pub fn from_checkpoint(path: &Path) -> Result<(Ppo, u64), TrainError> {
        let loaded = read(path)?;
        if loaded.metadata.get("format").map(String::as_str) != Some(CHECKPOINT_FORMAT) {
            return Err(err(format!(
                "{} não é um checkpoint (é um modelo salvo? use-o com eval)",
                path.display()
            )));
        }
        let (policy, meta) = policy_from(&loaded, path)?;
        let state: RunState = loaded
            .metadata
            .get("run_state")
            .and_then(|s| serde_json::from_str(s).ok())
            .ok_or_else(|| err("checkpoint sem estado de treino"))?;
        let mut adam = Adam::new(policy.params().len());
        adam.step = state.adam_step;
        for slot in policy.tensors() {
            for (prefix, moments) in [("exp_avg", &mut adam.exp_avg), ("exp_avg_sq", &mut adam.exp_avg_sq)] {
                let name = format!("optimizer.{prefix}.{}", slot.name);
                let t = loaded.tensors.get(&name).ok_or_else(|| err(format!("falta {name}")))?;
                let v = t.flatten_all().and_then(|t| t.to_vec1::<f32>()).map_err(err)?;
                moments[slot.offset..slot.offset + slot.len()].copy_from_slice(&v);
            }
        }
        meta.hyperparameters.validate()?;
        let env = VecEnv::make(&meta.env_id, &state.make_options, meta.hyperparameters.n_envs)?;
        let mut ppo = Ppo::assemble(
            &meta.env_id,
            state.make_options,
            meta.hyperparameters,
            policy,
            adam,
            state.rngs,
            env,
        );
        ppo.num_timesteps = meta.num_timesteps;
        ppo.iteration = state.iteration;
        ppo.n_updates = state.n_updates;
        ppo.ep_info_buffer = state.episodes.into_iter().collect();
        ppo.best_evaluation = state.best_evaluation;
        Ok((ppo, state.total_timesteps))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::logger::{CancelToken, NoObserver};
    use crate::rl::rng::seeded;

    #[test]
    fn save_then_load_is_bit_exact_for_both_kinds() {
        let dir = tempfile::tempdir().unwrap();
        for (obs, act) in [
            (Space::uniform_box(-1.0, 1.0, 4), Space::Discrete { n: 2 }),
            (Space::uniform_box(-1.0, 1.0, 5), Space::uniform_box(-1.0, 1.0, 2)),
        ] {
            let mut policy = ActorCritic::new(&obs, &act, &mut seeded(9));
            if let Some(o) = policy.log_std {
                policy.params_mut()[o] = -0.123_456_79;
            }
            let meta = ModelMeta {
                env_id: "CartPole-v1".into(),
                observation_space: obs.clone(),
                action_space: act.clone(),
                hyperparameters: PpoConfig::default(),
                num_timesteps: 42,
            };
            let path = dir.path().join("m.safetensors");
            save_model(&path, &policy, &meta).unwrap();
            let (back, meta_back) = load_model(&path).unwrap();
            assert_eq!(meta_back, meta);
            assert_eq!(back.params().len(), policy.params().len());
            assert!(back
                .params()
                .iter()
                .zip(policy.params())
                .all(|(a, b)| a.to_bits() == b.to_bits()));
            // The file carries SB3's names, shapes and the metadata.
            let bytes = std::fs::read(&path).unwrap();
            let st = safetensors::SafeTensors::deserialize(&bytes).unwrap();
            assert_eq!(
                st.tensor("mlp_extractor.policy_net.0.weight").unwrap().shape(),
                &[64, obs.flat_dim()]
            );
            assert_eq!(st.tensor("value_net.bias").unwrap().shape(), &[1]);
            assert_eq!(st.names().contains(&"log_std"), matches!(act, Space::Box { .. }));
        }
    }

    #[test]
    fn resuming_from_a_checkpoint_continues_the_same_run() {
        let dir = tempfile::tempdir().unwrap();
        let config = PpoConfig {
            n_steps: 64,
            batch_size: 32,
            n_epochs: 2,
            n_envs: 2,
            seed: 4,
            ..Default::default()
        };
        let schedule = crate::rl::ppo::CheckpointSchedule {
            every: 256,
            dir: dir.path().to_path_buf(),
            prefix: "ppo".into(),
        };
        let mut ppo = Ppo::new("CartPole-v1", MakeOptions::default(), config).unwrap();
        ppo.learn(512, &mut NoObserver, &CancelToken::new(), Some(&schedule), None)
            .unwrap();
        let path = dir.path().join("ppo_256_steps.safetensors");
        let (resumed, total) = Ppo::from_checkpoint(&path).unwrap();
        assert_eq!(total, 512);
        assert_eq!(resumed.num_timesteps, 256);
        assert_eq!(resumed.iteration, 2);
        assert_eq!(resumed.adam.step, ppo.adam.step / 2);
        assert!(!resumed.ep_info_buffer.is_empty());
        let at_end = dir.path().join("ppo_512_steps.safetensors");
        let (finished, _) = Ppo::from_checkpoint(&at_end).unwrap();
        assert!(finished
            .policy
            .params()
            .iter()
            .zip(ppo.policy.params())
            .all(|(a, b)| a.to_bits() == b.to_bits()));
        assert_eq!(finished.adam, ppo.adam);
    }
}
