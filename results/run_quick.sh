#!/bin/bash
# Run the README's main job into results/quick/ and write its README (command,
# commit, machine, wall time and the summary row, all read from the run).
set -e
here=$(cd "$(dirname "$0")/.." && pwd)
py=${PYTHON:-$here/.venv/bin/python}
out=$here/results/quick
rm -rf "$out"
commit=$(git -C "$here" rev-parse --short HEAD)
start=$(date +%s)
"$py" -m taichi_crusher.cli run "$here/configs/quick.yaml" --out "$out" --quiet > /dev/null
end=$(date +%s)
{
  echo "# quick: the README's main job"
  echo
  echo "Command: \`taichi-crusher run configs/quick.yaml --out results/quick\`."
  echo "Commit: $commit. Machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), CPU backend."
  echo "Wall time: $((end - start)) s (including Taichi's kernel compilation)."
  echo
  echo "Settings: configs/quick.yaml (the paper's chamber and feed, breakage on; $("$py" -c "from taichi_crusher import config as c; n = c.load_run_config('$here/configs/quick.yaml'); print(f'contact law {n.contact.model}, E = {n.material.youngs_modulus_gpa:g} GPa, dt safety {n.numerics.dt_safety:g}, relaxation {n.breakage.relaxation}')" | grep -v '^\[Taichi\]'))."
  echo
  echo "| summary.csv | value |"
  echo "|---|---|"
  "$py" -c "import pandas as pd; r = pd.read_csv('$out/summary.csv').iloc[0]; print('\n'.join(f'| {k} | {v} |' for k, v in r.items()))"
} > "$out/README.md"
