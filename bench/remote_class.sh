#!/usr/bin/env bash
# A class of 30 students each training CartPole-v1 `tuned` at once, twice: on the web node's own
# pool of 2 workers, then on two `reforco worker` processes (each pinned to one core with taskset)
# through a nats-server of its own. Prints both class tables: jobs per minute, the web node's CPU
# while training runs, and the delay of the workers' messages to the web node. Needs Debian's
# nats-server (apt-get install nats-server). Extra flags go to both runs (e.g. --class 10).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bin reforco --example reliability
target/release/examples/reliability --phases class "$@"
target/release/examples/reliability --phases class --engine 2 "$@"
