# docker compose up -d   (or: docker run -d -p 8080:8080 -v sphdrop-data:/data sphdrop)
services:
  sphdrop:
    build: .
    image: sphdrop:latest
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - sphdrop-data:/data
    # the worker count and limits are sphdrop serve options:
    command: ["serve", "--host", "0.0.0.0", "--port", "8080", "--data", "/data", "--workers", "1"]
    stop_grace_period: 30s
    restart: unless-stopped
volumes:
  sphdrop-data:
