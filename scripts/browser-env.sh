#!/usr/bin/env bash
# Debian's Chromium for the report's browser check (tests/report.rs), installed once if missing.
# Needs root (as CI and this machine run) and the Debian mirrors.
set -euo pipefail
if [ -x /usr/bin/chromium ]; then
    exit 0
fi
export DEBIAN_FRONTEND=noninteractive
apt-get install -y --no-install-recommends chromium >/dev/null 2>&1 \
    || { apt-get update >/dev/null && apt-get install -y --no-install-recommends chromium >/dev/null; }
/usr/bin/chromium --version >&2
