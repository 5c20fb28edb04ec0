#!/bin/bash
# Every paper sweep of configs/sweeps/ (5 replicate seeds each) and the quick case
# at one commit, then results/paper_checks.md (issue 14, item 3). A sweep folder
# made from another sweep file (fewer seeds, another base), or whose cases are not
# what the sweep file resolves to now (its base config changed), is removed first (git
# history keeps it); one from the same file and configuration is resumed. Refuses to start with
# uncommitted changes to the package or the configs, so that every README names
# the commit that made it.   JOBS=2 bash results/run_all.sh
set -e
. "$(dirname "$0")/committed.sh"
export JOBS=${JOBS:-2}
for s in ${SWEEPS:-css speed split sigma0 size_exponent weibull_modulus}; do
  marker=$here/results/$s/sweep_resolved.yaml
  if [ -f "$marker" ] && ! "$py" - "$here/configs/sweeps/$s.yaml" "$marker" <<'PY'
import sys, yaml
from taichi_crusher import sweep
new = yaml.safe_load(yaml.safe_dump(sweep.Sweep(sys.argv[1]).resolved(), sort_keys=False))
sys.exit(0 if yaml.safe_load(open(sys.argv[2])) == new else 1)
PY
  then
    echo "results/$s: made from another sweep file; removing it"
    rm -rf "$here/results/$s"
  elif [ -d "$here/results/$s/cases" ] && ! "$py" "$here/results/reuse_cases.py" "$s" --check; then
    # the same sweep file over a changed base config: its cases are other cases
    echo "results/$s: removing it"
    rm -rf "$here/results/$s"
  fi
  mkdir -p "$here/results/$s"
  bash "$here/results/run_sweep.sh" "$s"
done
bash "$here/results/run_quick.sh"
"$py" "$here/results/compare.py" > /dev/null
echo "done: results/paper_checks.md"
