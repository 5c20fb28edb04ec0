#!/bin/bash
# The choke-fed capacity sweeps of issue 17 into results/choke/speed, results/choke/css
# and results/choke/linear (configs/sweeps/choke_speed.yaml, choke_css.yaml: the preset,
# Hertz-Mindlin at E = 70 GPa; choke_linear.yaml: the paper's linear law at the same E,
# the preset's law checked; resumable), then results/choke/README.md, choke.png and
# linear_check.csv (results/choke_report.py). Refuses uncommitted package or config changes.
#   JOBS=2 bash results/run_choke.sh
# Per-case wall and CPU times are in each sweep's summary.csv (settings_*.csv: means).
set -e
. "$(dirname "$0")/committed.sh"
jobs=${JOBS:-2}
out=$here/results/choke
mkdir -p "$out"
commit=$(git -C "$here" rev-parse --short HEAD)
: > "$out/run.md.new"
failed=0
for s in ${SWEEPS:-speed css linear}; do
  status=0
  if [ -d "$out/$s/cases" ]; then
    # sweep --resume compares the sweep file, not the base config it names: a folder whose
    # cases are not what configs/sweeps/choke_$s.yaml resolves to now (another law in
    # configs/choke.yaml) is another sweep, and goes (results/reuse_cases.py, exit 3)
    "$py" "$here/results/reuse_cases.py" "choke_$s" --check --out "$out/$s" || status=$?
    case $status in
      0) ;;
      3) echo "results/choke/$s: made from another configuration; removing it"; rm -rf "$out/$s" ;;
      *) echo "results/choke/$s: the check failed (exit status $status); nothing removed" >&2
         exit "$status" ;;
    esac
  fi
  start=$(date +%s)
  status=0
  "$py" -m taichi_crusher.cli sweep "$here/configs/sweeps/choke_$s.yaml" --out "$out/$s" \
      --jobs "$jobs" --quiet --resume > "$out/$s.log" 2>&1 || status=$?
  [ "$status" != 0 ] && failed=$status
  end=$(date +%s)
  echo "- \`taichi-crusher sweep configs/sweeps/choke_$s.yaml --out results/choke/$s --jobs $jobs --resume\`: commit $commit, $((end - start)) s wall for this call (exit status $status), on $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)." >> "$out/run.md.new"
  rm -f "$out/$s.log"
done
# RUN_NOTE="how": for cases run before this call by other means (the same run_case of
# taichi_crusher.sweep, one thread each), recorded under the calls
[ -n "$RUN_NOTE" ] && { echo; echo "$RUN_NOTE"; } >> "$out/run.md.new"
mv "$out/run.md.new" "$out/run.md"
"$py" "$here/results/choke_report.py" "$out" > /dev/null
exit $failed
