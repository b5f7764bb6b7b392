#!/usr/bin/env bash
# A throwaway PostgreSQL 15 server for the tests: initdb in DIR/data, its unix socket in DIR,
# no TCP listener, fsync off. As root (CI) the server runs as an unprivileged user ($PG_USER,
# default nobody), since PostgreSQL refuses to run as root. PG_DURABLE=1 keeps fsync and
# synchronous commits on (benchmarks of a production-like server).
#   pg_cluster.sh start DIR    fresh cluster; writes the libpq connection string to DIR/conninfo
#   pg_cluster.sh halt DIR     stops the server, keeps the data (connection-loss tests)
#   pg_cluster.sh resume DIR   starts it again
#   pg_cluster.sh stop DIR     stops it and removes DIR
set -euo pipefail
cmd=${1:?usage: pg_cluster.sh start|halt|resume|stop DIR}
dir=${2:?usage: pg_cluster.sh start|halt|resume|stop DIR}
bin=${PG_BIN:-/usr/lib/postgresql/15/bin}
pg_user=${PG_USER:-nobody}

as_owner() {
  if [ "$(id -u)" = 0 ]; then (cd "$dir" && runuser -u "$pg_user" -- "$@"); else (cd "$dir" && "$@"); fi
}
server_up() {
  local durability="-c fsync=off -c synchronous_commit=off -c full_page_writes=off"
  [ "${PG_DURABLE:-0}" = 1 ] && durability="-c fsync=on -c synchronous_commit=on"
  as_owner "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 60 \
    -o "-k $dir -c listen_addresses='' $durability -c max_connections=300 -c shared_buffers=32MB" \
    start >/dev/null
}
server_down() {
  if [ -f "$dir/data/postmaster.pid" ]; then
    as_owner "$bin/pg_ctl" -D "$dir/data" -m fast -w -t 60 stop >/dev/null
  fi
}

case $cmd in
  start)
    [ -x "$bin/initdb" ] || { echo "pg_cluster: no PostgreSQL server in $bin (install postgresql-15)" >&2; exit 1; }
    if [ -d "$dir" ]; then server_down || true; rm -rf "$dir"; fi
    mkdir -p "$dir"
    if [ "$(id -u)" = 0 ]; then chown "$pg_user" "$dir"; fi
    as_owner "$bin/initdb" -D "$dir/data" -U sphdrop -A trust -E UTF8 --no-sync --no-instructions \
      >"$dir/initdb.log" 2>&1 || { cat "$dir/initdb.log" >&2; exit 1; }
    server_up || { tail -20 "$dir/server.log" >&2; exit 1; }
    echo "host=$dir user=sphdrop dbname=postgres" > "$dir/conninfo"
    echo "pg_cluster: PostgreSQL $("$bin/postgres" --version | awk '{print $3}') up, socket in $dir"
    ;;
  halt) server_down ;;
  resume) server_up ;;
  stop)
    if [ -d "$dir" ]; then server_down || true; rm -rf "$dir"; fi
    ;;
  *) echo "pg_cluster: unknown command $cmd" >&2; exit 2 ;;
esac
