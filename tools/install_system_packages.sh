#!/usr/bin/env bash
# Ensure the Debian packages cereal3d needs are present.
# Installs them with apt-get when run as root; otherwise prints the exact command and fails.
set -euo pipefail
python="${PYTHON:-python3}"
missing=()
# Debian's python3 makes venvs only with python3-venv (ensurepip) installed.
"$python" -c 'import ensurepip, venv' >/dev/null 2>&1 || missing+=(python3-venv)
command -v gemma >/dev/null 2>&1 || missing+=(gemma)
# A headless browser: the tests open the workflow's HTML report in it.
command -v chromium >/dev/null 2>&1 || missing+=(chromium)
command -v chromedriver >/dev/null 2>&1 || missing+=(chromium-driver)
# ldconfig lives in /sbin, which is not on every user's PATH.
ldconfig="$(command -v ldconfig || echo /sbin/ldconfig)"
"$ldconfig" -p 2>/dev/null | grep -q 'libusb-1.0.so.0' || missing+=(libusb-1.0-0)
if [ ${#missing[@]} -eq 0 ]; then
    exit 0
fi
if [ "$(id -u)" -eq 0 ]; then
    echo "cereal3d setup: installing Debian packages: ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
else
    echo "cereal3d setup: missing Debian packages: ${missing[*]}" >&2
    echo "run:  sudo apt-get install -y ${missing[*]}   then re-run make" >&2
    exit 1
fi
