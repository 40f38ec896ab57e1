#!/usr/bin/env bash
# Make sure Debian's Chromium is installed at /usr/bin/chromium (the site test drives it
# through playwright's executable_path; playwright's own browser download is not used).
set -euo pipefail
CHROMIUM=/usr/bin/chromium
if [ ! -x "$CHROMIUM" ]; then
    echo "ensure_chromium.sh: installing Debian's chromium"
    SUDO=
    [ "$(id -u)" -eq 0 ] || SUDO=sudo
    export DEBIAN_FRONTEND=noninteractive
    $SUDO apt-get update -q
    $SUDO apt-get install -y -q chromium
fi
# Debian's wrapper script may print shell noise on stderr; the version line is on stdout
"$CHROMIUM" --version 2> /dev/null
