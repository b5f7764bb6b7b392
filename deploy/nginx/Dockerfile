# nginx from Debian bookworm with deploy/nginx/sphdrop.conf, for deploy/compose.single.yaml.
FROM debian:bookworm
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends nginx curl \
 && rm -rf /var/lib/apt/lists/* /etc/nginx/sites-enabled/default \
 && ln -sf /dev/stdout /var/log/nginx/access.log && ln -sf /dev/stderr /var/log/nginx/error.log
COPY sphdrop.conf /etc/nginx/conf.d/sphdrop.conf
EXPOSE 8080 8443
HEALTHCHECK --interval=30s --timeout=5s CMD curl -fsS http://127.0.0.1:8080/health || exit 1
CMD ["nginx", "-g", "daemon off;"]
