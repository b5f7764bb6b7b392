# sphdrop on several nodes: PostgreSQL holds the queue and the job records, one API node
# answers HTTP (sphdrop serve --workers 0), N worker nodes run the simulations (sphdrop
# worker), every node mounts the job directories from one shared volume, nginx in front.
#
#   export SPHDROP_DB_PASSWORD=...            (PostgreSQL's password; never in a command line)
#   docker compose -f deploy/compose.yaml up -d --scale worker=3
#   SPHDROP_WORKERS=3 podman-compose -f deploy/compose.yaml up -d     (1.0.3 ignores --scale)
#   curl http://127.0.0.1:8080/health
#
# Images: sphdrop from the repository's Dockerfile (SPHDROP_IMAGE); PostgreSQL 15 and nginx
# from Docker Hub unless SPHDROP_POSTGRES_IMAGE / SPHDROP_NGINX_IMAGE name others (offline
# stand-ins built from Debian's packages: deploy/images/services.Dockerfile; CI uses them,
# see deploy/check-compose.sh). On several hosts, run the worker service on each and mount the
# jobs volume over NFS or a cluster file system at /data on every node.
x-sphdrop-env: &sphdrop-env
  SPHDROP_STORE: postgresql://sphdrop@postgres:5432/sphdrop
  PGPASSWORD: ${SPHDROP_DB_PASSWORD:-change-me}

services:
  postgres:
    image: ${SPHDROP_POSTGRES_IMAGE:-docker.io/library/postgres:15}
    environment:
      POSTGRES_USER: sphdrop
      POSTGRES_DB: sphdrop
      POSTGRES_PASSWORD: ${SPHDROP_DB_PASSWORD:-change-me}
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-h", "127.0.0.1", "-U", "sphdrop", "-d", "sphdrop"]
      interval: 5s
      timeout: 5s
      retries: 24
    restart: unless-stopped

  api:
    image: ${SPHDROP_IMAGE:-localhost/sphdrop:latest}
    build:
      context: ..
      dockerfile: Dockerfile
    # no workers here; the lease reaper still runs, so a dead worker's job is re-queued
    command: ["serve", "--host", "0.0.0.0", "--port", "8080", "--data", "/data",
              "--workers", "0", "--store-wait", "120"]
    environment: *sphdrop-env
    volumes:
      - jobs:/data
    depends_on:
      - postgres
    healthcheck:
      test: ["CMD", "curl", "-fsS", "http://127.0.0.1:8080/health"]
      interval: 10s
      timeout: 5s
      retries: 3
    stop_grace_period: 30s
    restart: unless-stopped

  worker:
    image: ${SPHDROP_IMAGE:-localhost/sphdrop:latest}
    # one simulation per container with all its cores; --scale worker=N, or SPHDROP_WORKERS
    deploy:
      replicas: ${SPHDROP_WORKERS:-1}
    command: ["worker", "--data", "/data", "--health-file", "/tmp/worker-health.json",
              "--store-wait", "120"]
    environment: *sphdrop-env
    volumes:
      - jobs:/data
    depends_on:
      - postgres
    healthcheck:  # the health file is rewritten every 5 s while the store answers
      # (a string: a shell command; podman-compose 1.0.3 loses a list's "CMD-SHELL" on replicas)
      test: find /tmp/worker-health.json -mmin -1 | grep -q .
      interval: 15s
      timeout: 5s
      retries: 3
    # SIGTERM: the running job stops at a checkpoint and goes back to the queue
    stop_grace_period: 60s
    restart: unless-stopped

  proxy:
    image: ${SPHDROP_NGINX_IMAGE:-docker.io/library/nginx:1.22}
    # the hardening issue's production configuration replaces this minimal one when it lands
    volumes:
      - ./nginx/compose-minimal.conf:/etc/nginx/conf.d/default.conf:ro
    ports:
      - "127.0.0.1:${SPHDROP_PORT:-8080}:8080"
    depends_on:
      - api
    restart: unless-stopped

volumes:
  pgdata:
  jobs:
