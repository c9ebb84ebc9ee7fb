#!/usr/bin/env bash
# What watching and browsing cost a training job (issue 3's server targets): p99 latency of a
# lesson page while a job trains, and the fps of a job watched by 200 websocket viewers against
# the same job unwatched. Extra flags go to the benchmark (e.g. --viewers 50 --reps 5).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bin reforco --example server_load
exec target/release/examples/server_load "$@"
