#!/usr/bin/env bash
# Vendor the JavaScript that renders the book's ipywidgets offline.
#
#   tools/vendor_web.sh [DEST]      (DEST defaults to _build/vendor)
#
# Fetches pinned npm packages with `npm pack` (tarballs only, no dependency tree, nothing
# saved to a package.json) and lays out:
#   DEST/vendor/require.min.js         requirejs' require.js (the AMD loader embed-amd.js needs)
#   DEST/vendor/html-manager/dist/...  the whole dist/ of @jupyter-widgets/html-manager:
#                                      embed-amd.js bundles @jupyter-widgets/base, controls and
#                                      output, and loads its fonts relative to its own URL
#   DEST/vendor/widgets-shim.js        book/_web/widgets-shim.js (see the comment in that file)
#   DEST/vendor/.stamp                 the versions; with the same stamp DEST is left as it is
# DEST is an html_extra_path of _config.yml: Sphinx copies the *contents* of DEST to the site
# root, so the files are served as /vendor/..., where nb_ipywidgets_js points
# ("../vendor/..." after Sphinx's "_static/" prefix).
# Nothing here is committed. Fails loudly if npm fails.
set -euo pipefail

REQUIREJS_VERSION=2.3.8
# 1.0.x is the html-manager of ipywidgets 8.1.x; 1.0.15 ships with ipywidgets 8.1.9
# (@jupyter-widgets/base 6.0.12, controls 5.0.13, jupyterlab-manager 5.0.16)
HTML_MANAGER_VERSION=1.0.15

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
DEST=${1:-_build/vendor}
OUT=$DEST/vendor
SHIM_SRC=$ROOT/book/_web/widgets-shim.js
STAMP_TEXT="requirejs@${REQUIREJS_VERSION} @jupyter-widgets/html-manager@${HTML_MANAGER_VERSION}"

die() { echo "vendor_web.sh: $*" >&2; exit 1; }
[ -f "$SHIM_SRC" ] || die "missing $SHIM_SRC"

complete() {
    [ -f "$OUT/.stamp" ] && [ "$(cat "$OUT/.stamp")" = "$STAMP_TEXT" ] &&
        [ -s "$OUT/require.min.js" ] && [ -s "$OUT/html-manager/dist/embed-amd.js" ]
}

if complete; then
    # the shim is a source file of this repo: keep the copy current (cheap)
    cmp -s "$SHIM_SRC" "$OUT/widgets-shim.js" || cp "$SHIM_SRC" "$OUT/widgets-shim.js"
    echo "vendor_web.sh: $DEST is complete ($STAMP_TEXT)"
    exit 0
fi

command -v npm > /dev/null || die "npm is not installed (Node.js >= 18 with npm is needed)"

TMP=$(mktemp -d "${TMPDIR:-/tmp}/vendor_web.XXXXXX")
trap 'rm -rf "$TMP"' EXIT

echo "vendor_web.sh: fetching $STAMP_TEXT from npm"
# npm pack verifies each tarball against the registry's integrity hash
(cd "$TMP" && npm pack --silent --pack-destination "$TMP" \
    "requirejs@${REQUIREJS_VERSION}" \
    "@jupyter-widgets/html-manager@${HTML_MANAGER_VERSION}" > "$TMP/packed.txt") ||
    die "npm pack failed (is the npm registry reachable?)"

mkdir -p "$TMP/requirejs" "$TMP/html-manager"
tar -xzf "$TMP/requirejs-${REQUIREJS_VERSION}.tgz" -C "$TMP/requirejs" ||
    die "cannot unpack requirejs-${REQUIREJS_VERSION}.tgz"
tar -xzf "$TMP/jupyter-widgets-html-manager-${HTML_MANAGER_VERSION}.tgz" -C "$TMP/html-manager" ||
    die "cannot unpack jupyter-widgets-html-manager-${HTML_MANAGER_VERSION}.tgz"

RJS=$TMP/requirejs/package/require.js
HM=$TMP/html-manager/package/dist
[ -s "$RJS" ] || die "requirejs@${REQUIREJS_VERSION} has no require.js"
[ -s "$HM/embed-amd.js" ] || die "html-manager@${HTML_MANAGER_VERSION} has no dist/embed-amd.js"

# assemble beside DEST, then swap it in: a failed run never leaves DEST half-filled (and
# DEST holds nothing else: all of it is copied into the site)
mkdir -p "$(dirname "$DEST")"
STAGE=$(mktemp -d "$(dirname "$DEST")/.vendor_web.XXXXXX")
trap 'rm -rf "$TMP" "$STAGE"' EXIT
mkdir -p "$STAGE/html-manager"
cp "$RJS" "$STAGE/require.min.js"
cp -R "$HM" "$STAGE/html-manager/dist"
cp "$SHIM_SRC" "$STAGE/widgets-shim.js"
printf '%s' "$STAMP_TEXT" > "$STAGE/.stamp"
chmod -R u+rwX,go+rX "$STAGE"
rm -rf "$DEST"
mkdir -p "$DEST"
mv "$STAGE" "$OUT"
echo "vendor_web.sh: vendored into $OUT ($(du -sh "$OUT" | cut -f1))"
