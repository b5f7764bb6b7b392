# sphdrop on one machine for other people: nginx from Debian in front (TLS, client limits and
# timeouts, rate limits: nginx/sphdrop.conf), sphdrop serve on the internal network only, with
# bearer tokens and its public URL for links. README: "Production deployment".
#
#   bash deploy/nginx/make-test-cert.sh deploy/tls     # or put a real fullchain.pem/privkey.pem there
#   (umask 077; head -c 32 /dev/urandom | base64 > deploy/tokens); sudo chown 10001 deploy/tokens
#                                  # one token per line, readable by the image's user (uid 10001)
#   SPHDROP_PUBLIC_URL=https://sph.example.org docker compose -f deploy/compose.single.yaml up -d
#   curl --cacert deploy/tls/fullchain.pem -H "Authorization: Bearer $(head -1 deploy/tokens)" \
#        https://localhost:8443/jobs
services:
  api:
    build:
      context: ..
      dockerfile: Dockerfile
    image: sphdrop:latest
    # no published port: only the proxy reaches it
    command: ["serve", "--host", "0.0.0.0", "--port", "8080", "--data", "/data", "--workers", "1",
              "--token-file", "/etc/sphdrop/tokens",
              "--base-url", "${SPHDROP_PUBLIC_URL:-https://localhost:8443}"]
    volumes:
      - sphdrop-data:/data
      - ./tokens:/etc/sphdrop/tokens:ro
    stop_grace_period: 30s
    restart: unless-stopped

  proxy:
    build:
      context: nginx
    image: sphdrop-nginx:latest
    ports:
      - "8443:8443"
      - "8080:8080"
    volumes:
      - ./tls:/etc/nginx/tls:ro
    depends_on:
      - api
    restart: unless-stopped

volumes:
  sphdrop-data:
