#!/usr/bin/env bash
# CI step "container: build and run" (not part of the default test command: it compiles the
# project inside the image, 15-35 min on 2 cores). Called by .ci/container.
# Builds docker/Dockerfile with podman + runc on a debootstrap'd Debian bookworm base, runs the
# image on loopback and checks, each a hard failure (non-zero exit):
#   1. the image build;
#   2. the CLI inside the image (`shellsmooth quality --json` on the bundled sample);
#   3. the image runs as the non-root uid 10001;
#   4. the server container on 127.0.0.1:<free port> answers `shellsmooth health` (the host
#      build's CLI when HOST_BUILD_DIR has one, else the image's own CLI through podman exec);
#   5. the image's HEALTHCHECK (declared, and `podman healthcheck run` passes);
#   6. an EvaluateQuality call with `buf curl` whose element count equals the CLI's.
# Environment probe first: when podman/runc/debootstrap cannot be installed, debootstrap cannot
# reach the Debian mirror, or podman cannot run any container at all (`podman run --rm <base>
# true`), it prints one line `SKIPPED container step: <reason>` and exits 0 — or exits 1 when
# SHELLSMOOTH_REQUIRE_CONTAINER=1.
# Cleans up its containers, the test image tag, the build-stage image of this build and its
# temporary files; keeps the base image and its rootfs tarball cached in $SHELLSMOOTH_CACHE
# (default /var/cache/shellsmooth, outside the repository).
# Usage: docker/build-and-run-test.sh [HOST_BUILD_DIR]
#   HOST_BUILD_DIR: argument, else $SHELLSMOOTH_BUILD_DIR, else `build` (what .ci/test uses);
#   relative paths are taken relative to the repository root. It may be missing: the image's own
#   binaries are used instead.
# Environment: JOBS (build parallelism, default 2), KEEP_IMAGE=1 (keep localhost/shellsmooth:test
#   and the build-stage image), SHELLSMOOTH_REQUIRE_CONTAINER=1 (a skip becomes a failure),
#   SHELLSMOOTH_IMAGE=REF (skip the build and check that existing image; it is never removed).
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
host_build=${1:-${SHELLSMOOTH_BUILD_DIR:-build}}
[[ $host_build == /* ]] || host_build=$repo/$host_build
cache=${SHELLSMOOTH_CACHE:-/var/cache/shellsmooth}
image=localhost/shellsmooth:test
base=docker.io/library/debian:bookworm-slim
build_label=$$-$(date +%s)   # value of the build stage's LABEL io.shellsmooth.container-test
jobs=${JOBS:-2}
t_start=$(date +%s)
log() { echo "[container-test $(($(date +%s) - t_start))s] $*" >&2; }
fail() {
  echo "FAILED container step: $*" >&2
  exit 1
}
skip() {
  if [[ ${SHELLSMOOTH_REQUIRE_CONTAINER:-0} == 1 ]]; then
    fail "environment cannot run containers (SHELLSMOOTH_REQUIRE_CONTAINER=1): $*"
  fi
  echo "SKIPPED container step: $*"
  exit 0
}
trap 'echo "FAILED container step: line $LINENO: $BASH_COMMAND (exit $?)" >&2' ERR

work=$(mktemp -d)
containers=()
built=0  # 1 once this run has started building (only then are images removed)
cleanup() {
  for c in "${containers[@]}"; do podman rm -f "$c" >/dev/null 2>&1 || true; done
  if [[ ${KEEP_IMAGE:-0} != 1 && $built == 1 ]]; then
    podman rmi -f "$image" >/dev/null 2>&1 || true
    # The build stage of this build (labelled below): ~2 GB, untagged.
    ids=$(podman images -q --filter "label=io.shellsmooth.container-test=$build_label" 2>/dev/null || true)
    if [[ -n $ids ]]; then podman rmi -f $ids >/dev/null 2>&1 || true; fi
  fi
  rm -rf "$work"
}
trap cleanup EXIT

# ---- environment probe: tools (idempotent) ----
SUDO=""; if [[ $(id -u) != 0 ]]; then SUDO="sudo"; fi
need=()
for p in podman runc debootstrap; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if ((${#need[@]})); then
  log "installing ${need[*]}"
  { $SUDO apt-get update -qq &&
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
      "${need[@]}"; } >"$work/apt.log" 2>&1 ||
    { tail -n 5 "$work/apt.log" >&2; skip "cannot install ${need[*]} with apt-get"; }
fi

# ---- podman configuration: runc, cgroupfs, ulimits ----
nofile=$(ulimit -Hn)
cat >"$work/containers.conf" <<CONF
[containers]
default_ulimits = ["nofile=${nofile}:${nofile}", "nproc=32768:32768"]
[engine]
runtime = "runc"
cgroup_manager = "cgroupfs"
CONF
export CONTAINERS_CONF=$work/containers.conf

# ---- environment probe: base image from debootstrap, cached outside the repository ----
$SUDO mkdir -p "$cache"
if ! podman image exists "$base"; then
  tarball=$cache/debian-bookworm-minbase.tar
  if [[ ! -s $tarball ]]; then
    rootfs=$cache/rootfs-bookworm
    if [[ ! -x $rootfs/usr/bin/apt-get ]]; then
      log "debootstrap --variant=minbase bookworm (first run only, ~2 min)"
      $SUDO rm -rf "$rootfs"
      if ! $SUDO debootstrap --variant=minbase bookworm "$rootfs" >"$work/debootstrap.log" 2>&1; then
        tail -n 5 "$work/debootstrap.log" >&2
        $SUDO rm -rf "$rootfs"
        skip "debootstrap cannot build the Debian bookworm base (mirror unreachable?)"
      fi
    fi
    $SUDO rm -rf "$rootfs/var/cache/apt/archives/"*.deb
    $SUDO tar -C "$rootfs" -cf "$tarball.tmp" . && $SUDO mv "$tarball.tmp" "$tarball"
  fi
  log "importing the base image"
  podman import "$tarball" localhost/debian:bookworm >/dev/null ||
    skip "podman cannot import the base image $tarball"
  podman tag localhost/debian:bookworm docker.io/library/debian:bookworm
  podman tag localhost/debian:bookworm "$base"
fi
if ! podman run --rm --network host "$base" true >"$work/probe.log" 2>&1; then
  tail -n 5 "$work/probe.log" >&2
  skip "podman cannot run a container here (podman run --rm $base true failed)"
fi
log "environment ok: podman runs containers (runc, cgroupfs)"

# From here on every failure is a real one.
# ---- 1. build ----
if [[ -n ${SHELLSMOOTH_IMAGE:-} ]]; then
  image=$SHELLSMOOTH_IMAGE
  podman image exists "$image" || fail "SHELLSMOOTH_IMAGE=$image: no such image"
  log "checking the existing image $image (no build; it is kept)"
else
  targets="shellsmooth shellsmooth-server"
  log "podman build (targets: $targets, JOBS=$jobs)"
  t_build=$(date +%s)
  built=1
  podman build --pull=never --network host --format docker --layers=false \
    --build-arg BUILD_LABEL="$build_label" \
    --build-arg TARGETS="$targets" --build-arg JOBS="$jobs" \
    -f "$repo/docker/Dockerfile" -t "$image" "$repo" || fail "podman build"
  log "image built in $(($(date +%s) - t_build)) s: $(podman image inspect "$image" --format '{{.Size}}') bytes"
fi

# ---- 2-3. the CLI inside the image, non-root ----
sample=/usr/share/shellsmooth/samples/smoke_bent_strip
# One-shot CLI containers: --health-cmd none (the HEALTHCHECK is the server's); their stderr is
# shown on failure only (without systemd podman logs that it cannot schedule healthchecks).
out=$(podman run --rm --network host --health-cmd none --entrypoint shellsmooth "$image" \
  quality "$sample/mesh.msh.gz" --geometry "$sample/geometry.msh.gz" --json 2>"$work/cli.err") ||
  { cat "$work/cli.err" >&2; fail "CLI in the image: shellsmooth quality exited non-zero"; }
image_elements=$(python3 -c 'import json,sys; print(json.load(sys.stdin)["elements"])' <<<"$out") ||
  fail "CLI in the image: quality --json printed no element count: $out"
user=$(podman run --rm --health-cmd none --entrypoint id "$image" -u 2>"$work/cli.err") ||
  { cat "$work/cli.err" >&2; fail "podman run id -u"; }
[[ $user == 10001 ]] || fail "image runs as uid $user, expected the non-root 10001"
log "CLI in the image: quality --json ok ($image_elements elements), non-root (uid $user)"

# ---- 4. the server on loopback, health; 5. the image's HEALTHCHECK ----
declared=$(podman image inspect "$image" --format '{{json .HealthCheck}}')
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
# The declared HEALTHCHECK targets the default port 50051; the container listens on a free port
# (host network), so it runs with the declared command re-pointed at that port.
health_cmd=$(python3 -c '
import json, sys
hc = json.loads(sys.argv[1] or "null") or {}
test = hc.get("Test") or []
words = " ".join(test[1:])
if len(test) < 2 or test[0] != "CMD" or "shellsmooth health" not in words.replace("\"", ""):
    sys.exit("no `shellsmooth health` HEALTHCHECK")
print(json.dumps([a.replace(":50051", ":" + sys.argv[2]) for a in test[1:]]))
' "$declared" "$port") || fail "image declares no 'shellsmooth health' HEALTHCHECK: $declared"
name=shellsmooth-test-$$
containers+=("$name")
# The image's command reads the address from SHELLSMOOTH_HEALTH_SERVER (and speaks TLS only when
# the Secret's CA is mounted, which it is not here).
podman run -d --name "$name" --network host --read-only --tmpfs /tmp \
  -e SHELLSMOOTH_HEALTH_SERVER="127.0.0.1:$port" \
  --health-cmd "$health_cmd" --health-interval disable \
  "$image" --listen "127.0.0.1:$port" >/dev/null || fail "podman run the server image"
if [[ -x $host_build/bin/shellsmooth ]] && "$host_build/bin/shellsmooth" health --help >/dev/null 2>&1; then
  health=("$host_build/bin/shellsmooth" health --server "127.0.0.1:$port")
else
  log "no host CLI with 'health' in $host_build: using the image's"
  health=(podman exec "$name" shellsmooth health --server "127.0.0.1:$port")
fi
ok=0
for _ in $(seq 1 100); do
  if "${health[@]}" >/dev/null 2>&1; then ok=1; break; fi
  sleep 0.2
done
if ((ok == 0)); then
  podman logs "$name" >&2 || true
  fail "health: '${health[*]}' never reported SERVING"
fi
log "health ok (${health[0]} health --server 127.0.0.1:$port)"
podman healthcheck run "$name" >/dev/null || fail "HEALTHCHECK $health_cmd (podman healthcheck run) failed"
status=$(podman inspect "$name" --format '{{.State.Health.Status}}' 2>/dev/null || echo unknown)
log "image HEALTHCHECK ok ($health_cmd; container health: $status)"

# ---- 6. EvaluateQuality over gRPC ----
buf=/tmp/buf/node_modules/.bin/buf
if [[ ! -x $buf ]]; then
  (cd "$work" && npm install --silent --no-audit --no-fund @bufbuild/buf@1 >/dev/null) ||
    fail "npm install @bufbuild/buf (for the EvaluateQuality call)"
  buf=$work/node_modules/.bin/buf
fi
mesh_b64=$(base64 -w0 "$repo/tests/data/smoke_bent_strip/mesh.msh.gz")
geom_b64=$(base64 -w0 "$repo/tests/data/smoke_bent_strip/geometry.msh.gz")
printf '{"upload":{"spec":{}}}\n{"upload":{"geometry":{"file_bytes":"%s","format":"FILE_FORMAT_MSH"}}}\n{"upload":{"mesh":{"file_bytes":"%s","format":"FILE_FORMAT_MSH"}}}\n' \
  "$geom_b64" "$mesh_b64" >"$work/request.json"
reply=$("$buf" curl --protocol grpc --http2-prior-knowledge -d @"$work/request.json" \
  "http://127.0.0.1:$port/shellsmooth.v1.SmoothingService/EvaluateQuality") ||
  fail "EvaluateQuality: buf curl failed: $reply"
expected=$image_elements
if [[ -x $host_build/bin/shellsmooth ]]; then
  expected=$("$host_build/bin/shellsmooth" quality "$repo/tests/data/smoke_bent_strip/mesh.msh.gz" --json |
    python3 -c 'import json,sys; print(json.load(sys.stdin)["elements"])') ||
    fail "host CLI quality --json"
  [[ $expected == "$image_elements" ]] ||
    fail "host CLI counts $expected elements, the image's CLI $image_elements"
fi
got=$(python3 -c 'import json,sys; print(json.load(sys.stdin)["report"]["elements"])' <<<"$reply") ||
  fail "EvaluateQuality: reply has no report.elements: $reply"
[[ $got == "$expected" ]] || fail "EvaluateQuality: $got elements, expected $expected: $reply"
log "EvaluateQuality over gRPC: $got elements (matches the CLI)"
log "PASS in $(($(date +%s) - t_start)) s"
