#!/usr/bin/env bash
# Installs sphdrop's build and runtime dependencies from Debian bookworm's archive.
# Idempotent: exits quietly when everything is present. Needs root (or sudo) only to install.
set -euo pipefail
packages=(
  build-essential cmake pkg-config git curl ca-certificates
  libeigen3-dev libosmesa6-dev libpng-dev nlohmann-json3-dev libcpp-httplib-dev
  catch2 libsqlite3-dev libfreetype-dev fonts-dejavu-core libzip-dev
  libpq-dev
  # tests: a real PostgreSQL server for the shared job store (initdb + pg_ctl in a temp dir)
  postgresql-15 postgresql-client-15
  # the hostile-client suite (tests/server/hostile): Debian's python3 with these, nginx, openssl
  python3 python3-requests python3-pytest python3-owslib python3-prometheus-client nginx openssl
  # the sanitizer and fuzzing stages (.ci/sanitizers.sh)
  clang-14 libfuzzer-14-dev libclang-rt-14-dev libomp-14-dev
  libexpat1-dev  # tests only: the SVG output is read back with an XML parser
  ffmpeg python3-venv python3-pandas python3-matplotlib
  chromium chromium-driver python3-selenium
)
# `install-deps.sh --studies` adds what examples/studies/study.py needs (not the product)
if [ "${1:-}" = "--studies" ]; then
  packages+=(python3-numpy python3-pandas python3-matplotlib)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# the tests start their own PostgreSQL servers: no system cluster (port 5432) is wanted
if [[ " ${missing[*]} " == *" postgresql-15 "* ]]; then
  $SUDO apt-get install -y -qq --no-install-recommends postgresql-common >/dev/null
  $SUDO sed -ri 's/^#?\s*(create_main_cluster)\s*=.*$/\1 = false/' /etc/postgresql-common/createcluster.conf
fi
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
