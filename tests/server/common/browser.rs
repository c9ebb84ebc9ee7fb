//! Headless Chromium driven over WebDriver (chromedriver from Debian's `chromium-driver`).
//!
//! Where the browser is missing, [`Browser::start`] returns `None` after a loud message, unless
//! `REFORCO_REQUIRE_BROWSER=1` (as `.ci/run` sets), where it fails the test.

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::{json, Value};

pub struct Browser {
    pub client: Client,
    driver: Child,
}

fn find(candidates: &[&str]) -> Option<PathBuf> {
    candidates.iter().map(PathBuf::from).find(|p| p.exists())
}

/// Where screenshots go: `target/browser-artifacts/`, kept after the run for people to look at.
pub fn artifacts_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join("browser-artifacts");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

impl Browser {
    /// Starts chromedriver and a headless Chromium session of `width`×`height` CSS pixels.
    pub async fn start(width: u32, height: u32) -> Option<Browser> {
        let required = std::env::var("REFORCO_REQUIRE_BROWSER").is_ok_and(|v| v == "1");
        let chromium = find(&[
            "/usr/bin/chromium",
            "/usr/bin/chromium-browser",
            "/usr/bin/google-chrome",
        ]);
        let driver = find(&["/usr/bin/chromedriver", "/usr/lib/chromium/chromedriver"]);
        let (Some(chromium), Some(driver)) = (chromium, driver) else {
            let msg = "Chromium or chromedriver not found: install Debian's `chromium` and `chromium-driver`";
            assert!(!required, "{msg} (REFORCO_REQUIRE_BROWSER=1)");
            eprintln!("\n******** SKIPPING BROWSER TEST: {msg} ********\n");
            return None;
        };
        let port = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let driver = Command::new(driver)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let caps = json!({
            "goog:chromeOptions": {
                "binary": chromium,
                "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                         "--disable-background-networking", "--no-first-run", "--disable-extensions",
                         format!("--window-size={width},{height}")],
            }
        });
        let caps = match caps {
            Value::Object(m) => m,
            _ => unreachable!(),
        };
        let deadline = Instant::now() + Duration::from_secs(20);
        let client = loop {
            let attempt = ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new())
                .capabilities(caps.clone())
                .connect(&format!("http://127.0.0.1:{port}"))
                .await;
            match attempt {
                Ok(c) => break c,
                Err(e) if Instant::now() < deadline => {
                    let _ = e;
                    tokio::time::sleep(Duration::from_millis(100)).await;
                }
                Err(e) => panic!("chromedriver did not start a session: {e}"),
            }
        };
        // The window size flag sets the outer window; make the viewport the asked size.
        client.set_window_size(width, height).await.ok();
        Some(Browser { client, driver })
    }

    /// Signs the browser in as `student`, as a student on another device does: with their resume code.
    pub async fn sign_in(&self, url: &str, student: &super::Joined) {
        self.client.goto(&format!("{url}/entrar")).await.unwrap();
        let status = self
            .eval(&format!(
                "fetch('/api/students/resume', {{method: 'POST', headers: {{'Content-Type': 'application/json'}}, \
                 body: JSON.stringify({{resume_code: '{}'}})}}).then((r) => r.status)",
                student.resume_code
            ))
            .await;
        assert_eq!(status, 200, "signing the browser in");
    }

    /// Opens `/instrutor` and signs in there with the instructor's token, through its form.
    pub async fn sign_in_instructor(&self, url: &str) {
        self.client.goto(&format!("{url}/instrutor")).await.unwrap();
        self.wait_for("!!document.querySelector('#instructor-token')", "the sign-in form")
            .await;
        self.eval(&format!(
            "(() => {{ document.querySelector('#instructor-token').value = '{}'; return true; }})()",
            super::INSTRUCTOR_TOKEN
        ))
        .await;
        self.click(".instructor-sign-in button[type=submit]").await;
    }

    /// Saves a screenshot of the whole page (the window grown to the page's height, at most
    /// 8000 px) as `target/browser-artifacts/<name>.png`.
    pub async fn screenshot(&self, name: &str) -> PathBuf {
        let (width, height) = self.client.get_window_size().await.unwrap();
        let page = self
            .eval("document.documentElement.scrollHeight")
            .await
            .as_u64()
            .unwrap_or(0) as u32;
        let chrome = self
            .eval("window.outerHeight - window.innerHeight")
            .await
            .as_u64()
            .unwrap_or(0) as u32;
        self.client
            .set_window_size(width as u32, (page + chrome).clamp(height as u32, 8000))
            .await
            .ok();
        tokio::time::sleep(Duration::from_millis(300)).await;
        let png = self.client.screenshot().await.unwrap();
        self.client.set_window_size(width as u32, height as u32).await.ok();
        let path = artifacts_dir().join(format!("{name}.png"));
        std::fs::write(&path, png).unwrap();
        path
    }

    /// Saves a screenshot of the element `css` alone as `target/browser-artifacts/<name>.png`.
    pub async fn screenshot_of(&self, css: &str, name: &str) -> PathBuf {
        let element = self.client.find(Locator::Css(css)).await.unwrap();
        self.eval(&format!(
            "(document.querySelector({}).scrollIntoView({{block: 'start'}}), true)",
            serde_json::to_string(css).unwrap()
        ))
        .await;
        tokio::time::sleep(Duration::from_millis(300)).await;
        let path = artifacts_dir().join(format!("{name}.png"));
        std::fs::write(&path, element.screenshot().await.unwrap()).unwrap();
        path
    }

    /// Saves the whole page one window at a time, top to bottom, as `<name>-01.png`, `<name>-02.png`…
    /// (a long lesson does not fit one image a person can read).
    pub async fn screenshot_scrolled(&self, name: &str) -> Vec<PathBuf> {
        let height = self.eval("window.innerHeight").await.as_u64().unwrap_or(900).max(1);
        let page = self
            .eval("document.documentElement.scrollHeight")
            .await
            .as_u64()
            .unwrap_or(0);
        let mut paths = Vec::new();
        let mut y = 0;
        while y < page.max(1) {
            self.eval(&format!("(window.scrollTo(0, {y}), true)")).await;
            tokio::time::sleep(Duration::from_millis(150)).await;
            let path = artifacts_dir().join(format!("{name}-{:02}.png", paths.len() + 1));
            std::fs::write(&path, self.client.screenshot().await.unwrap()).unwrap();
            paths.push(path);
            y += height;
        }
        self.eval("(window.scrollTo(0, 0), true)").await;
        paths
    }

    /// Evaluates a JS expression and returns its value.
    pub async fn eval(&self, expr: &str) -> Value {
        self.client.execute(&format!("return ({expr});"), vec![]).await.unwrap()
    }

    /// Waits (20 s at most) until the JS expression is truthy.
    pub async fn wait_for(&self, expr: &str, what: &str) {
        self.wait_within(expr, what, 20).await
    }

    /// Waits (`secs` at most) until the JS expression is truthy.
    pub async fn wait_within(&self, expr: &str, what: &str, secs: u64) {
        let deadline = Instant::now() + Duration::from_secs(secs);
        loop {
            let v = self.eval(expr).await;
            if v.as_bool() == Some(true) || v.as_f64().is_some_and(|x| x != 0.0) {
                return;
            }
            assert!(Instant::now() < deadline, "timed out waiting for {what} ({expr} = {v})");
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }

    /// Script errors the page recorded (`window.onerror`, unhandled rejections) since it loaded.
    pub async fn script_errors(&self) -> Vec<String> {
        let v = self.eval("window.__reforcoErrors || []").await;
        v.as_array()
            .unwrap()
            .iter()
            .map(|e| e.as_str().unwrap_or_default().to_string())
            .collect()
    }

    pub async fn click(&self, css: &str) {
        self.client
            .find(Locator::Css(css))
            .await
            .unwrap()
            .click()
            .await
            .unwrap();
    }

    pub async fn close(self) {
        let _ = self.client.clone().close().await;
    }
}

/// A failed test must not leave chromedriver (and its Chromium) running.
impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}
