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
  # exit status 3: made otherwise (anything else but 0, a failure, stops the script
  # before it removes a folder)
  marker=$here/results/$s/sweep_resolved.yaml
  status=0
  if [ -f "$marker" ]; then
    "$py" - "$here/configs/sweeps/$s.yaml" "$marker" <<'PY' || status=$?
import sys, yaml
from taichi_crusher import sweep
new = yaml.safe_load(yaml.safe_dump(sweep.Sweep(sys.argv[1]).resolved(), sort_keys=False))
sys.exit(0 if yaml.safe_load(open(sys.argv[2])) == new else 3)
PY
    [ "$status" = 3 ] && echo "results/$s: made from another sweep file; removing it"
  fi
  if [ "$status" = 0 ] && [ -d "$here/results/$s/cases" ]; then
    # the same sweep file over a changed base config: its cases are other cases
    "$py" "$here/results/reuse_cases.py" "$s" --check || status=$?
    [ "$status" = 3 ] && echo "results/$s: removing it"
  fi
  case $status in
    0) ;;
    3) rm -rf "$here/results/$s" ;;
    *) echo "results/$s: the check failed (exit status $status); nothing removed" >&2; exit "$status" ;;
  esac
  mkdir -p "$here/results/$s"
  bash "$here/results/run_sweep.sh" "$s"
done
bash "$here/results/run_quick.sh"
"$py" "$here/results/compare.py" > /dev/null
echo "done: results/paper_checks.md"
