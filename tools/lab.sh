#!/usr/bin/env bash
# JupyterLab on the chapters with the repository's settings: `make lab` runs this, and so does
# tests/lab/test_lab.py, so that the test checks what a reader gets.
# It first brings the working copy up to date (tools/lab_notebooks.py sync: notebooks/, ignored
# by git, one .ipynb per page of the book; edited notebooks are kept) and serves that copy, so
# that nothing a student does in JupyterLab changes the book's sources.
#   lab/jupyter_server_config.py  server options (serves the repository, starts in book/, no
#                                  browser, runs as root too, chapters open unmodified)
#   lab/settings/overrides.json    JupyterLab settings (a chapter opens as a notebook on
#                                  double-click, no news)
# Extra arguments go to `jupyter lab` (e.g. --port=9999). WORLDMODEL_JUPYTER names another
# jupyter executable than .venv/bin/jupyter, WORLDMODEL_NOTEBOOKS another working copy than
# notebooks/ (the Lab test uses its own).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
JUPYTER="${WORLDMODEL_JUPYTER:-$ROOT/.venv/bin/jupyter}"
if [ ! -x "$JUPYTER" ]; then
    echo "lab.sh: $JUPYTER is missing: run \`make install\` first" >&2
    exit 1
fi
export WORLDMODEL_NOTEBOOKS="${WORLDMODEL_NOTEBOOKS:-$ROOT/notebooks}"
"$(dirname "$JUPYTER")/python" "$ROOT/tools/lab_notebooks.py" sync --out "$WORLDMODEL_NOTEBOOKS"
export JUPYTER_CONFIG_PATH="$ROOT/lab${JUPYTER_CONFIG_PATH:+:$JUPYTER_CONFIG_PATH}"
# the chapters' kernel "python3" is the one `make install` registered in the environment
export JUPYTER_PATH="${JUPYTER_PATH:-$(cd "$(dirname "$JUPYTER")/.." && pwd)/share/jupyter}"
exec "$JUPYTER" lab "$@"
