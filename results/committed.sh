# Sourced by the results scripts: sets here (the repository) and py (its Python), and
# refuses to go on with uncommitted changes to the package or the configs, so that
# every README names the commit that made it.
here=$(cd "$(dirname "$0")/.." && pwd)
py=${PYTHON:-$here/.venv/bin/python}
if [ -n "$(git -C "$here" status --porcelain -- taichi_crusher configs)" ]; then
  echo "error: commit taichi_crusher/ and configs/ first (the results name the commit)" >&2
  exit 2
fi
