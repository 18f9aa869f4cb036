#!/usr/bin/env bash
# The outputs a refactor must keep byte for byte: every quick scene, the PIV scene, a trajectory
# in each format and its analysis (and its PIV field), `experiment` on that field, `inspect`,
# a quick sweep's merged table, `validate --quick` and `reproduce --scale quick`. Writes each
# output file's SHA-256 (run times left out, .ci/digest.py) to OUT/digest.txt.
#
#   .ci/digest.sh BIN OUT        e.g. .ci/digest.sh target/release/swirl /tmp/before
#   diff /tmp/before/digest.txt /tmp/after/digest.txt
set -euo pipefail
BIN=$(realpath "$1"); OUT=$2
ROOT=$(cd "$(dirname "$0")/.." && pwd)
rm -rf "$OUT"; mkdir -p "$OUT"; cd "$OUT"
export RAYON_NUM_THREADS=${RAYON_NUM_THREADS:-2}
# Runs a command; its output without the run times it prints, and its exit code.
quiet() {
  local rc=0
  "$@" > raw.txt 2>&1 || rc=$?
  grep -vE '[0-9.]+ ?(s|ms|µs|min|h) (of stepping|elapsed)|done in|in [0-9.]+ ?s\b|[0-9]+ s\)|: [0-9.]+ (s|ms)$|ETA|it/s' raw.txt |
    sed -E 's/^([a-z0-9_]+ +[^ ]+ +[^ ]+ +[^ ]+ +(ok|FAIL|fail|skip)) +[0-9.]+/\1/' || true
  echo "exit: $rc"; rm -f raw.txt
}
for s in soft-disks-quick spv-quick spv-open-quick piv-fit-synthetic matched-soft-disks matched-dividing matched-spv; do
  f=$ROOT/scenes/$s.toml; [ -f "$f" ] || f=$ROOT/crates/scene/scenes/$s.toml
  quiet "$BIN" run "$f" --out "scenes/$s" > "scenes.$s.out"
done
# A trajectory in each format, its analysis and the PIV field seen in it.
for f in xyz gsd vtp; do
  sed -e "s/^name = .*/name = \"traj-$f\"/" -e 's/^duration = .*/duration = 400.0/' \
    -e 's/max_lag = 1000.0/max_lag = 100.0/' "$ROOT/scenes/soft-disks-quick.toml" > "traj-$f.toml"
  printf 'trajectory = { every = 5, format = "%s" }\n' "$f" > obs.txt
  sed -i '/^\[observables\]/r obs.txt' "traj-$f.toml"
  quiet "$BIN" run "traj-$f.toml" --out "traj/$f" > "traj.$f.out"
done
quiet "$BIN" analyse traj/gsd/trajectory.gsd --out analyse/gsd > analyse.gsd.out
quiet "$BIN" analyse traj/xyz/trajectory.xyz --out analyse/xyz --piv-spacing 2 > analyse.xyz.out
quiet "$BIN" inspect traj/xyz/trajectory.xyz --model soft > inspect.out
quiet "$BIN" experiment analyse/xyz/piv.csv --frame-interval 10 --blocks 4 --out experiment > experiment.out
# A quick sweep (a few runs of it), planned, run here and merged.
mkdir -p sweep; cd sweep
quiet "$BIN" sweep plan "$ROOT/sweeps/fig2-soft-quick.toml" > plan.out
quiet "$BIN" sweep run "$ROOT/sweeps/fig2-soft-quick.toml" --local > run.out
quiet "$BIN" sweep merge "$ROOT/sweeps/fig2-soft-quick.toml" > merge.out
cd ..
quiet "$BIN" validate --quick > validate.out
quiet "$BIN" reproduce --scale quick --out reproduce > reproduce.out
python3 "$ROOT/.ci/digest.py" . > digest.txt
echo "$(wc -l < digest.txt) files in $OUT/digest.txt; exit codes:"
grep -H "^exit:" ./*.out sweep/*.out | sed 's/^/  /'
