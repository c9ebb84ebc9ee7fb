//! The distributed engine as the tests run it: Debian's `nats-server` with JetStream on a free local
//! port and a store directory of its own, and `reforco worker` processes on it. Where `nats-server`
//! is missing a test skips with a loud message, except under `REFORCO_REQUIRE_ENGINE=1` (as
//! `.ci/run` sets), where it fails.

use std::net::TcpListener;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

/// A `nats-server -js` of the test's own.
pub struct Nats {
    bin: PathBuf,
    child: Option<Child>,
    pub port: u16,
    pub url: String,
    store: tempfile::TempDir,
    /// Its configuration file and the environment it reads (passwords), if any.
    config: Option<(PathBuf, Vec<(String, String)>)>,
}

/// The passwords the engine's users have in the tests (`docs/engine/reforco-users.conf`).
pub const WEB_PASSWORD: &str = "senha-do-servidor-web";
pub const WORKER_PASSWORD: &str = "senha-dos-workers";

impl Nats {
    /// The engine with the school's users (`docs/engine/reforco-users.conf`, with
    /// [`WEB_PASSWORD`] and [`WORKER_PASSWORD`]) and `extra` lines of configuration.
    pub fn start_locked(extra: &str) -> Option<Nats> {
        let mut nats = Nats::start_with(None)?;
        // nats-server includes files by a path relative to the including one.
        let users = include_str!("../../../docs/engine/reforco-users.conf");
        std::fs::write(nats.store.path().join("reforco-users.conf"), users).unwrap();
        let conf = nats.store.path().join("nats.conf");
        std::fs::write(&conf, format!("{extra}\ninclude \"reforco-users.conf\"\n")).unwrap();
        let env = vec![
            ("REFORCO_WEB_PASSWORD".to_string(), WEB_PASSWORD.to_string()),
            ("REFORCO_WORKER_PASSWORD".to_string(), WORKER_PASSWORD.to_string()),
        ];
        nats.config = Some((conf, env));
        nats.launch();
        Some(nats)
    }

    /// The engine with `config` as its whole configuration file.
    pub fn start_with_config(config: &str) -> Option<Nats> {
        let mut nats = Nats::start_with(None)?;
        let conf = nats.store.path().join("nats.conf");
        std::fs::write(&conf, config).unwrap();
        nats.config = Some((conf, Vec::new()));
        nats.launch();
        Some(nats)
    }

    /// Starts the engine, or says loudly why not (and fails under `REFORCO_REQUIRE_ENGINE=1`).
    pub fn start() -> Option<Nats> {
        let mut nats = Nats::start_with(None)?;
        nats.launch();
        Some(nats)
    }

    fn start_with(config: Option<(PathBuf, Vec<(String, String)>)>) -> Option<Nats> {
        let required = std::env::var("REFORCO_REQUIRE_ENGINE").is_ok_and(|v| v == "1");
        let bin = [
            "/usr/sbin/nats-server",
            "/usr/bin/nats-server",
            "/usr/local/bin/nats-server",
        ]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.exists());
        let Some(bin) = bin else {
            let msg = "nats-server not found: install Debian's `nats-server` (apt-get install nats-server)";
            assert!(!required, "{msg} (REFORCO_REQUIRE_ENGINE=1)");
            eprintln!("\n******** SKIPPING ENGINE TEST: {msg} ********\n");
            return None;
        };
        let port = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        Some(Nats {
            bin,
            child: None,
            port,
            url: format!("nats://127.0.0.1:{port}"),
            store: tempfile::tempdir().unwrap(),
            config,
        })
    }

    fn launch(&mut self) {
        let mut command = Command::new(&self.bin);
        if let Some((conf, env)) = &self.config {
            command.arg("-c").arg(conf).envs(env.iter().map(|(k, v)| (k, v)));
        }
        let child = command
            .args(["-js", "-a", "127.0.0.1", "-p", &self.port.to_string(), "-sd"])
            .arg(self.store.path())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {}: {e}", self.bin.display()));
        self.child = Some(child);
        let deadline = Instant::now() + Duration::from_secs(10);
        while std::net::TcpStream::connect(("127.0.0.1", self.port)).is_err() {
            assert!(Instant::now() < deadline, "nats-server did not listen on {}", self.port);
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Kills the engine (SIGKILL) and starts it again on the same port and store.
    pub fn restart(&mut self) {
        self.kill();
        self.launch();
    }

    fn kill(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

impl Drop for Nats {
    fn drop(&mut self) {
        self.kill();
    }
}

/// A `reforco worker` process, killed when dropped. Its log is kept in its scratch dir's parent.
pub struct Worker {
    pub child: Child,
    pub id: String,
    dir: tempfile::TempDir,
}

impl Worker {
    pub fn start(engine: &str, id: &str) -> Worker {
        Worker::spawn(Command::new(super::reforco_bin()), engine, id)
    }

    /// As [`Worker::start`], signed in to a locked engine as `user` with `password`.
    pub fn start_as(engine: &str, id: &str, user: &str, password: &str) -> Worker {
        let mut command = Command::new(super::reforco_bin());
        command
            .env(reforco::engine::ENV_ENGINE_USER, user)
            .env(reforco::engine::ENV_ENGINE_PASSWORD, password);
        Worker::spawn(command, engine, id)
    }

    /// As [`Worker::start`], on one core only (`taskset -c cpu`), as a machine of its own would be.
    pub fn pinned(engine: &str, id: &str, cpu: usize) -> Worker {
        let mut taskset = Command::new("taskset");
        taskset.arg("-c").arg(cpu.to_string()).arg(super::reforco_bin());
        Worker::spawn(taskset, engine, id)
    }

    fn spawn(mut command: Command, engine: &str, id: &str) -> Worker {
        let dir = tempfile::tempdir().unwrap();
        let log = std::fs::File::create(dir.path().join("worker.log")).unwrap();
        let child = command
            .args(["worker", "--engine", engine, "--id", id, "--scratch-dir"])
            .arg(dir.path().join("scratch"))
            .env("RUST_LOG", "info")
            .stdout(Stdio::null())
            .stderr(log)
            .spawn()
            .unwrap();
        Worker {
            child,
            id: id.into(),
            dir,
        }
    }

    pub fn log(&self) -> String {
        std::fs::read_to_string(self.dir.path().join("worker.log")).unwrap_or_default()
    }

    pub fn pid(&self) -> i32 {
        self.child.id() as i32
    }

    /// SIGKILL: no goodbye, no last checkpoint.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    pub fn signal(&self, signal: i32) {
        // SAFETY: sends a signal to our own child process.
        assert_eq!(unsafe { libc::kill(self.pid(), signal) }, 0);
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("---- log of worker {} ----\n{}", self.id, self.log());
        }
        self.kill();
    }
}

/// Polls `GET /api/instructor/workers` (as the instructor) until `ready` holds of its `workers` (30 s at most).
pub async fn wait_workers(
    client: &reqwest::Client,
    url: &str,
    what: &str,
    ready: impl Fn(&[Value]) -> bool,
) -> Vec<Value> {
    let start = Instant::now();
    loop {
        let body = super::get_json(client, &format!("{url}/api/instructor/workers")).await;
        let workers = body["workers"].as_array().cloned().unwrap_or_default();
        if ready(&workers) {
            return workers;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "workers never {what}: {body}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// The worker that trains job `id` now, if any.
pub fn holder(workers: &[Value], id: i64) -> Option<String> {
    workers
        .iter()
        .find(|w| {
            w["jobs"]
                .as_array()
                .is_some_and(|j| j.iter().any(|j| j.as_i64() == Some(id)))
        })
        .map(|w| w["id"].as_str().unwrap().to_string())
}
