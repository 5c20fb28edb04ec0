#!/bin/bash
# The choke-fed capacity sweeps of issue 17 into results/choke/speed and results/choke/css
# (configs/sweeps/choke_speed.yaml, choke_css.yaml; resumable), then results/choke/README.md
# and choke.png (results/choke_report.py). Refuses uncommitted package or config changes.
#   JOBS=2 bash results/run_choke.sh
set -e
. "$(dirname "$0")/committed.sh"
jobs=${JOBS:-2}
out=$here/results/choke
mkdir -p "$out"
commit=$(git -C "$here" rev-parse --short HEAD)
: > "$out/run.md.new"
for s in ${SWEEPS:-speed css}; do
  start=$(date +%s)
  "$py" -m taichi_crusher.cli sweep "$here/configs/sweeps/choke_$s.yaml" --out "$out/$s" \
      --jobs "$jobs" --quiet --resume > "$out/$s.log" 2>&1 || status=$?
  end=$(date +%s)
  echo "- \`taichi-crusher sweep configs/sweeps/choke_$s.yaml --out results/choke/$s --jobs $jobs --resume\`: commit $commit, $((end - start)) s wall for this call (exit status ${status:-0}), on $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)." >> "$out/run.md.new"
  rm -f "$out/$s.log"
done
mv "$out/run.md.new" "$out/run.md"
"$py" "$here/results/choke_report.py" "$out" > /dev/null
