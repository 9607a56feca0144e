#!/usr/bin/python3
"""Smoke tests of the real shellsmooth-server binary on 127.0.0.1 with a free port.

usage: smoke_test.py BUILD_DIR SOURCE_DIR {basic|tls|load}
  basic: buf curl lists the services, health Check answers SERVING, EvaluateQuality via JSON,
         a Smooth call; the Python client end to end; bearer token; `shellsmooth health`;
         SIGTERM drains and exits 0.
  tls:   TLS and mutual TLS with throwaway certificates (openssl); with mutual TLS the
         certificate's CN is the tenant (alice cannot see bob's jobs).
  load:  32 concurrent clients x 20 jobs: accepted jobs complete, the excess is
         RESOURCE_EXHAUSTED, nothing lost; prints jobs per second with --threads 2; the
         server's RSS (VmRSS) is sampled throughout and stays below RSS_PEAK_BOUND, and after
         the run within RSS_AFTER_MARGIN of its post-warm-up level.
Exits 0 on success, 1 on a failed check; prints SKIP lines for missing optional tools.
"""

import base64
import gzip
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

BUILD, SOURCE, MODE = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path[:0] = [os.path.join(BUILD, "python"), os.path.join(SOURCE, "client", "python")]
import grpc  # noqa: E402
import shellsmooth_client  # noqa: E402
from shellsmooth.v1 import service_pb2, service_pb2_grpc  # noqa: E402

SAMPLE = os.path.join(SOURCE, "tests", "data", "smoke_bent_strip")
GEOMETRY, MESH = os.path.join(SAMPLE, "geometry.msh.gz"), os.path.join(SAMPLE, "mesh.msh.gz")
SERVER_BIN = os.path.join(BUILD, "bin", "shellsmooth-server")
FAILURES = []
RSS_PEAK_BOUND = 512 << 20   # bytes: the server's VmRSS must stay below this under load
RSS_AFTER_MARGIN = 96 << 20   # bytes: after the run, at most this above the post-warm-up RSS


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        FAILURES.append(what)


class Server:
    def __init__(self, *flags):
        self.proc = subprocess.Popen([SERVER_BIN, "--listen", "127.0.0.1:0", *flags],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        if not line.startswith("listening on"):
            raise RuntimeError("server did not start: " + line + self.proc.stderr.read())
        self.address = line.split()[-1]

    def stop(self, grace=10):
        self.proc.send_signal(signal.SIGTERM)
        try:
            return self.proc.wait(timeout=grace + 10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            return -1


def find_buf():
    for candidate in (os.path.join(BUILD, "npm", "node_modules", ".bin", "buf"),
                      "/tmp/buf/node_modules/.bin/buf"):
        if os.access(candidate, os.X_OK):
            return candidate
    if shutil.which("npm"):
        r = subprocess.run(["npm", "install", "--silent", "--prefix", os.path.join(BUILD, "npm"),
                            "@bufbuild/buf"], capture_output=True, text=True, timeout=300)
        candidate = os.path.join(BUILD, "npm", "node_modules", ".bin", "buf")
        if r.returncode == 0 and os.access(candidate, os.X_OK):
            return candidate
    return None


def buf_curl(buf, address, method, data=None, extra=()):
    cmd = [buf, "curl", "--protocol", "grpc", "--http2-prior-knowledge", *extra]
    if data is not None:
        cmd += ["-d", data]
    cmd.append(f"http://{address}/{method}" if method else f"http://{address}")
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def upload_json(with_spec, geometry=True):
    def chunk(path, role):
        with open(path, "rb") as f:
            data = base64.b64encode(f.read()).decode()
        return {"upload": {role: {"file_bytes": data, "format": "FILE_FORMAT_MSH"}}}
    messages = []
    if with_spec:
        messages.append({"upload": {"spec": {"label": "buf"}}})
    if geometry:
        messages.append(chunk(GEOMETRY, "geometry"))
    messages.append(chunk(MESH, "mesh"))
    return "\n".join(json.dumps(m) for m in messages)


def basic():
    token_dir = tempfile.mkdtemp()
    server = Server("--threads", "2")
    try:
        buf = find_buf()
        if buf is None:
            print("SKIP buf curl checks: buf not installed and npm install failed")
        else:
            r = buf_curl(buf, server.address, None, extra=["--list-services"])
            check(r.returncode == 0 and "shellsmooth.v1.SmoothingService" in r.stdout
                  and "grpc.health.v1.Health" in r.stdout, "buf curl --list-services: " + r.stdout.replace("\n", " "))
            r = buf_curl(buf, server.address, "grpc.health.v1.Health/Check", "{}")
            check(r.returncode == 0 and "SERVING" in r.stdout, "health Check SERVING")
            data_file = os.path.join(token_dir, "quality.json")
            with open(data_file, "w") as f:
                f.write(upload_json(with_spec=False))
            r = buf_curl(buf, server.address, "shellsmooth.v1.SmoothingService/EvaluateQuality",
                         "@" + data_file)
            ok = r.returncode == 0
            report = json.loads(r.stdout)["report"] if ok else {}
            check(ok and int(report.get("elements", 0)) > 0 and "taper" in report.get("metrics", {}),
                  "EvaluateQuality via JSON: " + (r.stderr if not ok else f"{report['elements']} elements"))
            smooth_file = os.path.join(token_dir, "smooth.json")
            with open(smooth_file, "w") as f:
                f.write(upload_json(with_spec=True))
            r = buf_curl(buf, server.address, "shellsmooth.v1.SmoothingService/Smooth",
                         "@" + smooth_file)
            check(r.returncode == 0 and '"progress"' in r.stdout and '"report"' in r.stdout
                  and '"result"' in r.stdout, "Smooth via buf curl: " + r.stderr[:200])
            r = buf_curl(buf, server.address, "shellsmooth.v1.SmoothingService/GetJob",
                         '{"name": "jobs/none"}')
            check(r.returncode == 5 * 8, f"GetJob unknown -> NOT_FOUND (exit {r.returncode})")

        # Python client end to end.
        out = os.path.join(token_dir, "smoothed.msh")
        r = subprocess.run(["/usr/bin/python3", os.path.join(SOURCE, "client", "python",
                                                             "example_smooth.py"),
                            server.address, GEOMETRY, MESH, out],
                           capture_output=True, text=True, timeout=120,
                           env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path[:2])})
        check(r.returncode == 0 and "iter" in r.stdout and os.path.getsize(out) > 0,
              "python example_smooth.py: " + r.stderr[-300:])
        progress = []
        report, result = shellsmooth_client.smooth(GEOMETRY, MESH, server=server.address,
                                                   on_progress=progress.append, iterations=3)
        check(len(progress) > 0 and report.after.elements > 0 and result.startswith(b"$MeshFormat"),
              f"python smooth(): {len(progress)} progress events")
        # Anchors: fixed_node_tags come back where they were (node tags of the mesh file).
        anchored = [int(t) for t in node_tags(MESH)[::5]]
        report, result = shellsmooth_client.smooth(GEOMETRY, MESH, server=server.address,
                                                   fixed_node_tags=anchored)
        before, after = node_coordinates(read(MESH)), node_coordinates(result)
        check(report.fixed_nodes.total == len(anchored) and
              all(before[t] == after[t] for t in anchored) and
              any(before[t] != after[t] for t in before),
              f"python smooth(fixed_node_tags=...): {len(anchored)} anchored nodes unmoved")
        try:
            bad = os.path.join(token_dir, "truncated.msh")
            with open(bad, "wb") as f:
                f.write(read(MESH)[:len(read(MESH)) // 2])
            shellsmooth_client.smooth(GEOMETRY, bad, server=server.address)
            check(False, "python smooth() of a bad mesh raises")
        except shellsmooth_client.SmoothError as e:
            check(e.code == grpc.StatusCode.INVALID_ARGUMENT, f"bad mesh -> INVALID_ARGUMENT: {e}")

        # `shellsmooth health` when the CLI has the command.
        cli = os.path.join(BUILD, "bin", "shellsmooth")
        help_text = subprocess.run([cli, "--help"], capture_output=True, text=True).stdout \
            if os.access(cli, os.X_OK) else ""
        if "health" in help_text:
            r = subprocess.run([cli, "health", "--server", server.address], capture_output=True,
                               text=True, timeout=30)
            check(r.returncode == 0 and "SERVING" in r.stdout, "shellsmooth health -> 0")
            r = subprocess.run([cli, "health", "--server", "127.0.0.1:1", "--deadline", "2"],
                               capture_output=True, text=True, timeout=30)
            check(r.returncode == 5, f"shellsmooth health unreachable -> 5 (got {r.returncode})")
        else:
            print("SKIP shellsmooth health: the CLI has no health command wired yet")
    finally:
        rc = server.stop()
    check(rc == 0, f"SIGTERM: server exited {rc}")

    # Bearer token.
    token_file = os.path.join(token_dir, "token")
    with open(token_file, "w") as f:
        f.write("tok-123\n")
    server = Server("--auth-token-file", token_file)
    try:
        try:
            shellsmooth_client.smooth(GEOMETRY, MESH, server=server.address)
            check(False, "missing token rejected")
        except shellsmooth_client.SmoothError as e:
            check(e.code == grpc.StatusCode.UNAUTHENTICATED, "missing token -> UNAUTHENTICATED")
        try:
            shellsmooth_client.smooth(GEOMETRY, MESH, server=server.address, token="nope")
            check(False, "wrong token rejected")
        except shellsmooth_client.SmoothError as e:
            check(e.code == grpc.StatusCode.UNAUTHENTICATED, "wrong token -> UNAUTHENTICATED")
        report, _ = shellsmooth_client.smooth(GEOMETRY, MESH, server=server.address, token="tok-123")
        check(report is not None, "right token accepted")
    finally:
        server.stop()


def make_certs(d):
    def run(*args):
        subprocess.run(["openssl", *args], check=True, capture_output=True)
    run("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj", "/CN=test-ca",
        "-keyout", f"{d}/ca.key", "-out", f"{d}/ca.pem")
    for name, cn in (("server", "localhost"), ("client", "client"), ("alice", "alice"),
                     ("bob", "bob")):
        run("req", "-newkey", "rsa:2048", "-nodes", "-subj", f"/CN={cn}",
            "-keyout", f"{d}/{name}.key", "-out", f"{d}/{name}.csr")
        with open(f"{d}/{name}.ext", "w") as f:
            f.write("subjectAltName=DNS:localhost,IP:127.0.0.1\n")
        run("x509", "-req", "-in", f"{d}/{name}.csr", "-CA", f"{d}/ca.pem", "-CAkey",
            f"{d}/ca.key", "-CAcreateserial", "-days", "1", "-extfile", f"{d}/{name}.ext",
            "-out", f"{d}/{name}.pem")


def read(path):
    with open(path, "rb") as f:
        return f.read()


def node_coordinates(msh_bytes):
    """{node tag: (x, y, z)} of an ASCII MSH 4.1 file's $Nodes section (gzip allowed)."""
    if msh_bytes[:2] == b"\x1f\x8b":
        msh_bytes = gzip.decompress(msh_bytes)
    lines = msh_bytes.decode().split("\n")
    at = lines.index("$Nodes") + 1
    blocks = int(lines[at].split()[0])
    at += 1
    out = {}
    for _ in range(blocks):
        count = int(lines[at].split()[3])
        tags = [int(lines[at + 1 + i]) for i in range(count)]
        for i, tag in enumerate(tags):
            out[tag] = tuple(float(v) for v in lines[at + 1 + count + i].split()[:3])
        at += 1 + 2 * count
    return out


def node_tags(path):
    return sorted(node_coordinates(read(path)))


def check_call(address, credentials):
    """Runs GetJob on an unknown job: NOT_FOUND means the TLS handshake and call worked."""
    with grpc.secure_channel(address, credentials) as ch:
        stub = service_pb2_grpc.SmoothingServiceStub(ch)
        try:
            stub.GetJob(service_pb2.GetJobRequest(name="jobs/x"), timeout=10)
            return grpc.StatusCode.OK
        except grpc.RpcError as e:
            return e.code()


def dockerfile_healthcheck():
    """The exec-form CMD of docker/Dockerfile's HEALTHCHECK (a JSON array)."""
    with open(os.path.join(SOURCE, "docker", "Dockerfile")) as f:
        text = f.read()
    at = text.index("HEALTHCHECK ")
    start = text.index("CMD [", at) + len("CMD ")
    return json.loads(text[start:text.index("\n", start)])


def tls():
    if shutil.which("openssl") is None:
        print("SKIP tls: openssl not found")
        return
    d = tempfile.mkdtemp()
    make_certs(d)
    server = Server("--tls-cert", f"{d}/server.pem", "--tls-key", f"{d}/server.key")
    try:
        creds = grpc.ssl_channel_credentials(read(f"{d}/ca.pem"))
        check(check_call(server.address, creds) == grpc.StatusCode.NOT_FOUND, "TLS call works")
        with grpc.insecure_channel(server.address) as ch:
            try:
                service_pb2_grpc.SmoothingServiceStub(ch).GetJob(
                    service_pb2.GetJobRequest(name="jobs/x"), timeout=5)
                check(False, "plaintext to a TLS server fails")
            except grpc.RpcError as e:
                check(e.code() == grpc.StatusCode.UNAVAILABLE, "plaintext to a TLS server -> UNAVAILABLE")
        report, _ = shellsmooth_client.smooth(GEOMETRY, MESH, server=server.address,
                                              ca_cert=f"{d}/ca.pem")
        check(report is not None, "python client over TLS")
        # The image's HEALTHCHECK command (docker/Dockerfile) against this TLS server: with the
        # CA mounted it passes, without it (plaintext) it fails.
        health = dockerfile_healthcheck()
        env = dict(os.environ, PATH=os.path.join(BUILD, "bin") + os.pathsep + os.environ["PATH"],
                   SHELLSMOOTH_HEALTH_SERVER=server.address)
        r = subprocess.run(health, env=dict(env, SHELLSMOOTH_HEALTH_CA=f"{d}/ca.pem"),
                           capture_output=True, text=True, timeout=30)
        check(r.returncode == 0 and "SERVING" in r.stdout,
              f"image health check with TLS passes ({r.returncode}: {r.stdout}{r.stderr})")
        r = subprocess.run(health, env=dict(env, SHELLSMOOTH_HEALTH_CA=f"{d}/missing.pem"),
                           capture_output=True, text=True, timeout=30)
        check(r.returncode == 5, f"image health check in plaintext against TLS fails ({r.returncode})")
    finally:
        server.stop()
    server = Server("--tls-cert", f"{d}/server.pem", "--tls-key", f"{d}/server.key",
                    "--tls-client-ca", f"{d}/ca.pem")
    try:
        no_cert = grpc.ssl_channel_credentials(read(f"{d}/ca.pem"))
        check(check_call(server.address, no_cert) == grpc.StatusCode.UNAVAILABLE,
              "mTLS without client certificate rejected")
        with_cert = grpc.ssl_channel_credentials(read(f"{d}/ca.pem"), read(f"{d}/client.key"),
                                                 read(f"{d}/client.pem"))
        check(check_call(server.address, with_cert) == grpc.StatusCode.NOT_FOUND,
              "mTLS with client certificate works")
        # Tenants by certificate: alice's job is NOT_FOUND for bob, and not in his list.
        def creds(who):
            return grpc.ssl_channel_credentials(read(f"{d}/ca.pem"), read(f"{d}/{who}.key"),
                                                read(f"{d}/{who}.pem"))
        with open(GEOMETRY, "rb") as f:
            geometry = f.read()
        with open(MESH, "rb") as f:
            mesh = f.read()
        with grpc.secure_channel(server.address, creds("alice")) as ch:
            stub = service_pb2_grpc.SmoothingServiceStub(ch)
            uploads = [service_pb2.UploadPart(spec=service_pb2.UploadSpec(label="alice")),
                       service_pb2.UploadPart(geometry={"file_bytes": geometry, "format": 1}),
                       service_pb2.UploadPart(mesh={"file_bytes": mesh, "format": 1})]
            job = stub.SubmitJob((service_pb2.SubmitJobRequest(upload=u) for u in uploads),
                                 timeout=60).job
            seen = [j.name for j in stub.ListJobs(service_pb2.ListJobsRequest(), timeout=10).jobs]
            check(job.name in seen, "mTLS tenant alice lists her job")
        with grpc.secure_channel(server.address, creds("bob")) as ch:
            stub = service_pb2_grpc.SmoothingServiceStub(ch)
            try:
                stub.GetJob(service_pb2.GetJobRequest(name=job.name), timeout=10)
                code = grpc.StatusCode.OK
            except grpc.RpcError as e:
                code = e.code()
            check(code == grpc.StatusCode.NOT_FOUND, "mTLS tenant bob: alice's job is NOT_FOUND")
            listed = stub.ListJobs(service_pb2.ListJobsRequest(), timeout=10).jobs
            check(len(listed) == 0, "mTLS tenant bob lists no job")
    finally:
        server.stop()


def rss_bytes(pid):
    """VmRSS of process `pid` in bytes, from /proc/PID/status."""
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                value, unit = line.split()[1:3]
                if unit != "kB":
                    raise RuntimeError(f"/proc/{pid}/status: unexpected VmRSS unit {unit}")
                return int(value) * 1024
    raise RuntimeError(f"/proc/{pid}/status has no VmRSS line")


class RssSampler:
    """Samples a process's VmRSS every `period` seconds in a thread; keeps the peak."""

    def __init__(self, pid, period=0.05):
        self.pid, self.period, self.peak, self.samples = pid, period, 0, 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run)

    def _run(self):
        while not self._stop.is_set():
            self.peak = max(self.peak, rss_bytes(self.pid))
            self.samples += 1
            self._stop.wait(self.period)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()


def load():
    server = Server("--threads", "2", "--max-queue", "4")
    clients, jobs_per_client = 32, 20
    counts = {"ok": 0, "exhausted": 0, "other": []}
    lock = threading.Lock()
    with open(GEOMETRY, "rb") as f:
        geometry = f.read()
    with open(MESH, "rb") as f:
        mesh = f.read()

    def requests():
        yield service_pb2.SmoothRequest(upload=service_pb2.UploadPart(spec=service_pb2.UploadSpec()))
        yield service_pb2.SmoothRequest(upload=service_pb2.UploadPart(
            geometry={"file_bytes": geometry, "format": 1}))
        yield service_pb2.SmoothRequest(upload=service_pb2.UploadPart(
            mesh={"file_bytes": mesh, "format": 1}))

    def client():
        with grpc.insecure_channel(server.address) as ch:
            stub = service_pb2_grpc.SmoothingServiceStub(ch)
            for _ in range(jobs_per_client):
                try:
                    report, result = None, 0
                    for response in stub.Smooth(requests(), timeout=120):
                        if response.event.HasField("report"):
                            report = response.event.report
                        if response.event.HasField("result"):
                            result += len(response.event.result.file_bytes)
                    with lock:
                        if report is not None and result > 0:
                            counts["ok"] += 1
                        else:
                            counts["other"].append("accepted job without report/result")
                except grpc.RpcError as e:
                    with lock:
                        if e.code() == grpc.StatusCode.RESOURCE_EXHAUSTED:
                            counts["exhausted"] += 1
                        else:
                            counts["other"].append(f"{e.code()}: {e.details()}")

    # Warm-up: a few jobs so allocator pools, thread stacks and gRPC buffers exist.
    with grpc.insecure_channel(server.address) as ch:
        stub = service_pb2_grpc.SmoothingServiceStub(ch)
        for _ in range(4):
            list(stub.Smooth(requests(), timeout=120))
    rss_warm = rss_bytes(server.proc.pid)
    sampler = RssSampler(server.proc.pid)
    sampler.__enter__()

    start = time.monotonic()
    threads = [threading.Thread(target=client) for _ in range(clients)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    elapsed = time.monotonic() - start
    total = clients * jobs_per_client
    print(f"load: {counts['ok']} completed, {counts['exhausted']} RESOURCE_EXHAUSTED, "
          f"{len(counts['other'])} other in {elapsed:.1f} s -> {counts['ok'] / elapsed:.1f} jobs/s "
          f"(--threads 2)")
    check(counts["ok"] + counts["exhausted"] == total and not counts["other"],
          f"load: every call accounted for ({counts['other'][:3]})")
    check(counts["ok"] > 0 and counts["exhausted"] > 0, "load: some accepted, excess refused")
    # Sequential throughput with --threads 2 (two clients, no refusals).
    seq = {"n": 0}

    def sequential():
        with grpc.insecure_channel(server.address) as ch:
            stub = service_pb2_grpc.SmoothingServiceStub(ch)
            for _ in range(20):
                list(stub.Smooth(requests(), timeout=120))
                with lock:
                    seq["n"] += 1
    start = time.monotonic()
    ts = [threading.Thread(target=sequential) for _ in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    elapsed = time.monotonic() - start
    print(f"throughput: {seq['n']} jobs in {elapsed:.2f} s -> {seq['n'] / elapsed:.1f} jobs/s "
          f"(smoke case, --threads 2, 2 clients)")
    sampler.__exit__(None, None, None)
    time.sleep(1.0)  # let handler threads wind down
    rss_after = rss_bytes(server.proc.pid)
    mib = 1 << 20
    print(f"rss: post-warm-up {rss_warm / mib:.1f} MiB, peak under load {sampler.peak / mib:.1f} "
          f"MiB ({sampler.samples} samples), after the run {rss_after / mib:.1f} MiB")
    check(sampler.samples > 0 and sampler.peak < RSS_PEAK_BOUND,
          f"load: server RSS peak {sampler.peak / mib:.1f} MiB < {RSS_PEAK_BOUND / mib:.0f} MiB")
    check(rss_after <= rss_warm + RSS_AFTER_MARGIN,
          f"load: server RSS after the run {rss_after / mib:.1f} MiB <= post-warm-up "
          f"{rss_warm / mib:.1f} + {RSS_AFTER_MARGIN / mib:.0f} MiB")
    check(server.stop() == 0, "server exits 0 after load")


{"basic": basic, "tls": tls, "load": load}[MODE]()
if FAILURES:
    print(f"{len(FAILURES)} check(s) failed: {FAILURES}")
    sys.exit(1)
print("all checks passed")
