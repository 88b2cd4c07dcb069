#!/usr/bin/env bash
# Debian's Chromium for the report's browser check (tests/report.rs), installed once if missing.
# Needs root (CI and the development machines run as root) and the Debian mirrors.
set -euo pipefail
if [ -x /usr/bin/chromium ]; then
    exit 0
fi
export DEBIAN_FRONTEND=noninteractive
as_root=()
if [ "$(id -u)" != 0 ]; then
    as_root=(sudo -E)
fi
"${as_root[@]}" apt-get install -y --no-install-recommends chromium >/dev/null 2>&1 \
    || { "${as_root[@]}" apt-get update >/dev/null && "${as_root[@]}" apt-get install -y --no-install-recommends chromium >/dev/null; }
/usr/bin/chromium --version >&2
