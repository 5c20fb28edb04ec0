#!/bin/bash
# Run one paper sweep into results/<name>/ and write its README (command, commit,
# machine, wall time, settings) from what the run reports.
#   bash results/run_sweep.sh css        (configs/sweeps/css.yaml -> results/css/)
# RERUN_NOTE="why" bash results/run_sweep.sh css: resume a sweep whose failed case
# folders were removed, appending a record of that to its README.
# Cases that results/fidelity_memory has already run with this package (the same configuration,
# serial kernels) are copied in first (results/reuse_cases.py; REUSE=0: none). That
# needs JOBS = the number of cores (one thread per case); results/run_all.sh sets it.
set -e
name=$1
jobs=${JOBS:-1}
here=$(cd "$(dirname "$0")/.." && pwd)
py=${PYTHON:-$here/.venv/bin/python}
out=$here/results/$name
commit=$(git -C "$here" rev-parse --short HEAD)
dirty=$(git -C "$here" status --porcelain -- taichi_crusher configs | wc -l)
if [ "${REUSE:-1}" != 0 ]; then
  mkdir -p "$out"
  # REUSE_SOURCES="results/fidelity_memory results/other": where to look (default fidelity_memory)
  sources=()
  for s in $REUSE_SOURCES; do sources+=(--source "$here/$s"); done
  "$py" "$here/results/reuse_cases.py" "$name" --jobs "$jobs" --out "$out" "${sources[@]}"
fi
start=$(date +%s)
"$py" -m taichi_crusher.cli sweep "$here/configs/sweeps/$name.yaml" --out "$out" --jobs "$jobs" --quiet --resume > "$out.log" 2>&1 || status=$?
end=$(date +%s)
"$py" -m taichi_crusher.cli plot "$out" >> "$out.log" 2>&1 || true
if [ -f "$out/README.md" ] && [ -n "$RERUN_NOTE" ]; then
  # a resumed sweep (failed cases removed and rerun): say so below the first run's record
  {
    echo
    echo "## Resumed: $RERUN_NOTE"
    echo
    echo "Commit: $commit$( [ "$dirty" != 0 ] && echo ' (with uncommitted changes to the package or configs)'); wall time of the resumed part: $((end - start)) s (exit status ${status:-0})."
    echo
    echo '```'
    tail -n 40 "$out.log"
    echo '```'
  } >> "$out/README.md"
  rm -f "$out.log"
  exit ${status:-0}
fi
{
  echo "# Sweep \`$name\`"
  echo
  echo "Command: \`taichi-crusher sweep configs/sweeps/$name.yaml --out results/$name --jobs $jobs\`, then \`taichi-crusher plot results/$name\`."
  echo "Commit: $commit$( [ "$dirty" != 0 ] && echo ' (with uncommitted changes to the package or configs)')."
  echo "Machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), CPU backend (Taichi $("$py" -c 'import taichi; print(taichi.__version__)' 2>/dev/null | tail -1))."
  echo "Wall time of the sweep: $((end - start)) s (exit status ${status:-0})."
  echo
  echo "Settings: configs/sweeps/$name.yaml over its base config (read the base for the"
  echo "numerical settings: E, dt safety, relaxation); each case's full resolved config is"
  echo "cases/<case>/config_resolved.yaml. Tables: summary.csv, psd.csv, psd_wide.csv, events.csv."
  echo "Figures: psd.png (cumulative PSD per setting, band = range over seeds), p50_p80.png."
  if [ -f "$out/reused.csv" ]; then
    echo
    echo "$(($(wc -l < "$out/reused.csv") - 1)) of the cases were run before, with the same configuration and package (serial"
    echo "kernels), by $(echo ${REUSE_SOURCES:-results/fidelity_memory} | sed 's/ /, /g'), and were copied in rather than run again:"
    echo "reused.csv lists them and their source (a case from a folder of single cases has that"
    echo "case's run.md: how, machine, wall and CPU time). Their wall and CPU times are in their"
    echo "own summary.csv rows; the sweep's wall time above covers the other cases."
  fi
  echo
  echo '```'
  tail -n 40 "$out.log"
  echo '```'
} > "$out/README.md"
rm -f "$out.log"
exit ${status:-0}
