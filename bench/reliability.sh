#!/usr/bin/env bash
# What the server holds, and how fast it still answers, under the hardening issue's loads: 20,000
# slow connections (half a request line, then nothing), rounds of 500 websocket viewers that stop
# reading, and a class of 30 students training CartPole at once. Prints a Markdown table per phase.
# Extra flags go to the benchmark (e.g. --phases slow --slow 5000, or a quick check:
# --slow 2000 --viewers 50 --rounds 2 --class 4). Run it on a quiet machine: it takes every core.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bin reforco --example reliability
exec target/release/examples/reliability "$@"
