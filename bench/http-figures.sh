#!/usr/bin/env bash
# The figures of the HTTP hardening (issue 9) for one sphdrop binary: /health latency while 200
# slow and 200 idle reconnecting sockets are open, resident memory around a 10^6-line header
# flood, keep-alive latency of a requests.Session. Run it on a quiet machine, for this build and
# for an older one to compare:  bench/http-figures.sh build/app/sphdrop
set -uo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${1:-build/app/sphdrop}")
SPHDROP_BIN=$bin PYTHONDONTWRITEBYTECODE=1 /usr/bin/python3 -m pytest -q -s -p no:cacheprovider \
  tests/server/hostile/test_connections.py -k "slow_sockets or idle or million or keep_alive" 2>&1 |
  grep -E "^(slow sockets|idle sockets|header flood|keep-alive)|passed|failed"
