//! What the web node and the workers write into the engine, as JSON.

use std::collections::BTreeMap;

use hmac::{Hmac, Mac};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::jobs::{JobEvent, JobId, JobSpec};

/// What the web node and the workers speak; each refuses a peer of another one (its dispatches,
/// its heartbeats).
pub const PROTOCOL: u32 = 2;

/// One run of a job, queued in `REFORCO_WORK`. A resumed job's `spec.start` names its checkpoint
/// by its data-dir path, which is also its name in the files bucket.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dispatch {
    pub job_id: JobId,
    pub generation: u64,
    pub spec: JobSpec,
    /// The run's secret, which only the web node can make: the worker seals each message of the
    /// run with it ([`seal`]), so a message of a run whose dispatch its sender never got is refused.
    pub secret: String,
    pub protocol: u32,
}

/// What the web node wants of a job's run: the one current `generation`, and what it should do.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Control {
    pub generation: u64,
    pub command: Command,
    /// Someone watches the job live: the worker sends viewer frames.
    pub viewers: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Command {
    Run,
    /// The owner stopped the job: it ends `stopped`, keeping its model.
    Stop,
    /// The web node is shutting down: the job checkpoints and ends `interrupted`.
    Interrupt,
}

/// Who holds a run, and where it can go on from; rewritten by its holder every heartbeat.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub generation: u64,
    pub worker: String,
    pub host: String,
    /// The newest checkpoint this run uploaded (its files-bucket name), if any.
    pub checkpoint: Option<String>,
    pub num_timesteps: u64,
}

/// One message of a run in `REFORCO_EVENTS`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Envelope {
    pub generation: u64,
    pub worker: String,
    /// The run record's revision when this worker claimed the run (0 before any claim): after a
    /// takeover, the web node takes only the newest claim's messages.
    pub claim: u64,
    /// Counts the claim's messages (it names each for JetStream's de-duplication of a retried publish).
    pub seq: u64,
    /// When the worker sent it (Unix ms, the worker's clock): the web node measures the delay.
    pub sent_ms: u64,
    pub body: Body,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Body {
    /// A worker took the run (a resumed run's first event then says from which step).
    Claimed { host: String },
    /// The run's events, in order, as many as were ready at once. Their files are uploaded first,
    /// and `digests` holds each one's SHA-256 ([`digest`]) by its name: sealed with the run's
    /// secret, so a file someone else put in the bucket under that name is refused.
    Events {
        events: Vec<JobEvent>,
        #[serde(default)]
        digests: BTreeMap<String, String>,
    },
    /// The run is over; nothing of this generation follows.
    Ended { outcome: Ended },
    /// Events too large for one message: the sealed envelope of a [`Body::Events`] is in the files
    /// bucket under `object` (within this claim's names).
    Stored { object: String },
}

/// A run's message as it travels: the envelope's JSON and its HMAC-SHA256 under the run's secret.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sealed {
    pub envelope: String,
    pub mac: String,
}

fn mac_of(secret: &str, bytes: &[u8]) -> Hmac<Sha256> {
    let mut mac = Hmac::<Sha256>::new_from_slice(secret.as_bytes()).expect("HMAC takes a key of any length");
    mac.update(bytes);
    mac
}

/// `envelope` sealed under the run's `secret`, as bytes to publish.
pub fn seal(secret: &str, envelope: &Envelope) -> Vec<u8> {
    let json = serde_json::to_string(envelope).expect("an envelope is plain data");
    let mac = hex(&mac_of(secret, json.as_bytes()).finalize().into_bytes());
    serde_json::to_vec(&Sealed { envelope: json, mac }).expect("plain data")
}

/// The envelope `bytes` hold, if it was sealed under `secret`; otherwise why not, and the name
/// its sender gave (unverified).
pub fn unseal(secret: &str, bytes: &[u8]) -> Result<Envelope, (&'static str, Option<String>)> {
    let sealed: Sealed = serde_json::from_slice(bytes).map_err(|_| ("ilegível", None))?;
    let claimed = || {
        serde_json::from_str::<serde_json::Value>(&sealed.envelope)
            .ok()
            .and_then(|v| v["worker"].as_str().map(str::to_string))
    };
    let Some(mac) = unhex(&sealed.mac) else {
        return Err(("sem selo", claimed()));
    };
    if mac_of(secret, sealed.envelope.as_bytes()).verify_slice(&mac).is_err() {
        return Err(("selo inválido", claimed()));
    }
    serde_json::from_str(&sealed.envelope).map_err(|_| ("ilegível", claimed()))
}

/// Lowercase hexadecimal.
/// The SHA-256 of a file's bytes, in hex, as [`Body::Events`] carries it.
pub fn digest(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn unhex(s: &str) -> Option<Vec<u8>> {
    s.len()
        .is_multiple_of(2)
        .then(|| {
            (0..s.len())
                .step_by(2)
                .map(|i| u8::from_str_radix(s.get(i..i + 2)?, 16).ok())
                .collect()
        })
        .flatten()
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Ended {
    Finished,
    Cancelled,
    Failed { error: String },
}

/// A worker as it reports itself every heartbeat.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct WorkerStatus {
    pub id: String,
    pub host: String,
    /// Jobs it trains at once.
    pub slots: usize,
    /// The jobs it trains now.
    pub jobs: Vec<JobId>,
    /// When it started (Unix ms, its own clock).
    pub started_ms: u64,
    /// The protocol it speaks ([`PROTOCOL`]); 0 for a worker from before there was one.
    #[serde(default)]
    pub protocol: u32,
}

/// A file's name in the files bucket: its data-dir path under the name of whoever wrote it (a
/// claim, `c<revision>`, or the web node's dispatch, `g<generation>`), so that a holder that has
/// lost its run can never overwrite what the new holder wrote.
pub(super) fn object_name(writer: &str, path: &str) -> String {
    format!("{writer}/{path}")
}

/// The data-dir path an object name holds.
pub(super) fn path_of(object: &str) -> &str {
    object.split_once('/').map_or(object, |(_, path)| path)
}

pub(super) fn to_bytes<T: Serialize>(value: &T) -> bytes::Bytes {
    serde_json::to_vec(value).expect("plain data").into()
}

/// Now, in Unix milliseconds.
pub fn unix_ms() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn envelope() -> Envelope {
        Envelope {
            generation: 7,
            worker: "w1".into(),
            claim: 3,
            seq: 0,
            sent_ms: 1,
            body: Body::Claimed { host: "h".into() },
        }
    }

    #[test]
    fn only_the_runs_secret_opens_a_sealed_message() {
        let sealed = seal("segredo", &envelope());
        assert_eq!(unseal("segredo", &sealed).unwrap(), envelope());
        assert_eq!(
            unseal("outro", &sealed).unwrap_err(),
            ("selo inválido", Some("w1".into()))
        );
        let mut forged: Sealed = serde_json::from_slice(&sealed).unwrap();
        forged.envelope = forged.envelope.replace("\"claim\":3", "\"claim\":4");
        assert_eq!(
            unseal("segredo", &serde_json::to_vec(&forged).unwrap()).unwrap_err().0,
            "selo inválido"
        );
        let bare = serde_json::to_vec(&envelope()).unwrap();
        assert!(unseal("segredo", &bare).is_err(), "an unsealed envelope is refused");
    }
}
