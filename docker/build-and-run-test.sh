#!/usr/bin/env bash
# CI step "container: build and run" (not part of the default test command; ~minutes).
# Builds docker/Dockerfile with podman + runc on a debootstrap'd Debian bookworm base, runs the
# image on loopback and checks it:
#   - always: the CLI inside the image (`shellsmooth quality --json` on the bundled sample);
#   - when the tree builds shellsmooth-server: the server container on 127.0.0.1:<free port>,
#     `shellsmooth health` against it (host binary when it has `health`, else the image's) and an
#     EvaluateQuality call with `buf curl` (checks the element count of the reply).
# Cleans up its containers and the test image tag; keeps the base image and its rootfs tarball
# cached in $SHELLSMOOTH_CACHE (default /var/cache/shellsmooth, outside the repository).
# Usage: docker/build-and-run-test.sh [HOST_BUILD_DIR]   (default: build-w2k beside the sources)
# Environment: JOBS (build parallelism, 2), KEEP_IMAGE=1 (keep localhost/shellsmooth:test).
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
host_build=${1:-$repo/build-w2k}
cache=${SHELLSMOOTH_CACHE:-/var/cache/shellsmooth}
image=localhost/shellsmooth:test
jobs=${JOBS:-2}
t_start=$(date +%s)
log() { echo "[container-test $(($(date +%s) - t_start))s] $*" >&2; }

# ---- tools (idempotent) ----
SUDO=""; if [[ $(id -u) != 0 ]]; then SUDO="sudo"; fi
need=()
for p in podman runc debootstrap; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if ((${#need[@]})); then
  log "installing ${need[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi

# ---- podman configuration: runc, cgroupfs, ulimits (TOOLCHAIN.md "Containers") ----
work=$(mktemp -d)
containers=()
cleanup() {
  for c in "${containers[@]}"; do podman rm -f "$c" >/dev/null 2>&1 || true; done
  if [[ ${KEEP_IMAGE:-0} != 1 ]]; then podman rmi -f "$image" >/dev/null 2>&1 || true; fi
  rm -rf "$work"
}
trap cleanup EXIT
nofile=$(ulimit -Hn)
cat >"$work/containers.conf" <<CONF
[containers]
default_ulimits = ["nofile=${nofile}:${nofile}", "nproc=32768:32768"]
[engine]
runtime = "runc"
cgroup_manager = "cgroupfs"
CONF
export CONTAINERS_CONF=$work/containers.conf

# ---- base image from debootstrap, cached outside the repository ----
mkdir -p "$cache"
if ! podman image exists docker.io/library/debian:bookworm-slim; then
  tarball=$cache/debian-bookworm-minbase.tar
  if [[ ! -s $tarball ]]; then
    rootfs=$cache/rootfs-bookworm
    if [[ ! -x $rootfs/usr/bin/apt-get ]]; then
      log "debootstrap --variant=minbase bookworm (first run only)"
      rm -rf "$rootfs"
      $SUDO debootstrap --variant=minbase bookworm "$rootfs" >"$work/debootstrap.log" 2>&1 ||
        { cat "$work/debootstrap.log" >&2; exit 1; }
    fi
    $SUDO rm -rf "$rootfs/var/cache/apt/archives/"*.deb
    $SUDO tar -C "$rootfs" -cf "$tarball.tmp" . && mv "$tarball.tmp" "$tarball"
  fi
  log "importing the base image"
  podman import "$tarball" localhost/debian:bookworm >/dev/null
  podman tag localhost/debian:bookworm docker.io/library/debian:bookworm
  podman tag localhost/debian:bookworm docker.io/library/debian:bookworm-slim
fi

# ---- build ----
targets="shellsmooth"
if grep -qs 'add_executable(shellsmooth-server' "$repo/server/CMakeLists.txt"; then
  targets="shellsmooth shellsmooth-server"
fi
log "podman build (targets: $targets)"
podman build --pull=never --network host --format docker \
  --build-arg TARGETS="$targets" --build-arg JOBS="$jobs" \
  -f "$repo/docker/Dockerfile" -t "$image" "$repo"
log "image built: $(podman image inspect "$image" --format '{{.Size}}') bytes"

# ---- the CLI inside the image ----
sample=/usr/share/shellsmooth/samples/smoke_bent_strip
out=$(podman run --rm --network host --entrypoint shellsmooth "$image" \
  quality "$sample/mesh.msh" --geometry "$sample/geometry.msh" --json)
grep -q '"elements"' <<<"$out" || { echo "CLI quality: unexpected output: $out" >&2; exit 1; }
user=$(podman run --rm --entrypoint id "$image" -u)
[[ $user == 10001 ]] || { echo "image runs as uid $user, expected 10001" >&2; exit 1; }
log "CLI in the image: quality --json ok, non-root (uid $user)"

if [[ $targets != *shellsmooth-server* ]]; then
  log "no shellsmooth-server target in the tree: server checks skipped"
  log "PASS (CLI only) in $(($(date +%s) - t_start)) s"
  exit 0
fi

# ---- the server on loopback ----
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
name=shellsmooth-test-$$
containers+=("$name")
podman run -d --name "$name" --network host --health-interval disable "$image" --listen "127.0.0.1:$port" >/dev/null
buf=/tmp/buf/node_modules/.bin/buf
if [[ ! -x $buf ]]; then
  (cd "$work" && npm install --silent --no-audit --no-fund @bufbuild/buf@1 >/dev/null)
  buf=$work/node_modules/.bin/buf
fi
# Health: the host CLI's `shellsmooth health` if it has it, else the image's (podman exec), else
# grpc.health.v1.Health/Check through buf curl (server reflection).
image_has_health=0
if podman run --rm --entrypoint shellsmooth "$image" health --help >/dev/null 2>&1; then image_has_health=1; fi
if [[ -x $host_build/bin/shellsmooth ]] && "$host_build/bin/shellsmooth" health --help >/dev/null 2>&1; then
  health=("$host_build/bin/shellsmooth" health --server "127.0.0.1:$port")
elif ((image_has_health)); then
  health=(podman exec "$name" shellsmooth health --server "127.0.0.1:$port")
else
  health=(bash -c "'$buf' curl --protocol grpc --http2-prior-knowledge -d '{}' \
    http://127.0.0.1:$port/grpc.health.v1.Health/Check | grep -q SERVING")
fi
ok=0
for _ in $(seq 1 50); do
  if "${health[@]}" >/dev/null 2>&1; then ok=1; break; fi
  sleep 0.2
done
if ((ok == 0)); then podman logs "$name" >&2 || true; echo "health check failed: ${health[*]}" >&2; exit 1; fi
if ((image_has_health)); then
  # The image's own HEALTHCHECK (podman runs it on demand without systemd timers).
  podman healthcheck run "$name" >/dev/null || { echo "image HEALTHCHECK failed" >&2; exit 1; }
  log "image HEALTHCHECK ok"
fi
log "health ok (${health[*]:0:3} ...)"

mesh_b64=$(base64 -w0 "$repo/tests/data/smoke_bent_strip/mesh.msh")
geom_b64=$(base64 -w0 "$repo/tests/data/smoke_bent_strip/geometry.msh")
printf '{"upload":{"spec":{}}}\n{"upload":{"geometry":{"file_bytes":"%s","format":"FILE_FORMAT_MSH"}}}\n{"upload":{"mesh":{"file_bytes":"%s","format":"FILE_FORMAT_MSH"}}}\n' \
  "$geom_b64" "$mesh_b64" >"$work/request.json"
reply=$("$buf" curl --protocol grpc --http2-prior-knowledge -d @"$work/request.json" \
  "http://127.0.0.1:$port/shellsmooth.v1.SmoothingService/EvaluateQuality")
expected=$("$host_build/bin/shellsmooth" quality "$repo/tests/data/smoke_bent_strip/mesh.msh" --json 2>/dev/null |
  python3 -c 'import json,sys; print(json.load(sys.stdin)["elements"])' 2>/dev/null ||
  podman run --rm --entrypoint shellsmooth "$image" quality "$sample/mesh.msh" --json |
  python3 -c 'import json,sys; print(json.load(sys.stdin)["elements"])')
got=$(python3 -c 'import json,sys; print(json.load(sys.stdin)["report"]["elements"])' <<<"$reply")
[[ $got == "$expected" ]] || { echo "EvaluateQuality: $got elements, expected $expected: $reply" >&2; exit 1; }
log "EvaluateQuality over gRPC: $got elements (matches the CLI)"
log "PASS in $(($(date +%s) - t_start)) s"
