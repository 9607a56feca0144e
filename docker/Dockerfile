# syntax=docker/dockerfile:1
# shellsmooth image: the gRPC server (entry point) and the `shellsmooth` CLI for batch work.
# Build from the repository root:  docker build -f docker/Dockerfile -t shellsmooth .
# (podman: see docker/README.md and docker/build-and-run-test.sh).

# ---- build stage: the same Debian packages and commands as CI (.ci/install-deps) ----
FROM docker.io/library/debian:bookworm AS build
# Targets to build (the runtime stage installs every binary built here).
ARG TARGETS="shellsmooth shellsmooth-server"
ARG JOBS=2
# 1 = run the fast tests (ctest -LE slow) in the build stage.
ARG RUN_TESTS=0
COPY .ci/install-deps /tmp/install-deps
# Build packages only, unless the tests run here too.
RUN /tmp/install-deps "$([ "${RUN_TESTS}" = 1 ] || echo build)" && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . /src
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release \
 && cmake --build /build -j"${JOBS}" --target ${TARGETS} \
 && if [ "${RUN_TESTS}" = 1 ]; then cmake --build /build -j"${JOBS}" \
      && ctest --test-dir /build -LE slow --output-on-failure -j"${JOBS}"; fi \
 && mkdir -p /opt/shellsmooth/bin /opt/shellsmooth/share/samples \
 && for t in ${TARGETS}; do install -m 0755 "/build/bin/$t" /opt/shellsmooth/bin/; done \
 && cp -r /src/tests/data/smoke_bent_strip /opt/shellsmooth/share/samples/
# Marks this (large, untagged) stage image so docker/build-and-run-test.sh can remove it.
ARG BUILD_LABEL=none
LABEL io.shellsmooth.container-test="${BUILD_LABEL}"

# ---- runtime stage: slim bookworm with only the runtime shared libraries ----
FROM docker.io/library/debian:bookworm-slim AS runtime
# Runtime libraries of the binaries (ldd + dpkg -S on the built binaries); the RUN below fails
# the build if any library is still missing.
COPY docker/runtime-packages.txt /tmp/runtime-packages.txt
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive xargs -a /tmp/runtime-packages.txt \
      apt-get install -y -qq --no-install-recommends >/dev/null \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt \
 && groupadd --system --gid 10001 shellsmooth \
 && useradd --system --uid 10001 --gid 10001 --home-dir /work --shell /usr/sbin/nologin shellsmooth \
 && mkdir -p /work && chown 10001:10001 /work
COPY --from=build /opt/shellsmooth/bin/ /usr/local/bin/
COPY --from=build /opt/shellsmooth/share/ /usr/share/shellsmooth/
RUN if ldd /usr/local/bin/* | grep "not found"; then exit 1; fi \
 && shellsmooth --version
USER 10001:10001
WORKDIR /work
EXPOSE 50051
# The health check speaks TLS, verifying the server with the CA of the Secret, when that CA is
# mounted (deploy/base), plaintext otherwise (tests/server/smoke_test.py tls runs this command).
ENV SHELLSMOOTH_HEALTH_SERVER=127.0.0.1:50051 \
    SHELLSMOOTH_HEALTH_CA=/etc/shellsmooth/secrets/ca.crt
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
  CMD ["/bin/sh", "-c", "if [ -r \"$SHELLSMOOTH_HEALTH_CA\" ]; then exec shellsmooth health --server \"$SHELLSMOOTH_HEALTH_SERVER\" --ca-cert \"$SHELLSMOOTH_HEALTH_CA\" --deadline 4; else exec shellsmooth health --server \"$SHELLSMOOTH_HEALTH_SERVER\" --deadline 4; fi"]
ENTRYPOINT ["shellsmooth-server"]
CMD ["--listen", "0.0.0.0:50051"]
