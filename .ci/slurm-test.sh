#!/usr/bin/env bash
# The sweep through a real Slurm: sets up and starts the single-node cluster (.ci/slurm.sh),
# then runs tests/sweep_slurm.rs (ignored by a plain `cargo test`) with --ignored; fails if Slurm
# cannot be set up.
set -euo pipefail
cd "$(dirname "$0")/.."
.ci/slurm.sh
cargo test --test sweep_slurm -- --ignored --nocapture
