#!/usr/bin/env bash
# Writes a self-signed certificate for localhost into DIR (fullchain.pem, privkey.pem), for
# trying deploy/nginx/sphdrop.conf and for the tests; production uses a real certificate.
set -euo pipefail
dir=${1:?usage: make-test-cert.sh DIR}
mkdir -p "$dir"
openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=localhost \
  -addext subjectAltName=DNS:localhost,IP:127.0.0.1 \
  -keyout "$dir/privkey.pem" -out "$dir/fullchain.pem" 2>/dev/null
chmod 600 "$dir/privkey.pem"
