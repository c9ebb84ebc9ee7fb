//! Reading a Stable-Baselines3 `model.save()` zip, without running any of its Python.
//!
//! Students train with SB3 2.x on their own machine (`PPO("MlpPolicy", env)`, `model.learn(…)`,
//! `model.save("ppo_cartpole")`) and upload the `.zip`. [`read_sb3_zip`] turns it into our
//! [`ActorCritic`], which [`crate::rl::eval::evaluate_policy`] (or
//! [`crate::rl::eval::evaluate_on_seeds`]) evaluates through a
//! [`crate::rl::eval::PolicyAgent`] on our envs; [`matching_envs`] and [`resolve_env`] say which
//! hosted env the model fits.
//!
//! **Nothing is unpickled.** `pickle.load` of an uploaded file runs whatever code its author
//! wants, so this module reads only:
//! - `data`: SB3's JSON. Hyperparameters are plain JSON; for objects SB3 adds readable fields
//!   beside the cloudpickle (`:serialized:`), and the spaces are read from those (`_shape`, `low`,
//!   `high` as numpy prints them, `n`, `start`, `dtype`). The policy class and `policy_kwargs` are
//!   read from their cloudpickle by [`pickle`], a reader that builds a tree of names and values
//!   and never imports or calls anything.
//! - `policy.pth`: PyTorch's zip of the policy's `state_dict`; its `data.pkl` is read the same
//!   way, and each tensor's bytes come from its storage entry (`archive/data/<key>`).
//! - `_stable_baselines3_version`, when present.
//!
//! **Accepted:** PPO with `MlpPolicy` (SB3's `ActorCriticPolicy`) as SB3 builds it by default:
//! `net_arch` 64×64 for both the policy and the value network, Tanh, a `Box` observation space
//! and a `Discrete` or `Box` action space. That is exactly our [`ActorCritic`], whose tensors
//! carry SB3's names. Everything else is refused with a message, in Portuguese, that says what to
//! change: other algorithms (A2C, DQN, SAC, …), `CnnPolicy`/`MultiInputPolicy`, other layer sizes
//! or activations, gSDE, custom feature extractors, `VecNormalize` (its statistics are not in the
//! zip, so the policy would see unnormalised observations).
//!
//! **Limits:** the upload is at most [`MAX_UPLOAD_BYTES`]; what is decompressed from it, at most
//! [`MAX_UNPACKED_BYTES`] in all, counted while reading (declared sizes are not trusted), so a zip
//! bomb stops early. The pickle reader bounds depth and work (see [`pickle`]).

pub mod pickle;

use std::collections::HashMap;
use std::io::{Cursor, Read, Seek};
use std::rc::Rc;

use candle_core::{DType, Device, Tensor};
use serde_json::{Map, Value as Json};
use zip::result::ZipError;
use zip::ZipArchive;

use crate::rl::checkpoint::{policy_from_state_dict, StateDictError};
use crate::rl::env::{make, registry, spec, MakeOptions};
use crate::rl::ppo::policy::{ActorCritic, HIDDEN};
use crate::rl::space::Space;
use pickle::Value;

/// The largest upload accepted, in bytes (5 MiB). A PPO `MlpPolicy` save is about 150 KB.
pub const MAX_UPLOAD_BYTES: u64 = 5 * 1024 * 1024;
/// The most bytes decompressed from one upload, over all the entries read (16 MiB).
pub const MAX_UNPACKED_BYTES: u64 = 16 * 1024 * 1024;
/// The most entries in the upload's zip or in its `policy.pth` (SB3 writes 6 to 8; PyTorch, a
/// few plus one per tensor).
const MAX_ENTRIES: usize = 256;
/// The largest pickle read (`data.pkl` of an MLP's state dict is about 2 KB).
const MAX_PICKLE_BYTES: u64 = 1024 * 1024;

/// A Stable-Baselines3 PPO model read from its zip.
#[derive(Clone, Debug)]
pub struct Sb3Model {
    pub policy: ActorCritic,
    pub observation_space: Space,
    pub action_space: Space,
    /// `_stable_baselines3_version`, e.g. `2.9.2`.
    pub sb3_version: Option<String>,
    /// Steps the model was trained for (`num_timesteps` in `data`).
    pub num_timesteps: Option<u64>,
    /// Always `PPO` for a model that was read (other algorithms are [`Sb3Error::NotPpo`]).
    pub algorithm: String,
}

/// Why an upload cannot be evaluated. Messages are for the student who uploaded it; [`code`]
/// is stable, for the API and the pages.
///
/// [`code`]: Sb3Error::code
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Sb3Error {
    #[error(
        "O arquivo tem {} e o limite é {}. Um modelo PPO com MlpPolicy salvo por model.save() tem \
         cerca de 150 KB: envie o .zip do model.save(), não a pasta do projeto nem os logs.",
        mb(*size), mb(*limit)
    )]
    TooLarge { size: u64, limit: u64 },
    #[error(
        "Dentro do .zip, {entry} passa de {} quando descompactado, muito mais que um modelo PPO com \
         MlpPolicy. Envie o arquivo criado por model.save(), sem outros arquivos.",
        mb(*limit)
    )]
    Inflated { entry: String, limit: u64 },
    #[error(
        "O arquivo enviado não é um .zip. Envie o arquivo que model.save(\"ppo_cartpole\") cria \
         (ppo_cartpole.zip), sem descompactá-lo nem renomeá-lo."
    )]
    NotAZip,
    #[error(
        "O .zip está corrompido ou incompleto ({detail}). Talvez o envio tenha sido interrompido: \
         envie de novo o arquivo criado por model.save()."
    )]
    Corrupt { detail: String },
    #[error(
        "O .zip não é um modelo salvo pelo Stable-Baselines3: falta {}. Envie o arquivo criado por \
         model.save() (se você descompactou e compactou de novo, envie o original).",
        missing.join(" e ")
    )]
    NotSb3 { missing: Vec<String> },
    #[error(
        "Este modelo foi treinado com {algorithm}, não com PPO. A avaliação aceita só PPO: treine com \
         PPO(\"MlpPolicy\", env) e envie o .zip de model.save()."
    )]
    NotPpo { algorithm: String },
    #[error(
        "O Reforço não sabe avaliar este modelo: ele usa {what}. Treine de novo com \
         PPO(\"MlpPolicy\", env) sem mudar a política (sem policy_kwargs, use_sde nem VecNormalize: \
         duas camadas de 64 neurônios com Tanh) e envie o novo .zip."
    )]
    Unsupported { what: String },
    #[error(
        "Os pesos da política (policy.pth) não batem com o próprio modelo: {detail}. Salve de novo \
         com model.save(), sem editar o arquivo."
    )]
    BadTensor { detail: String },
    #[error(
        "O modelo foi treinado com observações {model_observation} e ações {model_action}, mas o \
         ambiente {env_id} tem observações {env_observation} e ações {env_action}. Treine com \
         gym.make(\"{env_id}\") ou escolha o ambiente em que o modelo foi treinado."
    )]
    SpacesMismatch {
        env_id: String,
        env_observation: String,
        env_action: String,
        model_observation: String,
        model_action: String,
    },
    #[error(
        "Nenhum ambiente do Reforço tem as observações {model_observation} e as ações {model_action} \
         deste modelo. Os ambientes disponíveis são: {hosted}. Treine o PPO em um deles (por \
         exemplo gym.make(\"CartPole-v1\")) e envie de novo."
    )]
    NoMatchingEnv {
        model_observation: String,
        model_action: String,
        hosted: String,
    },
    #[error(
        "As observações e ações deste modelo servem para mais de um ambiente ({}): escolha em qual \
         deles ele foi treinado.",
        candidates.join(", ")
    )]
    AmbiguousEnv { candidates: Vec<String> },
    #[error("Ambiente desconhecido \"{env_id}\"; os disponíveis são: {known}. Escolha um deles.")]
    UnknownEnv { env_id: String, known: String },
}

impl Sb3Error {
    /// A stable identifier of the kind of error.
    pub fn code(&self) -> &'static str {
        match self {
            Sb3Error::TooLarge { .. } | Sb3Error::Inflated { .. } => "upload_too_large",
            Sb3Error::NotAZip => "upload_not_zip",
            Sb3Error::Corrupt { .. } => "upload_corrupt",
            Sb3Error::NotSb3 { .. } => "upload_not_sb3",
            Sb3Error::NotPpo { .. } => "upload_not_ppo",
            Sb3Error::Unsupported { .. } => "upload_unsupported",
            Sb3Error::BadTensor { .. } => "upload_bad_tensor",
            Sb3Error::SpacesMismatch { .. } | Sb3Error::NoMatchingEnv { .. } => "upload_spaces",
            Sb3Error::AmbiguousEnv { .. } => "upload_ambiguous_env",
            Sb3Error::UnknownEnv { .. } => "upload_unknown_env",
        }
    }
}

/// `5 MB`, `5,1 MB` in pt-BR; rounded up, so that a size over a limit never reads as the limit.
fn mb(bytes: u64) -> String {
    let v = bytes as f64 / (1024.0 * 1024.0);
    let s = if v.fract() == 0.0 {
        format!("{v:.0}")
    } else {
        format!("{:.1}", (v * 10.0).ceil() / 10.0)
    };
    format!("{} MB", s.replace('.', ","))
}

fn corrupt(detail: impl Into<String>) -> Sb3Error {
    Sb3Error::Corrupt { detail: detail.into() }
}

fn unsupported(what: impl Into<String>) -> Sb3Error {
    Sb3Error::Unsupported { what: what.into() }
}

fn bad_tensor(detail: impl Into<String>) -> Sb3Error {
    Sb3Error::BadTensor { detail: detail.into() }
}

// ---------------------------------------------------------------------------------------------
// Zip entries, read within a budget

/// The bytes still allowed to be decompressed.
struct Budget(u64);

/// The zip crate's errors, in Portuguese (its own messages are English).
fn zip_error(what: &str, e: ZipError) -> Sb3Error {
    corrupt(match e {
        ZipError::UnsupportedArchive(ZipError::PASSWORD_REQUIRED) | ZipError::InvalidPassword => {
            format!("{what} está protegido por senha")
        }
        ZipError::UnsupportedArchive(_) => format!(
            "{what} usa um recurso de .zip que não é lido aqui (o model.save() grava sem \
             compressão; só deflate é aceito além disso)"
        ),
        ZipError::FileNotFound => format!("falta {what}"),
        _ => format!("a estrutura de {what} é inválida"),
    })
}

fn check_entries<R: Read + Seek>(zip: &ZipArchive<R>, what: &str) -> Result<(), Sb3Error> {
    if zip.len() > MAX_ENTRIES {
        return Err(corrupt(format!(
            "{what} tem {} arquivos dentro; um modelo do SB3 tem menos de 20",
            zip.len()
        )));
    }
    Ok(())
}

/// Decompresses `name`, at most `limit` bytes and within the budget, whatever its header says.
fn read_entry<R: Read + Seek>(
    zip: &mut ZipArchive<R>,
    name: &str,
    limit: u64,
    budget: &mut Budget,
) -> Result<Vec<u8>, Sb3Error> {
    let cap = limit.min(budget.0);
    let too_big = || Sb3Error::Inflated {
        entry: name.to_string(),
        limit: cap,
    };
    let mut file = zip.by_name(name).map_err(|e| zip_error(name, e))?;
    if file.size() > cap {
        return Err(too_big());
    }
    let mut out = Vec::with_capacity(file.size() as usize);
    (&mut file).take(cap + 1).read_to_end(&mut out).map_err(|_| {
        corrupt(format!(
            "{name} não se descompacta; seu conteúdo não confere com o índice do .zip"
        ))
    })?;
    if out.len() as u64 > cap {
        return Err(too_big());
    }
    budget.0 -= out.len() as u64;
    Ok(out)
}

/// The names in the local file headers (`PK\x03\x04`) found anywhere in `bytes`, whether or
/// not the central directory lists them.
fn local_header_names(bytes: &[u8]) -> Vec<&str> {
    let mut names = Vec::new();
    let mut at = 0;
    while let Some(i) = bytes[at..].windows(4).position(|w| w == b"PK\x03\x04") {
        let start = at + i;
        at = start + 4;
        let Some(header) = bytes.get(start..start + 30) else {
            break;
        };
        let len = u16::from_le_bytes([header[26], header[27]]) as usize;
        if let Some(name) = bytes
            .get(start + 30..start + 30 + len)
            .and_then(|n| std::str::from_utf8(n).ok())
        {
            names.push(name);
        }
    }
    names
}

// ---------------------------------------------------------------------------------------------
// The model

/// Reads an SB3 `model.save()` zip of a PPO `MlpPolicy` (see the module doc for what is accepted).
pub fn read_sb3_zip(bytes: &[u8]) -> Result<Sb3Model, Sb3Error> {
    if bytes.len() as u64 > MAX_UPLOAD_BYTES {
        return Err(Sb3Error::TooLarge {
            size: bytes.len() as u64,
            limit: MAX_UPLOAD_BYTES,
        });
    }
    let mut zip = match ZipArchive::new(Cursor::new(bytes)) {
        Ok(zip) => zip,
        // A zip starts with a local file header; one cut short has lost its central directory.
        Err(_) if bytes.starts_with(b"PK\x03\x04") => {
            return Err(corrupt("o índice do .zip, que fica no fim do arquivo, não está lá"))
        }
        Err(_) => return Err(Sb3Error::NotAZip),
    };
    check_entries(&zip, "o .zip")?;
    let missing: Vec<&str> = ["data", "policy.pth"]
        .into_iter()
        .filter(|n| zip.index_for_name(n).is_none())
        .collect();
    if !missing.is_empty() {
        // Cut short, an SB3 zip can still open: the `policy.pth` stored inside it is a zip too,
        // whose end record then passes for the outer one. The headers of the lost entries are
        // still there.
        let headers = local_header_names(bytes);
        if missing.iter().any(|n| headers.contains(n)) {
            return Err(corrupt(
                "o índice no fim do .zip não lista os arquivos que estão no começo dele; o arquivo \
                 parece cortado",
            ));
        }
        return Err(Sb3Error::NotSb3 {
            missing: missing.iter().map(|n| format!("o arquivo {n}")).collect(),
        });
    }
    let mut budget = Budget(MAX_UNPACKED_BYTES);
    let data = read_entry(&mut zip, "data", MAX_UNPACKED_BYTES, &mut budget)?;
    let data: Map<String, Json> = match serde_json::from_slice(&data) {
        Ok(Json::Object(map)) => map,
        Ok(_) => return Err(corrupt("o arquivo data não é um objeto JSON")),
        Err(e) => {
            return Err(corrupt(format!(
                "o arquivo data não é JSON válido (linha {}, coluna {})",
                e.line(),
                e.column()
            )))
        }
    };
    let sb3_version = match zip.index_for_name("_stable_baselines3_version") {
        Some(_) => {
            let v = read_entry(&mut zip, "_stable_baselines3_version", 64, &mut budget)?;
            String::from_utf8(v).ok().map(|s| s.trim().to_string())
        }
        None => None,
    };

    let class = policy_class(&data)?;
    let algorithm = algorithm(&data, &class);
    if algorithm != "PPO" {
        return Err(Sb3Error::NotPpo { algorithm });
    }
    check_policy(&data, &class)?;
    let observation_space = space(&data, "observation_space")?;
    let action_space = space(&data, "action_space")?;
    if !matches!(observation_space, Space::Box { .. }) {
        return Err(unsupported(
            "observações do tipo Discrete (o MlpPolicy do Reforço recebe um vetor de números, um Box)",
        ));
    }

    let pth = read_entry(&mut zip, "policy.pth", MAX_UNPACKED_BYTES, &mut budget)?;
    let tensors = read_state_dict(&pth, &mut budget)?;
    let policy = build_policy(&observation_space, &action_space, &tensors)?;
    Ok(Sb3Model {
        policy,
        observation_space,
        action_space,
        sb3_version,
        num_timesteps: data.get("num_timesteps").and_then(Json::as_u64),
        algorithm,
    })
}

/// A class as cloudpickle names it.
#[derive(Clone, Debug, PartialEq)]
struct ClassName {
    module: String,
    name: String,
}

/// Reads `:serialized:` of a `data` entry as a pickle tree (never executed).
fn serialized(entry: &Json, key: &str) -> Result<Option<Rc<Value>>, Sb3Error> {
    let Some(text) = entry.get(":serialized:") else {
        return Ok(None);
    };
    let bytes = text
        .as_str()
        .and_then(pickle::base64_decode)
        .ok_or_else(|| corrupt(format!("o campo {key} de data não está em base64")))?;
    pickle::parse(&bytes)
        .map(Some)
        .map_err(|e| unsupported(format!("um {key} que não consigo ler sem executar código ({e})")))
}

fn policy_class(data: &Map<String, Json>) -> Result<ClassName, Sb3Error> {
    let entry = data.get("policy_class").ok_or_else(|| Sb3Error::NotSb3 {
        missing: vec!["policy_class no arquivo data".into()],
    })?;
    if let Some(v) = serialized(entry, "policy_class")? {
        if let Some((module, name)) = v.as_global() {
            return Ok(ClassName {
                module: module.into(),
                name: name.into(),
            });
        }
    }
    // Without a readable pickle, the module alone (SB3 writes `__module__` beside it).
    match entry.get("__module__").and_then(Json::as_str) {
        Some(module) => Ok(ClassName {
            module: module.into(),
            name: String::new(),
        }),
        None => Err(unsupported("uma classe de política que não consigo identificar")),
    }
}

/// The algorithm that saved `data`, from its policy's module and its hyperparameters: PPO and A2C
/// share `ActorCriticPolicy`, but only PPO has `clip_range` and `n_epochs`.
fn algorithm(data: &Map<String, Json>, class: &ClassName) -> String {
    let has = |k: &str| data.contains_key(k);
    let m = class.module.as_str();
    let contrib = |name: &str| format!("{name} (do sb3-contrib)");
    match m {
        "stable_baselines3.common.policies" => {
            if has("cg_max_steps") {
                contrib("TRPO")
            } else if has("clip_range") && has("n_epochs") && has("gae_lambda") {
                "PPO".into()
            } else if has("n_steps") && has("gae_lambda") && !has("clip_range") {
                "A2C".into()
            } else {
                format!("um algoritmo desconhecido (política {m}.{})", class.name)
            }
        }
        _ if m.starts_with("stable_baselines3.dqn") => "DQN".into(),
        _ if m.starts_with("stable_baselines3.sac") => "SAC".into(),
        _ if m.starts_with("stable_baselines3.td3") => "TD3 (ou DDPG)".into(),
        _ if m.starts_with("sb3_contrib.common.recurrent") => contrib("RecurrentPPO"),
        _ if m.starts_with("sb3_contrib.common.maskable") => contrib("MaskablePPO"),
        _ if m.starts_with("sb3_contrib.qrdqn") => contrib("QR-DQN"),
        _ if m.starts_with("sb3_contrib.tqc") => contrib("TQC"),
        _ if m.starts_with("sb3_contrib.ars") => contrib("ARS"),
        _ if m.starts_with("sb3_contrib.crossq") => contrib("CrossQ"),
        _ => format!("um algoritmo desconhecido (política {m}.{})", class.name),
    }
}

/// The policy class, gSDE, VecNormalize and `policy_kwargs`: what decides whether our
/// `ActorCritic` computes what SB3 would.
fn check_policy(data: &Map<String, Json>, class: &ClassName) -> Result<(), Sb3Error> {
    match class.name.as_str() {
        "ActorCriticPolicy" => {}
        "ActorCriticCnnPolicy" => return Err(unsupported("CnnPolicy (uma rede convolucional, para imagens)")),
        "MultiInputActorCriticPolicy" => {
            return Err(unsupported("MultiInputPolicy (observações do tipo Dict)"));
        }
        "" => return Err(unsupported("uma classe de política que não consigo identificar")),
        other => return Err(unsupported(format!("a política {other}, que não é o MlpPolicy do SB3"))),
    }
    if data.get("use_sde").and_then(Json::as_bool) == Some(true) {
        return Err(unsupported("gSDE (use_sde=True)"));
    }
    if data.get("_last_original_obs").is_some_and(|v| !v.is_null()) {
        return Err(unsupported(
            "VecNormalize (as médias e desvios das observações ficam fora do .zip, em outro \
             arquivo; sem eles a política veria observações diferentes das do treino)",
        ));
    }
    match data.get("policy_kwargs") {
        None | Some(Json::Null) => Ok(()),
        Some(Json::Object(kw)) if !kw.contains_key(":serialized:") => check_json_kwargs(kw),
        Some(entry) => match serialized(entry, "policy_kwargs")? {
            Some(v) => check_pickled_kwargs(&v),
            None => Err(unsupported("policy_kwargs que não consigo ler")),
        },
    }
}

/// `policy_kwargs` that change nothing at inference (the layer sizes are checked on the tensors).
const INERT_KWARGS: &[&str] = &[
    "net_arch",
    "ortho_init",
    "log_std_init",
    "share_features_extractor",
    "normalize_images",
    "optimizer_class",
    "optimizer_kwargs",
    "full_std",
    "use_expln",
];

/// `policy_kwargs` stored as plain JSON (nothing in them is a class).
fn check_json_kwargs(kw: &Map<String, Json>) -> Result<(), Sb3Error> {
    for (key, v) in kw {
        match key.as_str() {
            k if INERT_KWARGS.contains(&k) => {}
            "squash_output" if v == &Json::Bool(false) => {}
            "features_extractor_kwargs" if v.is_null() || v.as_object().is_some_and(|m| m.is_empty()) => {}
            other => return Err(unsupported(format!("policy_kwargs com {other}"))),
        }
    }
    Ok(())
}

/// `policy_kwargs` from their cloudpickle: classes are names here, compared, never imported.
fn check_pickled_kwargs(kw: &Value) -> Result<(), Sb3Error> {
    let Value::Dict(pairs) = kw else {
        return Err(unsupported("policy_kwargs que não são um dicionário"));
    };
    for (key, v) in pairs {
        let Some(key) = key.as_str() else {
            return Err(unsupported("policy_kwargs com uma chave que não é texto"));
        };
        match key {
            k if INERT_KWARGS.contains(&k) => {}
            "activation_fn" => match v.as_global() {
                Some((module, "Tanh")) if module.starts_with("torch.nn") => {}
                Some((_, name)) => {
                    return Err(unsupported(format!(
                        "a ativação {name} (activation_fn); o MlpPolicy padrão do PPO usa Tanh"
                    )))
                }
                None => return Err(unsupported("uma activation_fn que não é uma classe do PyTorch")),
            },
            "features_extractor_class" => match v.as_global() {
                Some(("stable_baselines3.common.torch_layers", "FlattenExtractor")) => {}
                Some((_, name)) => return Err(unsupported(format!("o extrator de features {name}"))),
                None => return Err(unsupported("um extrator de features personalizado")),
            },
            "squash_output" if **v == Value::Bool(false) => {}
            "features_extractor_kwargs"
                if matches!(&**v, Value::None) || matches!(&**v, Value::Dict(d) if d.is_empty()) => {}
            other => return Err(unsupported(format!("policy_kwargs com {other}"))),
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Spaces, from the readable fields SB3 writes beside the cloudpickle

/// Numbers as numpy's `str(array)` prints them (`[-4.8  -inf  0.41887903]`, possibly over several
/// lines), or as JSON numbers / nested arrays.
fn floats(v: &Json) -> Option<Vec<f32>> {
    fn flatten(v: &Json, out: &mut Vec<f32>) -> Option<()> {
        match v {
            Json::Number(n) => out.push(n.as_f64()? as f32),
            Json::Array(a) => a.iter().try_for_each(|x| flatten(x, out))?,
            _ => return None,
        }
        Some(())
    }
    let mut out = Vec::new();
    match v {
        Json::String(s) => {
            // numpy abbreviates arrays of more than 1000 numbers with "...": not a vector we host.
            if s.contains("...") {
                return None;
            }
            for tok in s.split(|c: char| c.is_whitespace() || matches!(c, '[' | ']' | ',')) {
                let x = match tok {
                    "" => continue,
                    "inf" | "+inf" => f32::INFINITY,
                    "-inf" => f32::NEG_INFINITY,
                    t => t.parse::<f32>().ok().filter(|x| x.is_finite())?,
                };
                out.push(x);
            }
        }
        v => flatten(v, &mut out)?,
    }
    Some(out)
}

/// An integer written by SB3 as a JSON number or as numpy's `str()` (`"2"`).
fn integer(v: &Json) -> Option<i64> {
    match v {
        Json::Number(n) => n.as_i64(),
        Json::String(s) => s.trim().parse().ok(),
        _ => None,
    }
}

/// `Box` / `Discrete` from `data[key]`, e.g. `{":type:": "<class 'gymnasium.spaces.box.Box'>",
/// "_shape": [4], "low": "[-4.8 -inf …]", …}`.
fn space(data: &Map<String, Json>, key: &str) -> Result<Space, Sb3Error> {
    let entry = data.get(key).ok_or_else(|| Sb3Error::NotSb3 {
        missing: vec![format!("{key} no arquivo data")],
    })?;
    let ty = entry.get(":type:").and_then(Json::as_str).unwrap_or("");
    // "<class 'gymnasium.spaces.box.Box'>" → "gymnasium.spaces.box.Box"
    let path = ty.trim_start_matches("<class '").trim_end_matches("'>");
    let (module, class) = path.rsplit_once('.').unwrap_or(("", path));
    let gym = module.starts_with("gymnasium.spaces") || module.starts_with("gym.spaces");
    let what = if key == "observation_space" {
        "observações"
    } else {
        "ações"
    };
    let field = |name: &str| {
        entry
            .get(name)
            .ok_or_else(|| corrupt(format!("{key} sem o campo {name}")))
    };
    match class {
        "Box" if gym => {
            let shape: Vec<usize> = field("_shape")?
                .as_array()
                .and_then(|a| a.iter().map(|d| d.as_u64().map(|d| d as usize)).collect())
                .ok_or_else(|| corrupt(format!("{key}: _shape não é uma lista de inteiros")))?;
            let size: usize = shape.iter().product();
            let bound = |name: &str| -> Result<Vec<f32>, Sb3Error> {
                let values = floats(field(name)?)
                    .ok_or_else(|| unsupported(format!("{what} num Box com {name} que não consigo ler")))?;
                match values.len() {
                    n if n == size => Ok(values),
                    1 => Ok(vec![values[0]; size]),
                    n => Err(corrupt(format!("{key}: {name} tem {n} números para a forma {shape:?}"))),
                }
            };
            let (low, high) = (bound("low")?, bound("high")?);
            let s = Space::Box { low, high, shape };
            match s.problems().first() {
                Some(p) => Err(corrupt(format!("{key}: {p}"))),
                None => Ok(s),
            }
        }
        "Discrete" if gym => {
            let n = integer(field("n")?)
                .filter(|n| *n >= 1)
                .ok_or_else(|| corrupt(format!("{key}: n não é um inteiro positivo")))?;
            let start = entry.get("start").map(integer).unwrap_or(Some(0));
            if start != Some(0) {
                return Err(unsupported(format!(
                    "{what} Discrete com start diferente de 0 (os ambientes do Reforço contam de 0)"
                )));
            }
            Ok(Space::Discrete { n: n as usize })
        }
        "Dict" if gym => Err(unsupported(format!("{what} do tipo Dict (MultiInputPolicy)"))),
        _ if gym => Err(unsupported(format!(
            "{what} do tipo {class}; o Reforço aceita observações Box e ações Box ou Discrete"
        ))),
        _ => Err(unsupported(format!("{what} de um tipo que não conheço ({ty})"))),
    }
}

// ---------------------------------------------------------------------------------------------
// policy.pth: PyTorch's zip of a state dict

/// `(dtype, bytes per element)` of a PyTorch storage class.
fn storage_dtype(class: &str) -> Option<(DType, usize)> {
    Some(match class {
        "FloatStorage" => (DType::F32, 4),
        "DoubleStorage" => (DType::F64, 8),
        "HalfStorage" => (DType::F16, 2),
        "BFloat16Storage" => (DType::BF16, 2),
        _ => return None,
    })
}

/// Where a tensor's values are: `_rebuild_tensor_v2(storage, offset, size, stride, …)`.
struct TensorRef {
    storage_key: String,
    dtype: DType,
    elem: usize,
    offset: usize,
    shape: Vec<usize>,
    stride: Vec<usize>,
}

fn usizes(v: &Value) -> Option<Vec<usize>> {
    v.as_seq()?
        .iter()
        .map(|x| x.as_int().and_then(|i| usize::try_from(i).ok()))
        .collect()
}

fn tensor_ref(v: &Value) -> Result<TensorRef, String> {
    let Value::Call { callable, args } = v else {
        return Err("não é um tensor".into());
    };
    let args = args.as_seq().ok_or("argumentos ilegíveis")?;
    match callable.as_global() {
        // nn.Parameter(tensor, requires_grad, hooks)
        Some(("torch._utils", "_rebuild_parameter")) => return tensor_ref(args.first().ok_or("vazio")?),
        // _rebuild_from_type_v2(func, type, args, state): a Tensor subclass around func(*args).
        Some(("torch._tensor", "_rebuild_from_type_v2")) if args.len() >= 3 => {
            let inner = Value::Call {
                callable: args[0].clone(),
                args: args[2].clone(),
            };
            return tensor_ref(&inner);
        }
        Some(("torch._utils", "_rebuild_tensor_v2")) if args.len() >= 4 => {}
        Some((m, n)) => return Err(format!("é construído por {m}.{n}, não por _rebuild_tensor_v2")),
        None => return Err("não é um tensor".into()),
    }
    // ("storage", torch.FloatStorage, key, location, numel)
    let Value::PersistentId(id) = &*args[0] else {
        return Err("sem o armazenamento (storage)".into());
    };
    let id = id.as_seq().ok_or("storage ilegível")?;
    if id.len() < 3 || id[0].as_str() != Some("storage") {
        return Err("storage ilegível".into());
    }
    let class = id[1].as_global().map(|(_, n)| n).ok_or("storage sem tipo")?;
    let (dtype, elem) =
        storage_dtype(class).ok_or_else(|| format!("tem o tipo {class}, que não é de ponto flutuante"))?;
    let storage_key = id[2].as_str().ok_or("storage sem nome")?.to_string();
    if storage_key.contains('/') || storage_key.contains("..") {
        return Err("storage com nome inválido".into());
    }
    Ok(TensorRef {
        storage_key,
        dtype,
        elem,
        offset: args[1]
            .as_int()
            .and_then(|i| usize::try_from(i).ok())
            .ok_or("offset ilegível")?,
        shape: usizes(&args[2]).ok_or("forma ilegível")?,
        stride: usizes(&args[3]).ok_or("stride ilegível")?,
    })
}

/// The tensor's values from its storage's bytes (little-endian, row-major, as PyTorch writes them).
fn tensor_values(t: &TensorRef, storage: &[u8]) -> Result<Tensor, String> {
    if t.stride.len() != t.shape.len() {
        return Err("forma e stride de tamanhos diferentes".into());
    }
    let mut expected = 1usize;
    for (&d, &s) in t.shape.iter().zip(&t.stride).rev() {
        if d > 1 && s != expected {
            return Err("não é contíguo na memória".into());
        }
        expected = expected.checked_mul(d).ok_or("grande demais")?;
    }
    let numel = expected;
    let range = t
        .offset
        .checked_add(numel)
        .and_then(|end| Some(t.offset.checked_mul(t.elem)?..end.checked_mul(t.elem)?))
        .filter(|r| r.end <= storage.len())
        .ok_or_else(|| format!("pede {numel} valores além do fim do seu armazenamento"))?;
    Tensor::from_raw_buffer(&storage[range], t.dtype, &t.shape, &Device::Cpu).map_err(|e| e.to_string())
}

/// The state dict of `policy.pth`, read from the zip PyTorch writes (`<name>/data.pkl` and
/// `<name>/data/<key>`), without unpickling.
fn read_state_dict(pth: &[u8], budget: &mut Budget) -> Result<HashMap<String, Tensor>, Sb3Error> {
    let mut zip = ZipArchive::new(Cursor::new(pth)).map_err(|e| match e {
        ZipError::InvalidArchive(_) => bad_tensor("policy.pth não é um arquivo salvo por torch.save"),
        e => zip_error("policy.pth", e),
    })?;
    check_entries(&zip, "policy.pth")?;
    let pkl = zip
        .file_names()
        .find(|n| n.ends_with("/data.pkl") && n.matches('/').count() == 1)
        .map(str::to_string)
        .ok_or_else(|| bad_tensor("policy.pth não tem o data.pkl de um arquivo do PyTorch"))?;
    let dir = pkl.trim_end_matches("data.pkl").to_string();
    if zip.index_for_name(&format!("{dir}byteorder")).is_some() {
        let order = read_entry(&mut zip, &format!("{dir}byteorder"), 16, budget)?;
        if order != b"little" {
            return Err(bad_tensor("os pesos estão gravados em big-endian"));
        }
    }
    let pickled = read_entry(&mut zip, &pkl, MAX_PICKLE_BYTES, budget)?;
    let mut root = pickle::parse(&pickled).map_err(|e| bad_tensor(format!("não consegui ler {pkl}: {e}")))?;
    // OrderedDict's attributes (`_metadata`) come as a BUILD around the dict.
    while let Value::Build { obj, .. } = &*root {
        root = obj.clone();
    }
    let Value::Dict(pairs) = &*root else {
        return Err(bad_tensor("policy.pth não contém um state_dict"));
    };
    let mut storages: HashMap<String, Vec<u8>> = HashMap::new();
    let mut tensors = HashMap::new();
    for (key, value) in pairs {
        let name = key
            .as_str()
            .ok_or_else(|| bad_tensor("o state_dict tem uma chave que não é texto"))?;
        let t = tensor_ref(value).map_err(|e| bad_tensor(format!("o tensor {name} {e}")))?;
        if !storages.contains_key(&t.storage_key) {
            let entry = format!("{dir}data/{}", t.storage_key);
            if zip.index_for_name(&entry).is_none() {
                return Err(bad_tensor(format!("falta {entry}, com os valores de {name}")));
            }
            let bytes = read_entry(&mut zip, &entry, MAX_UNPACKED_BYTES, budget)?;
            storages.insert(t.storage_key.clone(), bytes);
        }
        let tensor =
            tensor_values(&t, &storages[&t.storage_key]).map_err(|e| bad_tensor(format!("o tensor {name} {e}")))?;
        if tensors.insert(name.to_string(), tensor).is_some() {
            return Err(bad_tensor(format!("o tensor {name} aparece duas vezes")));
        }
    }
    Ok(tensors)
}

/// The hidden-layer widths of `mlp_extractor.<net>`: `[64, 64]` for SB3's default, with its
/// Linear layers at indices 0 and 2 of the `nn.Sequential` (activations between them).
fn hidden_widths(tensors: &HashMap<String, Tensor>, net: &str) -> (Vec<usize>, Vec<usize>) {
    let prefix = format!("mlp_extractor.{net}.");
    let mut layers: Vec<(usize, usize)> = tensors
        .iter()
        .filter_map(|(name, t)| {
            let i = name.strip_prefix(&prefix)?.strip_suffix(".weight")?.parse().ok()?;
            Some((i, t.dims().first().copied().unwrap_or(0)))
        })
        .collect();
    layers.sort_unstable();
    layers.into_iter().unzip()
}

/// Our `ActorCritic` from SB3's tensors, once the architecture is known to be ours.
fn build_policy(
    observation_space: &Space,
    action_space: &Space,
    tensors: &HashMap<String, Tensor>,
) -> Result<ActorCritic, Sb3Error> {
    if tensors.keys().any(|k| k.starts_with("mlp_extractor.shared_net")) {
        return Err(unsupported(
            "camadas compartilhadas entre política e valor (shared_net, do SB3 anterior ao 1.8)",
        ));
    }
    let (pi_idx, pi) = hidden_widths(tensors, "policy_net");
    let (vf_idx, vf) = hidden_widths(tensors, "value_net");
    if pi.is_empty() && vf.is_empty() {
        return Err(bad_tensor(
            "não há as camadas do MlpPolicy (mlp_extractor.policy_net e mlp_extractor.value_net)",
        ));
    }
    if pi != HIDDEN || vf != HIDDEN || pi_idx != [0, 2] || vf_idx != [0, 2] {
        return Err(unsupported(format!(
            "a arquitetura net_arch=dict(pi={pi:?}, vf={vf:?}); o Reforço avalia a padrão do PPO, \
             dict(pi={HIDDEN:?}, vf={HIDDEN:?})"
        )));
    }
    let policy = policy_from_state_dict(observation_space, action_space, tensors).map_err(|e| match e {
        StateDictError::Missing { name } => bad_tensor(format!("falta o tensor {name}")),
        StateDictError::Shape { name, got, expected } => bad_tensor(format!(
            "o tensor {name} tem forma {got:?}, mas as observações {} e as ações {} do modelo pedem {expected:?}",
            describe_space(observation_space),
            describe_space(action_space)
        )),
        StateDictError::Values { name, message } => bad_tensor(format!("o tensor {name}: {message}")),
    })?;
    let mut extra: Vec<&str> = tensors
        .keys()
        .map(String::as_str)
        .filter(|k| !policy.tensors().iter().any(|s| s.name == *k))
        .collect();
    if !extra.is_empty() {
        extra.sort_unstable();
        extra.truncate(4);
        return Err(unsupported(format!(
            "tensores que o MlpPolicy padrão não tem ({})",
            extra.join(", ")
        )));
    }
    if policy.params().iter().any(|v| !v.is_finite()) {
        return Err(bad_tensor("há pesos NaN ou infinitos"));
    }
    Ok(policy)
}

// ---------------------------------------------------------------------------------------------
// Which hosted env

/// A space as Gymnasium prints it: `Discrete(2)`, `Box(-1.0, 1.0, (2,))`,
/// `Box([-4.8, -inf, …], [4.8, inf, …], (4,))`. An unbounded side shows as `inf` whether it is
/// stored as infinity or as `f32::MAX` (see [`spaces_match`]).
pub fn describe_space(space: &Space) -> String {
    match space {
        Space::Discrete { n } => format!("Discrete({n})"),
        Space::Box { low, high, shape } => {
            let num = |v: f32| {
                if v.is_infinite() || v.abs() == f32::MAX {
                    if v > 0.0 { "inf" } else { "-inf" }.to_string()
                } else {
                    format!("{v:?}")
                }
            };
            let bounds = |v: &[f32]| {
                if v.windows(2).all(|w| w[0] == w[1]) && !v.is_empty() {
                    num(v[0])
                } else {
                    format!("[{}]", v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", "))
                }
            };
            let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
            let shape = if dims.len() == 1 {
                format!("({},)", dims[0])
            } else {
                format!("({})", dims.join(", "))
            };
            format!("Box({}, {}, {shape})", bounds(low), bounds(high))
        }
    }
}

/// Whether two spaces are the same: equal `n` for `Discrete`; for `Box`, the same shape and
/// bounds equal within float tolerance (SB3 stores them as numpy prints them, to 8 digits), an
/// unbounded side being ±inf or ±`f32::MAX`.
pub fn spaces_match(a: &Space, b: &Space) -> bool {
    // Unbounded is ±inf in Gymnasium 1.x and ±f32::MAX (`np.finfo(np.float32).max`) in older
    // envs, ours among them: the same bound.
    let close = |x: f32, y: f32| {
        let unbounded = |v: f32| v.is_infinite() || v.abs() == f32::MAX;
        if unbounded(x) || unbounded(y) {
            return unbounded(x) && unbounded(y) && x.signum() == y.signum();
        }
        let (x, y) = (x as f64, y as f64);
        (x - y).abs() <= 1e-5 * (1.0 + x.abs().max(y.abs()))
    };
    match (a, b) {
        (Space::Discrete { n: x }, Space::Discrete { n: y }) => x == y,
        (
            Space::Box {
                low: l1,
                high: h1,
                shape: s1,
            },
            Space::Box {
                low: l2,
                high: h2,
                shape: s2,
            },
        ) => {
            s1 == s2
                && l1.len() == l2.len()
                && h1.len() == h2.len()
                && l1.iter().zip(l2).all(|(x, y)| close(*x, *y))
                && h1.iter().zip(h2).all(|(x, y)| close(*x, *y))
        }
        _ => false,
    }
}

/// The spaces of the hosted env `id`, built with its default options.
fn env_spaces(id: &str) -> Option<(Space, Space)> {
    let env = make(id, &MakeOptions::default()).ok()?;
    Some((env.observation_space().clone(), env.action_space().clone()))
}

/// The hosted envs (with their default options) whose observation and action spaces are the
/// model's, in the registry's order.
pub fn matching_envs(model: &Sb3Model) -> Vec<&'static str> {
    registry()
        .iter()
        .filter(|s| {
            env_spaces(s.id).is_some_and(|(obs, act)| {
                spaces_match(&model.observation_space, &obs) && spaces_match(&model.action_space, &act)
            })
        })
        .map(|s| s.id)
        .collect()
}

/// The env to evaluate the model on: `requested` if given and its spaces are the model's, else
/// the one hosted env that matches.
pub fn resolve_env(model: &Sb3Model, requested: Option<&str>) -> Result<&'static str, Sb3Error> {
    let known = || registry().iter().map(|s| s.id).collect::<Vec<_>>().join(", ");
    if let Some(id) = requested {
        let spec = spec(id).map_err(|_| Sb3Error::UnknownEnv {
            env_id: id.to_string(),
            known: known(),
        })?;
        let (obs, act) = env_spaces(spec.id).ok_or_else(|| Sb3Error::UnknownEnv {
            env_id: id.to_string(),
            known: known(),
        })?;
        if spaces_match(&model.observation_space, &obs) && spaces_match(&model.action_space, &act) {
            return Ok(spec.id);
        }
        return Err(Sb3Error::SpacesMismatch {
            env_id: spec.id.to_string(),
            env_observation: describe_space(&obs),
            env_action: describe_space(&act),
            model_observation: describe_space(&model.observation_space),
            model_action: describe_space(&model.action_space),
        });
    }
    match matching_envs(model).as_slice() {
        [id] => Ok(id),
        [] => Err(Sb3Error::NoMatchingEnv {
            model_observation: describe_space(&model.observation_space),
            model_action: describe_space(&model.action_space),
            hosted: registry()
                .iter()
                .filter_map(|s| {
                    let (obs, act) = env_spaces(s.id)?;
                    Some(format!(
                        "{} (observações {}, ações {})",
                        s.id,
                        describe_space(&obs),
                        describe_space(&act)
                    ))
                })
                .collect::<Vec<_>>()
                .join("; "),
        }),
        many => Err(Sb3Error::AmbiguousEnv {
            candidates: many.iter().map(|s| s.to_string()).collect(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use std::io::Write;

    use serde_json::json;
    use zip::write::SimpleFileOptions;
    use zip::{CompressionMethod, ZipWriter};

    use super::*;
    use crate::rl::ppo::mlp::Tape;

    fn fixture(name: &str) -> Vec<u8> {
        let path = format!("{}/tests/fixtures/sb3/{name}", env!("CARGO_MANIFEST_DIR"));
        std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}; run tests/fixtures/sb3/make_fixtures.py"))
    }

    fn fixture_json(name: &str) -> Json {
        serde_json::from_slice(&fixture(name)).unwrap()
    }

    /// The entries of a zip, in order.
    fn entries(bytes: &[u8]) -> Vec<(String, Vec<u8>)> {
        let mut zip = ZipArchive::new(Cursor::new(bytes)).unwrap();
        (0..zip.len())
            .map(|i| {
                let mut f = zip.by_index(i).unwrap();
                let mut v = Vec::new();
                f.read_to_end(&mut v).unwrap();
                (f.name().to_string(), v)
            })
            .collect()
    }

    fn zip_of(entries: &[(String, Vec<u8>)], method: CompressionMethod) -> Vec<u8> {
        let mut w = ZipWriter::new(Cursor::new(Vec::new()));
        for (name, bytes) in entries {
            w.start_file(name.as_str(), SimpleFileOptions::default().compression_method(method))
                .unwrap();
            w.write_all(bytes).unwrap();
        }
        w.finish().unwrap().into_inner()
    }

    /// `zip` with its `data` JSON edited.
    fn with_data(zip: &[u8], edit: impl FnOnce(&mut Map<String, Json>)) -> Vec<u8> {
        let mut e = entries(zip);
        let data = e.iter_mut().find(|(n, _)| n == "data").unwrap();
        let mut map: Map<String, Json> = serde_json::from_slice(&data.1).unwrap();
        edit(&mut map);
        data.1 = serde_json::to_vec(&map).unwrap();
        zip_of(&e, CompressionMethod::Stored)
    }

    fn base64(bytes: &[u8]) -> String {
        const ABC: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        let mut out = String::new();
        for c in bytes.chunks(3) {
            let n = c
                .iter()
                .enumerate()
                .fold(0u32, |acc, (i, &b)| acc | (b as u32) << (16 - 8 * i));
            for i in 0..=c.len() {
                out.push(ABC[(n >> (18 - 6 * i) & 63) as usize] as char);
            }
            out.push_str(&"=".repeat(3 - c.len()));
        }
        out
    }

    /// A pickle (protocol 2) of a reference to `module.name`, as `:serialized:` holds it.
    fn pickled_global(module: &str, name: &str) -> String {
        let mut p = vec![0x80, 2, b'c'];
        p.extend_from_slice(format!("{module}\n{name}\n.").as_bytes());
        base64(&p)
    }

    fn err(bytes: &[u8]) -> Sb3Error {
        read_sb3_zip(bytes).expect_err("should be refused")
    }

    #[test]
    fn base64_encoder_of_the_tests_matches_the_decoder() {
        for s in [&b""[..], b"M", b"Ma", b"Man", b"\x80\x02cfoo\nBar\n."] {
            assert_eq!(pickle::base64_decode(&base64(s)).unwrap(), s);
        }
    }

    #[test]
    fn reads_the_ppo_cartpole_fixture_with_sb3s_own_outputs() {
        let model = read_sb3_zip(&fixture("ppo_cartpole.zip")).unwrap();
        assert_eq!(model.algorithm, "PPO");
        assert_eq!(model.sb3_version.as_deref(), Some("2.9.2"));
        assert_eq!(model.num_timesteps, Some(16_384));
        assert_eq!(model.action_space, Space::Discrete { n: 2 });
        let Space::Box { low, high, shape } = &model.observation_space else {
            panic!("{:?}", model.observation_space)
        };
        assert_eq!(shape, &[4]);
        assert_eq!(low[0], -4.8);
        assert_eq!(low[1], f32::NEG_INFINITY);
        assert_eq!(high[3], f32::INFINITY);
        assert!((high[2] - 0.418_879).abs() < 1e-6);

        // SB3's action_net output and V(s) for the same observations.
        let probe = &fixture_json("ppo_cartpole_expected.json")["probe"];
        check_probe(&model.policy, probe);
    }

    fn check_probe(policy: &ActorCritic, probe: &Json) {
        let rows = |k: &str| -> Vec<Vec<f32>> {
            probe[k]
                .as_array()
                .unwrap()
                .iter()
                .map(|r| match r {
                    Json::Array(a) => a.iter().map(|x| x.as_f64().unwrap() as f32).collect(),
                    x => vec![x.as_f64().unwrap() as f32],
                })
                .collect()
        };
        let (obs, heads, values) = (rows("obs"), rows("action_head"), rows("values"));
        assert!(obs.len() >= 6);
        for ((o, h), v) in obs.iter().zip(&heads).zip(&values) {
            let ours = policy.head(o);
            for (a, b) in ours.iter().zip(h) {
                assert!(
                    (a - b).abs() <= 1e-5 * (1.0 + b.abs()),
                    "head {ours:?} vs SB3 {h:?} for {o:?}"
                );
            }
            let mut value = [0.0f32];
            policy.values(o, &mut Tape::default(), &mut value);
            assert!(
                (value[0] - v[0]).abs() <= 1e-5 * (1.0 + v[0].abs()),
                "V {value:?} vs SB3 {v:?}"
            );
        }
        if let Some(log_std) = probe.get("log_std") {
            let want: Vec<f32> = log_std
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap() as f32)
                .collect();
            assert_eq!(policy.log_std_values(), want.as_slice());
        }
    }

    #[test]
    fn reads_a_box_action_model_with_its_log_std() {
        let model = read_sb3_zip(&fixture("ppo_pendulum.zip")).unwrap();
        assert_eq!(
            model.observation_space,
            Space::vector_box(vec![-1.0, -1.0, -8.0], vec![1.0, 1.0, 8.0])
        );
        assert_eq!(model.action_space, Space::uniform_box(-2.0, 2.0, 1));
        check_probe(&model.policy, &fixture_json("ppo_pendulum_probe.json"));
        assert!(matching_envs(&model).is_empty());
    }

    #[test]
    fn other_algorithms_are_named() {
        for (file, name) in [("a2c_cartpole.zip", "A2C"), ("dqn_cartpole.zip", "DQN")] {
            match err(&fixture(file)) {
                Sb3Error::NotPpo { algorithm } => assert_eq!(algorithm, name),
                e => panic!("{file}: {e:?}"),
            }
        }
    }

    #[test]
    fn relu_and_other_layer_sizes_are_refused() {
        let relu = fixture("ppo_cartpole_relu.zip");
        let e = err(&relu);
        assert_eq!(e.code(), "upload_unsupported");
        assert!(e.to_string().contains("ReLU"), "{e}");
        // The same file, its policy_kwargs forgotten: the tensors still tell the layer sizes.
        let e = err(&with_data(&relu, |d| {
            d.insert("policy_kwargs".into(), json!({}));
        }));
        assert!(e.to_string().contains("pi=[8, 8]"), "{e}");
        assert_eq!(e.code(), "upload_unsupported");
    }

    #[test]
    fn explicit_tanh_and_inert_kwargs_are_accepted() {
        let zip = fixture("ppo_cartpole.zip");
        // dict(activation_fn=nn.Tanh), as SB3 2.9 saves it.
        let tanh = "gAWVOwAAAAAAAAB9lIwNYWN0aXZhdGlvbl9mbpSMG3RvcmNoLm5uLm1vZHVsZXMuYWN0aXZhdGlvbpSMBFRhbmiUk5RzLg==";
        let ok = with_data(&zip, |d| {
            d.insert(
                "policy_kwargs".into(),
                json!({":type:": "<class 'dict'>", ":serialized:": tanh,
                       "activation_fn": "<class 'torch.nn.modules.activation.Tanh'>"}),
            );
        });
        read_sb3_zip(&ok).unwrap();
        let ok = with_data(&zip, |d| {
            d.insert(
                "policy_kwargs".into(),
                json!({"net_arch": {"pi": [64, 64], "vf": [64, 64]}, "ortho_init": false}),
            );
        });
        read_sb3_zip(&ok).unwrap();
        let bad = with_data(&zip, |d| {
            d.insert("policy_kwargs".into(), json!({"lstm_hidden_size": 64}));
        });
        assert!(err(&bad).to_string().contains("lstm_hidden_size"));
    }

    #[test]
    fn policy_variants_are_refused_with_their_sb3_name() {
        let zip = fixture("ppo_cartpole.zip");
        for (class, shown) in [
            ("ActorCriticCnnPolicy", "CnnPolicy"),
            ("MultiInputActorCriticPolicy", "MultiInputPolicy"),
        ] {
            let edited = with_data(&zip, |d| {
                d["policy_class"][":serialized:"] = json!(pickled_global("stable_baselines3.common.policies", class));
            });
            let e = err(&edited);
            assert!(e.to_string().contains(shown), "{e}");
        }
        let sde = with_data(&zip, |d| {
            d.insert("use_sde".into(), json!(true));
        });
        assert!(err(&sde).to_string().contains("use_sde"));
        let vecnorm = with_data(&zip, |d| {
            d["_last_original_obs"] = d["_last_obs"].clone();
        });
        assert!(err(&vecnorm).to_string().contains("VecNormalize"));
        let dict_obs = with_data(&zip, |d| {
            d["observation_space"][":type:"] = json!("<class 'gymnasium.spaces.dict.Dict'>");
        });
        assert!(err(&dict_obs).to_string().contains("Dict"));
        let recurrent = with_data(&zip, |d| {
            d["policy_class"][":serialized:"] = json!(pickled_global(
                "sb3_contrib.common.recurrent.policies",
                "RecurrentActorCriticPolicy"
            ));
        });
        assert_eq!(
            err(&recurrent),
            Sb3Error::NotPpo {
                algorithm: "RecurrentPPO (do sb3-contrib)".into()
            }
        );
    }

    #[test]
    fn spaces_that_contradict_the_tensors_are_bad_tensors() {
        let zip = fixture("ppo_cartpole.zip");
        let edited = with_data(&zip, |d| {
            let obs = &mut d["observation_space"];
            obs["_shape"] = json!([5]);
            obs["low"] = json!("[-1. -1. -1. -1. -1.]");
            obs["high"] = json!("[1. 1. 1. 1. 1.]");
        });
        let e = err(&edited);
        assert_eq!(e.code(), "upload_bad_tensor");
        assert!(
            e.to_string().contains("[64, 4]") && e.to_string().contains("[64, 5]"),
            "{e}"
        );
        let three_actions = with_data(&zip, |d| d["action_space"]["n"] = json!("3"));
        assert_eq!(err(&three_actions).code(), "upload_bad_tensor");
    }

    #[test]
    fn a_zip_bomb_stops_at_the_budget() {
        let mut e = entries(&fixture("ppo_cartpole.zip"));
        // 20 MiB of zeros deflate to about 20 KB.
        e.push(("policy.pth".into(), vec![0u8; 20 << 20]));
        e.retain(|(n, b)| n != "policy.pth" || b.len() > 1 << 20);
        let bomb = zip_of(&e, CompressionMethod::Deflated);
        assert!(bomb.len() < 200_000, "{}", bomb.len());
        let e = err(&bomb);
        assert_eq!(e.code(), "upload_too_large");
        assert!(
            matches!(e, Sb3Error::Inflated { ref entry, .. } if entry == "policy.pth"),
            "{e:?}"
        );
    }

    #[test]
    fn an_upload_cut_anywhere_is_corrupt() {
        let zip = fixture("ppo_cartpole.zip");
        let n = zip.len();
        for cut in (4..n).step_by(331).chain([n - 1, n - 21, n - 22, n - 23, n - 100]) {
            let e = err(&zip[..cut]);
            assert_eq!(e.code(), "upload_corrupt", "cut at {cut} of {n}: {e:?}");
        }
    }

    #[test]
    fn a_policy_pth_that_is_not_pytorchs_is_refused() {
        let mut e = entries(&fixture("ppo_cartpole.zip"));
        for (n, b) in &mut e {
            if n == "policy.pth" {
                *b = b"not a torch file".to_vec();
            }
        }
        assert_eq!(err(&zip_of(&e, CompressionMethod::Stored)).code(), "upload_bad_tensor");
    }

    #[test]
    fn deflated_entries_are_read() {
        // SB3 stores its entries; a student's zip tool may deflate them: same model.
        let e = entries(&fixture("ppo_cartpole.zip"));
        let deflated = read_sb3_zip(&zip_of(&e, CompressionMethod::Deflated)).unwrap();
        let stored = read_sb3_zip(&fixture("ppo_cartpole.zip")).unwrap();
        assert_eq!(deflated.policy.params(), stored.policy.params());
    }

    #[test]
    fn numpy_printed_arrays_parse() {
        let f = |s: &str| floats(&json!(s));
        assert_eq!(
            f("[-4.8               -inf -0.41887903        -inf]").unwrap(),
            [-4.8, f32::NEG_INFINITY, -0.418_879_03, f32::NEG_INFINITY]
        );
        assert_eq!(
            f("[ 1.e+00 -2.5e-03\n  3.4028235e+38]").unwrap(),
            [1.0, -0.0025, f32::MAX]
        );
        assert_eq!(f("-1.0").unwrap(), [-1.0]);
        assert_eq!(f("[0. 0. ... 0. 0.]"), None);
        assert_eq!(f("[nan 1.]"), None);
        assert_eq!(floats(&json!([[1, 2], [3.5, -1]])).unwrap(), [1.0, 2.0, 3.5, -1.0]);
    }

    #[test]
    fn spaces_are_described_and_matched_as_gymnasium_would() {
        let cartpole = Space::vector_box(
            vec![-4.8, f32::NEG_INFINITY, -0.418_879_03, f32::NEG_INFINITY],
            vec![4.8, f32::INFINITY, 0.418_879_03, f32::INFINITY],
        );
        assert_eq!(
            describe_space(&cartpole),
            "Box([-4.8, -inf, -0.41887903, -inf], [4.8, inf, 0.41887903, inf], (4,))"
        );
        assert_eq!(
            describe_space(&Space::uniform_box(-1.0, 1.0, 2)),
            "Box(-1.0, 1.0, (2,))"
        );
        assert_eq!(describe_space(&Space::Discrete { n: 3 }), "Discrete(3)");
        assert_eq!(
            describe_space(&Space::vector_box(vec![-f32::MAX, 0.5], vec![f32::MAX, 1.0])),
            "Box([-inf, 0.5], [inf, 1.0], (2,))"
        );
        // numpy's 8 digits are within tolerance; a different bound, infinity or shape is not.
        let printed = Space::vector_box(
            vec![-4.8, f32::NEG_INFINITY, -0.418_879, f32::NEG_INFINITY],
            vec![4.8, f32::INFINITY, 0.418_879, f32::INFINITY],
        );
        assert!(spaces_match(&cartpole, &printed));
        let mut other = cartpole.clone();
        if let Space::Box { high, .. } = &mut other {
            high[0] = 4.9;
        }
        assert!(!spaces_match(&cartpole, &other));
        if let Space::Box { high, .. } = &mut other {
            high[0] = 4.8;
            high[1] = 1e30;
        }
        assert!(!spaces_match(&cartpole, &other));
        // Older gym's "unbounded", np.finfo(np.float32).max, is Gymnasium 1.x's inf; not -inf.
        if let Space::Box { high, .. } = &mut other {
            high[1] = f32::MAX;
        }
        assert!(spaces_match(&cartpole, &other));
        if let Space::Box { high, .. } = &mut other {
            high[1] = -f32::MAX;
        }
        assert!(!spaces_match(&cartpole, &other));
        assert!(!spaces_match(
            &Space::uniform_box(-1.0, 1.0, 2),
            &Space::uniform_box(-1.0, 1.0, 3)
        ));
        assert!(!spaces_match(&Space::Discrete { n: 2 }, &Space::Discrete { n: 3 }));
        assert!(!spaces_match(
            &Space::Discrete { n: 2 },
            &Space::uniform_box(0.0, 1.0, 1)
        ));
    }

    #[test]
    fn sizes_read_in_portuguese() {
        assert_eq!(mb(MAX_UPLOAD_BYTES), "5 MB");
        assert_eq!(mb(MAX_UPLOAD_BYTES + MAX_UPLOAD_BYTES / 10), "5,5 MB");
        assert_eq!(mb(MAX_UPLOAD_BYTES + 1), "5,1 MB");
    }
}
