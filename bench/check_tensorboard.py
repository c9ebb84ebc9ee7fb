#!/usr/bin/env python3
"""Reads a TensorBoard log dir with TensorBoard's own EventAccumulator and prints, for every run,
each scalar tag with its number of (step, value) points, the last step and the last value.

It checks that Reforço's event files (src/rl/tensorboard.rs) are what TensorBoard expects:

    . bench/venv.sh   # or any venv with tensorboard installed
    $PY bench/check_tensorboard.py runs/

Exits with status 1 if no run with scalars is found.
"""

from __future__ import annotations

import argparse
import os
import sys

from tensorboard.backend.event_processing import event_accumulator as ea


def run_dirs(log_dir: str) -> list[str]:
    """Every directory under `log_dir` (itself included) holding an events file."""
    out = []
    for root, _dirs, files in os.walk(log_dir):
        if any(f.startswith("events.out.tfevents.") for f in files):
            out.append(root)
    return sorted(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("log_dir")
    args = parser.parse_args()

    found = 0
    for run in run_dirs(args.log_dir):
        # size 0 = keep every point, so the counts are exact.
        acc = ea.EventAccumulator(run, size_guidance={ea.SCALARS: 0})
        acc.Reload()
        tags = acc.Tags()[ea.SCALARS]
        name = os.path.relpath(run, args.log_dir)
        print(f"{name}: file_version={acc.file_version!r}, {len(tags)} scalar tags")
        for tag in sorted(tags):
            points = acc.Scalars(tag)
            last = points[-1]
            print(f"  {tag}: {len(points)} points, last step {last.step}, last value {last.value!r}")
        found += bool(tags)
    if not found:
        print(f"no run with scalars under {args.log_dir}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
