//! The black-box tests of the server, in one test binary: each module starts the app (in-process on a
//! random port, or as a `reforco serve` process) and drives it over HTTP, websockets or a real browser.
//! One binary rather than one per file, so that the shared harness (`common`) and the HTTP, websocket and
//! WebDriver clients are compiled and linked once. Run one file's tests with its module name, e.g.
//! `cargo test --release --test server api_jobs::`.

mod common;

mod api_authz;
mod api_contract;
mod api_course;
mod api_grading;
mod api_jobs;
mod api_openapi;
mod api_scripts;
mod api_security;
mod api_stream;
mod api_students;
mod api_uploads;
mod api_widgets;
mod browser;
mod browser_grading;
mod browser_lessons;
mod browser_scripts;
mod browser_widgets;
mod csrf;
mod disk;
mod engine;
mod flood;
mod hardening;
mod pages;
mod restart;
mod sandbox;
