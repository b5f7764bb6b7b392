# sphdrop service image: a build stage with Debian's -dev packages, a runtime stage with only
# the shared libraries. Runs `sphdrop serve` as PID 1 (SIGTERM drains: stop accepting,
# checkpoint running jobs, exit 0) as a non-root user; jobs and artifacts live in /data.
FROM debian:bookworm AS build
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      build-essential cmake pkg-config libeigen3-dev libosmesa6-dev libpng-dev \
      nlohmann-json3-dev libcpp-httplib-dev libsqlite3-dev libpq-dev libfreetype-dev fonts-dejavu-core \
      libzip-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY CMakeLists.txt ./
COPY core core
COPY render render
COPY jobs jobs
COPY server server
COPY sweep sweep
COPY app app
COPY tests tests
COPY bench bench
# SPHDROP_ARCH: x86-64-v3 by default; pass --build-arg SPHDROP_ARCH=x86-64-v2 for older CPUs
ARG SPHDROP_ARCH=x86-64-v3
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSPHDROP_TESTS=OFF -DSPHDROP_BENCH=OFF \
      -DSPHDROP_ARCH=${SPHDROP_ARCH} \
 && cmake --build build -j"$(nproc)" --target sphdrop \
 && strip build/app/sphdrop

FROM debian:bookworm AS runtime
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libosmesa6 libpng16-16 libfreetype6 fonts-dejavu-core libcpp-httplib0.11 \
      libsqlite3-0 libpq5 libgomp1 libzip4 curl ffmpeg \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /data --shell /usr/sbin/nologin sphdrop \
 && mkdir -p /data && chown sphdrop:sphdrop /data
COPY --from=build /src/build/app/sphdrop /usr/local/bin/sphdrop
COPY examples /usr/share/sphdrop/examples
USER sphdrop
VOLUME ["/data"]
EXPOSE 8080
# llvmpipe renders on one thread, leaving the cores to the simulations
ENV LP_NUM_THREADS=1
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
  CMD curl -fsS http://127.0.0.1:8080/health || exit 1
ENTRYPOINT ["/usr/local/bin/sphdrop"]
CMD ["serve", "--host", "0.0.0.0", "--port", "8080", "--data", "/data"]
