//! A minimal TensorBoard event-file writer: scalars only, no dependency beyond `crc32c`.
//!
//! TensorBoard reads *event files*: a sequence of TFRecords, each holding one serialized
//! `tensorflow.Event` protobuf. Only the few fields scalars need are written here:
//!
//! ```text
//! Event   { double wall_time = 1; int64 step = 2; string file_version = 3; Summary summary = 5; }
//! Summary { repeated Value value = 1; }
//! Value   { string tag = 1; float simple_value = 2; }   // simple_value is in a oneof
//! ```
//!
//! A TFRecord is `u64 length (LE) | masked crc32c(length bytes) | data | masked crc32c(data)`,
//! both crcs as `u32` LE, with `mask(c) = ((c >> 15) | (c << 17)) + 0xa282ead8` (wrapping).
//!
//! Runs are laid out as Stable-Baselines3 lays them out: `<log_dir>/<prefix>_<N>` with `N` one more
//! than the largest existing run (`PPO_1`, `PPO_2`, ...), so `tensorboard --logdir <log_dir>`
//! shows every run side by side. The events file is named as PyTorch's `SummaryWriter` names it,
//! `events.out.tfevents.<unix secs>.<hostname>.<pid>.<counter>`.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

/// The `file_version` of the first event of every file; TensorBoard checks for it.
const FILE_VERSION: &str = "brain.Event:2";

/// Distinguishes files created by this process within the same second (PyTorch's global uid).
static FILE_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes scalar summaries for one run to a TensorBoard events file.
///
/// Writes are buffered; they reach the file on [`flush`](Self::flush) and when the writer is
/// dropped. Call `flush` now and then (e.g. after each rollout) to see a running job live in
/// TensorBoard.
pub struct TensorBoardWriter {
    run_dir: PathBuf,
    events_path: PathBuf,
    out: BufWriter<File>,
    /// Scratch space for the event being encoded, reused between events.
    event: Vec<u8>,
    summary: Vec<u8>,
    value: Vec<u8>,
}

impl TensorBoardWriter {
    /// Creates `<log_dir>/<prefix>_<N>` where N is one more than the largest existing
    /// `<prefix>_<k>` directory (SB3's run naming: PPO_1, PPO_2, ...), and an events file named
    /// like PyTorch's SummaryWriter (`events.out.tfevents.<unix secs>.<hostname>.<pid>.<counter>`),
    /// starting with the `file_version = "brain.Event:2"` event.
    ///
    /// `log_dir` is created if missing. If another process takes the same run number at the same
    /// moment, the next free number is used.
    pub fn create_run(log_dir: &Path, prefix: &str) -> io::Result<Self> {
        fs::create_dir_all(log_dir)?;
        let mut n = latest_run_id(log_dir, prefix)? + 1;
        let run_dir = loop {
            let dir = log_dir.join(format!("{prefix}_{n}"));
            match fs::create_dir(&dir) {
                Ok(()) => break dir,
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => n += 1,
                Err(e) => return Err(e),
            }
        };
        let (secs, _) = now();
        let name = format!(
            "events.out.tfevents.{secs:010}.{}.{}.{}",
            hostname(),
            std::process::id(),
            FILE_COUNTER.fetch_add(1, Ordering::Relaxed)
        );
        let events_path = run_dir.join(name);
        let file = fs::OpenOptions::new().write(true).create_new(true).open(&events_path)?;
        let mut writer = Self {
            run_dir,
            events_path,
            out: BufWriter::new(file),
            event: Vec::new(),
            summary: Vec::new(),
            value: Vec::new(),
        };
        writer.write_file_version()?;
        // The header goes out at once, so that TensorBoard lists the run from the start.
        writer.flush()?;
        Ok(writer)
    }

    /// The run's directory, `<log_dir>/<prefix>_<N>`.
    pub fn run_dir(&self) -> &Path {
        &self.run_dir
    }

    /// The events file inside [`run_dir`](Self::run_dir).
    pub fn events_path(&self) -> &Path {
        &self.events_path
    }

    /// Records `value` under `tag` (e.g. `rollout/ep_rew_mean`) at `step`, stamped with the
    /// current wall time.
    pub fn add_scalar(&mut self, tag: &str, value: f32, step: i64) -> io::Result<()> {
        let (_, wall_time) = now();
        self.value.clear();
        put_string(&mut self.value, 1, tag);
        // Always written, 0.0 included: simple_value lives in a oneof, so it has presence and a
        // Value without it is not a scalar.
        put_key(&mut self.value, 2, WIRE_FIXED32);
        self.value.extend_from_slice(&value.to_le_bytes());

        self.summary.clear();
        put_bytes(&mut self.summary, 1, &self.value);

        self.event.clear();
        put_double(&mut self.event, 1, wall_time);
        put_int64(&mut self.event, 2, step);
        put_bytes(&mut self.event, 5, &self.summary);
        write_record(&mut self.out, &self.event)
    }

    /// Writes the buffered events to the file.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    fn write_file_version(&mut self) -> io::Result<()> {
        let (_, wall_time) = now();
        self.event.clear();
        put_double(&mut self.event, 1, wall_time);
        put_int64(&mut self.event, 2, 0);
        put_string(&mut self.event, 3, FILE_VERSION);
        write_record(&mut self.out, &self.event)
    }
}

impl Drop for TensorBoardWriter {
    fn drop(&mut self) {
        // Errors cannot be reported from drop; call `flush` first to see them.
        let _ = self.out.flush();
    }
}

/// The largest `k` among the directories `<prefix>_<k>` in `log_dir`, or 0.
fn latest_run_id(log_dir: &Path, prefix: &str) -> io::Result<u64> {
    let mut latest = 0;
    let lead = format!("{prefix}_");
    for entry in fs::read_dir(log_dir)? {
        let entry = entry?;
        if !entry.file_type()?.is_dir() {
            continue;
        }
        let name = entry.file_name();
        let Some(k) = name.to_str().and_then(|n| n.strip_prefix(&lead)) else {
            continue;
        };
        if !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()) {
            if let Ok(k) = k.parse::<u64>() {
                latest = latest.max(k);
            }
        }
    }
    Ok(latest)
}

/// Unix time as whole seconds and as fractional seconds.
fn now() -> (u64, f64) {
    let d = SystemTime::now().duration_since(UNIX_EPOCH).unwrap_or_default();
    (d.as_secs(), d.as_secs_f64())
}

/// The machine's host name, as `socket.gethostname()` would give it, without extra dependencies.
fn hostname() -> String {
    let from_file = |p: &str| fs::read_to_string(p).ok().map(|s| s.trim().to_string());
    from_file("/proc/sys/kernel/hostname")
        .or_else(|| from_file("/etc/hostname"))
        .or_else(|| std::env::var("HOSTNAME").ok())
        .or_else(|| std::env::var("COMPUTERNAME").ok())
        .map(|h| h.replace(['/', '\\'], "_"))
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "localhost".to_string())
}

// --- TFRecord framing ---------------------------------------------------------------------------

/// The crc TFRecord stores: crc32c rotated right by 15 bits plus a constant, so that a crc of
/// data that itself contains crcs does not degenerate.
fn masked_crc32c(data: &[u8]) -> u32 {
    let crc = crc32c::crc32c(data);
    crc.rotate_right(15).wrapping_add(0xa282_ead8)
}

fn write_record(out: &mut impl Write, data: &[u8]) -> io::Result<()> {
    let len = (data.len() as u64).to_le_bytes();
    out.write_all(&len)?;
    out.write_all(&masked_crc32c(&len).to_le_bytes())?;
    out.write_all(data)?;
    out.write_all(&masked_crc32c(data).to_le_bytes())
}

// --- protobuf encoding (the handful of wire types used) -----------------------------------------

const WIRE_VARINT: u8 = 0;
const WIRE_FIXED64: u8 = 1;
const WIRE_LEN: u8 = 2;
const WIRE_FIXED32: u8 = 5;

fn put_varint(buf: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        buf.push((v as u8) | 0x80);
        v >>= 7;
    }
    buf.push(v as u8);
}

fn put_key(buf: &mut Vec<u8>, field: u32, wire: u8) {
    put_varint(buf, (u64::from(field) << 3) | u64::from(wire));
}

fn put_double(buf: &mut Vec<u8>, field: u32, v: f64) {
    put_key(buf, field, WIRE_FIXED64);
    buf.extend_from_slice(&v.to_le_bytes());
}

/// `int64` is a plain varint of the two's complement: a negative value takes 10 bytes.
fn put_int64(buf: &mut Vec<u8>, field: u32, v: i64) {
    put_key(buf, field, WIRE_VARINT);
    put_varint(buf, v as u64);
}

fn put_bytes(buf: &mut Vec<u8>, field: u32, bytes: &[u8]) {
    put_key(buf, field, WIRE_LEN);
    put_varint(buf, bytes.len() as u64);
    buf.extend_from_slice(bytes);
}

fn put_string(buf: &mut Vec<u8>, field: u32, s: &str) {
    put_bytes(buf, field, s.as_bytes());
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One decoded protobuf field.
    #[derive(Debug, Clone, PartialEq)]
    enum Field {
        Varint(u64),
        Fixed64([u8; 8]),
        Len(Vec<u8>),
        Fixed32([u8; 4]),
    }

    fn take<'a>(buf: &mut &'a [u8], n: usize) -> &'a [u8] {
        assert!(buf.len() >= n, "truncated: want {n} bytes, have {}", buf.len());
        let (head, tail) = buf.split_at(n);
        *buf = tail;
        head
    }

    fn varint(buf: &mut &[u8]) -> u64 {
        let mut v = 0u64;
        for shift in (0..70).step_by(7) {
            let b = take(buf, 1)[0];
            v |= u64::from(b & 0x7f) << shift;
            if b & 0x80 == 0 {
                return v;
            }
        }
        panic!("varint longer than 10 bytes");
    }

    /// Decodes a message into (field number, value), in order.
    fn fields(mut buf: &[u8]) -> Vec<(u32, Field)> {
        let mut out = Vec::new();
        while !buf.is_empty() {
            let key = varint(&mut buf);
            let field = (key >> 3) as u32;
            let value = match (key & 7) as u8 {
                WIRE_VARINT => Field::Varint(varint(&mut buf)),
                WIRE_FIXED64 => Field::Fixed64(take(&mut buf, 8).try_into().unwrap()),
                WIRE_LEN => {
                    let n = varint(&mut buf) as usize;
                    Field::Len(take(&mut buf, n).to_vec())
                }
                WIRE_FIXED32 => Field::Fixed32(take(&mut buf, 4).try_into().unwrap()),
                w => panic!("unexpected wire type {w}"),
            };
            out.push((field, value));
        }
        out
    }

    /// Splits an events file into records, checking both crcs of each.
    fn records(mut bytes: &[u8]) -> Vec<Vec<u8>> {
        let mut out = Vec::new();
        while !bytes.is_empty() {
            let len_bytes = take(&mut bytes, 8);
            let len_crc = u32::from_le_bytes(take(&mut bytes, 4).try_into().unwrap());
            assert_eq!(len_crc, masked_crc32c(len_bytes), "length crc");
            let len = u64::from_le_bytes(len_bytes.try_into().unwrap()) as usize;
            let data = take(&mut bytes, len);
            let data_crc = u32::from_le_bytes(take(&mut bytes, 4).try_into().unwrap());
            assert_eq!(data_crc, masked_crc32c(data), "data crc");
            out.push(data.to_vec());
        }
        out
    }

    #[derive(Debug, Default, PartialEq)]
    struct Event {
        wall_time: f64,
        step: i64,
        file_version: Option<String>,
        /// (tag, simple_value) pairs of the summary.
        values: Vec<(String, f32)>,
    }

    fn event(data: &[u8]) -> Event {
        let mut e = Event::default();
        for (field, value) in fields(data) {
            match (field, value) {
                (1, Field::Fixed64(b)) => e.wall_time = f64::from_le_bytes(b),
                (2, Field::Varint(v)) => e.step = v as i64,
                (3, Field::Len(s)) => e.file_version = Some(String::from_utf8(s).unwrap()),
                (5, Field::Len(summary)) => {
                    for (f, v) in fields(&summary) {
                        let (1, Field::Len(value)) = (f, v) else {
                            panic!("unexpected Summary field {f}");
                        };
                        let (mut tag, mut simple) = (None, None);
                        for (f, v) in fields(&value) {
                            match (f, v) {
                                (1, Field::Len(t)) => tag = Some(String::from_utf8(t).unwrap()),
                                (2, Field::Fixed32(b)) => simple = Some(f32::from_le_bytes(b)),
                                (f, v) => panic!("unexpected Value field {f}: {v:?}"),
                            }
                        }
                        e.values.push((tag.expect("tag"), simple.expect("simple_value")));
                    }
                }
                (f, v) => panic!("unexpected Event field {f}: {v:?}"),
            }
        }
        e
    }

    fn read_events(path: &Path) -> Vec<Event> {
        records(&fs::read(path).unwrap()).iter().map(|r| event(r)).collect()
    }

    #[test]
    fn masked_crc_matches_reference_values() {
        // Unmasked crc32c check value, and masked values from TensorBoard's own (pure Python)
        // `masked_crc32c`.
        assert_eq!(crc32c::crc32c(b"123456789"), 0xe306_9283);
        assert_eq!(masked_crc32c(b"123456789"), 0xc78a_b0e5);
        assert_eq!(masked_crc32c(&0u64.to_le_bytes()), 0x0798_0329);
        assert_eq!(masked_crc32c(b""), 0xa282_ead8);
    }

    #[test]
    fn varints_encode_as_protobuf_does() {
        let enc = |v: i64| {
            let mut b = Vec::new();
            put_int64(&mut b, 2, v);
            b
        };
        assert_eq!(enc(0), [0x10, 0x00]);
        assert_eq!(enc(1), [0x10, 0x01]);
        assert_eq!(enc(300), [0x10, 0xac, 0x02]);
        let minus_one = enc(-1);
        assert_eq!(minus_one.len(), 11);
        assert_eq!(&minus_one[1..10], &[0xff; 9]);
        assert_eq!(minus_one[10], 0x01);
        assert_eq!(fields(&minus_one), vec![(2, Field::Varint(u64::MAX))]);
    }

    #[test]
    fn runs_are_numbered_like_sb3() {
        let tmp = tempfile::tempdir().unwrap();
        let log = tmp.path().join("logs");
        let a = TensorBoardWriter::create_run(&log, "PPO").unwrap();
        assert_eq!(a.run_dir(), log.join("PPO_1"));
        let b = TensorBoardWriter::create_run(&log, "PPO").unwrap();
        assert_eq!(b.run_dir(), log.join("PPO_2"));

        // Unrelated names are ignored, and so is a file that looks like a run.
        for d in ["PPO_abc", "PPO_", "PPO_3_1", "PPO_x9", "A2C_9", "PPOX_8", "PPO-7"] {
            fs::create_dir(log.join(d)).unwrap();
        }
        fs::write(log.join("PPO_40"), b"not a run").unwrap();
        let c = TensorBoardWriter::create_run(&log, "PPO").unwrap();
        assert_eq!(c.run_dir(), log.join("PPO_3"));

        // Gaps do not get filled: the next is one more than the largest.
        fs::create_dir(log.join("PPO_10")).unwrap();
        let d = TensorBoardWriter::create_run(&log, "PPO").unwrap();
        assert_eq!(d.run_dir(), log.join("PPO_11"));

        // Each prefix counts on its own (A2C_9 existed; DQN is new), and a prefix with an
        // underscore of its own works too.
        let e = TensorBoardWriter::create_run(&log, "A2C").unwrap();
        assert_eq!(e.run_dir(), log.join("A2C_10"));
        let f = TensorBoardWriter::create_run(&log, "PPO_lr").unwrap();
        assert_eq!(f.run_dir(), log.join("PPO_lr_1"));
        let g = TensorBoardWriter::create_run(&log, "DQN").unwrap();
        assert_eq!(g.run_dir(), log.join("DQN_1"));
    }

    #[test]
    fn events_file_is_named_like_pytorch_and_starts_with_the_version() {
        let tmp = tempfile::tempdir().unwrap();
        let w = TensorBoardWriter::create_run(tmp.path(), "PPO").unwrap();
        let name = w.events_path().file_name().unwrap().to_str().unwrap();
        let parts: Vec<&str> = name.split('.').collect();
        assert_eq!(&parts[..3], &["events", "out", "tfevents"], "{name}");
        assert_eq!(parts[3].len(), 10, "{name}");
        assert!(parts[3].parse::<u64>().unwrap() > 1_600_000_000, "{name}");
        assert_eq!(parts[parts.len() - 2], std::process::id().to_string(), "{name}");
        assert!(parts[parts.len() - 1].parse::<u64>().is_ok(), "{name}");
        assert_eq!(w.events_path().parent().unwrap(), w.run_dir());

        // The header is on disk before anything else is written.
        let events = read_events(w.events_path());
        assert_eq!(events.len(), 1);
        assert_eq!(events[0].file_version.as_deref(), Some(FILE_VERSION));
        assert_eq!(events[0].step, 0);
        assert!(events[0].values.is_empty());
    }

    #[test]
    fn scalars_read_back_with_valid_crcs() {
        let tmp = tempfile::tempdir().unwrap();
        let mut w = TensorBoardWriter::create_run(tmp.path(), "PPO").unwrap();
        let before = now().1;
        let written: Vec<(&str, f32, i64)> = vec![
            ("rollout/ep_rew_mean", 21.5, 2048),
            ("train/approx_kl", 0.0123, 2048),
            ("train/loss", -3.25, 4096),
            ("train/zero", 0.0, 4096),
            ("recompensa/média", f32::MAX, 1 << 40),
            ("neg_step", 1.0, -5),
            ("", f32::MIN_POSITIVE, 0),
        ];
        for &(tag, v, step) in &written {
            w.add_scalar(tag, v, step).unwrap();
        }
        w.add_scalar("nan", f32::NAN, 7).unwrap();
        w.flush().unwrap();
        let after = now().1;

        let events = read_events(w.events_path());
        assert_eq!(events.len(), 1 + written.len() + 1);
        assert_eq!(events[0].file_version.as_deref(), Some(FILE_VERSION));
        for (e, &(tag, v, step)) in events[1..].iter().zip(&written) {
            assert_eq!(e.file_version, None);
            assert_eq!(e.step, step);
            assert_eq!(e.values.len(), 1);
            assert_eq!(e.values[0].0, tag);
            assert_eq!(e.values[0].1.to_bits(), v.to_bits(), "{tag}");
            assert!(e.wall_time >= before - 1.0 && e.wall_time <= after + 1.0);
        }
        let last = events.last().unwrap();
        assert_eq!(last.values[0].0, "nan");
        assert!(last.values[0].1.is_nan());
    }

    #[test]
    fn writes_are_buffered_until_flush_or_drop() {
        let tmp = tempfile::tempdir().unwrap();
        let mut w = TensorBoardWriter::create_run(tmp.path(), "PPO").unwrap();
        let path = w.events_path().to_path_buf();
        w.add_scalar("a", 1.0, 1).unwrap();
        assert_eq!(read_events(&path).len(), 1, "buffered, not yet on disk");
        w.flush().unwrap();
        assert_eq!(read_events(&path).len(), 2);
        w.add_scalar("a", 2.0, 2).unwrap();
        drop(w);
        let events = read_events(&path);
        assert_eq!(events.len(), 3);
        assert_eq!(events[2].values, vec![("a".to_string(), 2.0)]);
    }
}
