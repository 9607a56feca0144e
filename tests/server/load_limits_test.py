#!/usr/bin/python3
"""The real shellsmooth-server under hostile and mixed load, on 127.0.0.1 with a free port.

usage: load_limits_test.py BUILD_DIR SOURCE_DIR {acceptance|mixed} [SECONDS]
  acceptance: the 20 MB continuation deck (1 GRID, 1 CQUAD4, 10^7 '+' lines) is answered with
      the error naming the element, in < 2 s and < 300 MB, by the CLI and by an upload; a
      100 MB valid mesh sent to a server started with --memory-budget 512MiB is refused
      RESOURCE_EXHAUSTED (TOO_LARGE, naming --memory-budget) before decoding, its RSS staying
      under the budget; the CLI exits 6 for it and 75 for a busy server.
  mixed: 64 clients for SECONDS (default 60) against --memory-budget 512MiB: good jobs (Smooth,
      and SubmitJob + WatchJob + GetResult), oversized uploads, malformed uploads, idle uploads,
      clients that never read a result, clients that cancel. The server's VmRSS is sampled every
      0.1 s and stays under the budget; every accepted job completes or fails with a reason;
      every call ends with the code its kind allows; the server never crashes and exits 0 on
      SIGTERM.
Exits 0 on success, 1 on a failed check.
"""

import os
import random
import resource
import signal
import subprocess
import sys
import tempfile
import threading
import time

BUILD, SOURCE, MODE = sys.argv[1], sys.argv[2], sys.argv[3]
SECONDS = float(sys.argv[4]) if len(sys.argv) > 4 else 60.0
sys.path[:0] = [os.path.join(BUILD, "python")]
import grpc  # noqa: E402
from shellsmooth.v1 import mesh_pb2, service_pb2, service_pb2_grpc  # noqa: E402
from script_checks import FAILURES, check, read  # noqa: E402

SERVER_BIN = os.path.join(BUILD, "bin", "shellsmooth-server")
CLI_BIN = os.path.join(BUILD, "bin", "shellsmooth")
DATA = os.path.join(SOURCE, "tests", "data")
MIB = 1 << 20
MSH, NASTRAN, VTU = 1, 2, 3


def rss_bytes(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    return 0


class Server:
    def __init__(self, *flags):
        self.proc = subprocess.Popen([SERVER_BIN, "--listen", "127.0.0.1:0", *flags],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        if not line.startswith("listening on"):
            raise RuntimeError("server did not start: " + line + self.proc.stderr.read())
        self.address = line.split()[-1]
        self.peak = 0
        self._stop = threading.Event()
        self._sampler = threading.Thread(target=self._sample, daemon=True)
        self._sampler.start()

    def _sample(self):
        while not self._stop.is_set() and self.proc.poll() is None:
            try:
                self.peak = max(self.peak, rss_bytes(self.proc.pid))
            except OSError:
                break
            time.sleep(0.1)

    def stop(self):
        self._stop.set()
        self.proc.send_signal(signal.SIGTERM)
        try:
            code = self.proc.wait(timeout=90)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            code = -1
        return code


def details(error):
    """(reason, limit) of the ErrorInfo detail of a grpc.RpcError, or ("", "")."""
    for key, value in (error.trailing_metadata() or ()):
        if key == "grpc-status-details-bin":
            status = service_pb2.RpcStatus.FromString(value)
            for d in status.details:
                if d.type_url.endswith("google.rpc.ErrorInfo"):
                    info = service_pb2.ErrorInfo.FromString(d.value)
                    return info.reason, info.metadata.get("limit", "")
    return "", ""


def parts(spec, geometry, mesh, mesh_format=MSH, chunk=MIB):
    if spec is not None:
        yield service_pb2.UploadPart(spec=spec)
    for role, data, fmt in (("geometry", geometry, MSH), ("mesh", mesh, mesh_format)):
        for offset in range(0, len(data), chunk):
            c = mesh_pb2.DataChunk(file_bytes=data[offset:offset + chunk])
            if offset == 0:
                c.format = fmt
            yield service_pb2.UploadPart(**{role: c})


def grid_mesh(target_bytes):
    """An ASCII MSH quad grid of about `target_bytes` bytes (valid, on surface 1)."""
    n = int((target_bytes / 75.0) ** 0.5) + 2
    out = ["$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 1 0\n1 0 0 0 1 1 0 0 0\n"
           "$EndEntities\n"]
    nodes, quads = n * n, (n - 1) * (n - 1)
    out.append(f"$Nodes\n1 {nodes} 1 {nodes}\n2 1 0 {nodes}\n")
    out.append("".join(f"{i}\n" for i in range(1, nodes + 1)))
    out.append("".join(f"{0.123456789 * i:.12g} {0.987654321 * j:.12g} 0\n"
                       for j in range(n) for i in range(n)))
    out.append(f"$EndNodes\n$Elements\n1 {quads} 1 {quads}\n2 1 3 {quads}\n")
    rows = []
    tag = 1
    for j in range(n - 1):
        for i in range(n - 1):
            a = j * n + i + 1
            rows.append(f"{tag} {a} {a + 1} {a + n + 1} {a + n}\n")
            tag += 1
    out.append("".join(rows))
    out.append("$EndElements\n")
    return "".join(out).encode()


def flood_deck():
    return b"BEGIN BULK\nGRID,1,,0.,0.,0.\nCQUAD4,1,1,1,2,3,4\n" + b"+\n" * 10000000 + b"ENDDATA\n"


def run_cli(*args):
    """(exit code, stderr, seconds, max RSS of the child in bytes)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    start = time.monotonic()
    r = subprocess.run([CLI_BIN, *args], capture_output=True, text=True, timeout=600)
    seconds = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return r.returncode, r.stderr, seconds, max(before, after) * 1024


def acceptance():
    tmp = tempfile.mkdtemp()
    sample = os.path.join(DATA, "smoke_bent_strip")
    geometry = read(os.path.join(sample, "geometry.msh.gz"))
    deck_path = os.path.join(tmp, "flood.bdf")
    with open(deck_path, "wb") as f:
        f.write(flood_deck())
    code, err, seconds, rss = run_cli("quality", deck_path)
    check(code == 3 and "CQUAD4 1 references undefined GRID 2" in err,
          f"CLI: the 20 MB continuation deck exits 3 naming the element ({err.strip()})")
    check(seconds < 2.0, f"CLI: answered in {seconds:.2f} s < 2 s")
    check(rss < 300 * MIB, f"CLI: max RSS {rss / MIB:.0f} MiB < 300 MiB")

    server = Server("--memory-budget", "512MiB", "--threads", "2")
    try:
        deck = read(deck_path)
        with grpc.insecure_channel(server.address) as ch:
            stub = service_pb2_grpc.SmoothingServiceStub(ch)
            start = time.monotonic()
            try:
                stub.EvaluateQuality(
                    (service_pb2.EvaluateQualityRequest(upload=p)
                     for p in parts(None, b"", deck, NASTRAN)), timeout=60)
                code, message = grpc.StatusCode.OK, ""
            except grpc.RpcError as e:
                code, message = e.code(), e.details()
            seconds = time.monotonic() - start
            # The server reads a Nastran upload as a whole deck (core/deck): its reader stops
            # at the card's ninth line.
            check(code == grpc.StatusCode.INVALID_ARGUMENT and
                  "mesh upload:" in message and "CQUAD4 1" in message,
                  f"upload: the 20 MB deck is INVALID_ARGUMENT naming the line and element "
                  f"({message})")
            check(seconds < 2.0, f"upload: answered in {seconds:.2f} s < 2 s")
            check(server.peak < 300 * MIB, f"upload: server RSS peak {server.peak / MIB:.0f} MiB < 300 MiB")

            big = grid_mesh(100 * MIB)
            print(f"100 MB mesh: {len(big)} bytes")
            spec = service_pb2.UploadSpec(label="big")
            start = time.monotonic()
            try:
                stub.SubmitJob((service_pb2.SubmitJobRequest(upload=p)
                                for p in parts(spec, geometry, big)), timeout=300)
                code, message, reason, limit = grpc.StatusCode.OK, "", "", ""
            except grpc.RpcError as e:
                code, message = e.code(), e.details()
                reason, limit = details(e)
            seconds = time.monotonic() - start
            # With the defaults the upload limit (a quarter of what may be reserved) stops it
            # while it streams; with a larger upload limit the decoding estimate does (the
            # in-process test server_limits_test covers that path).
            check(code == grpc.StatusCode.RESOURCE_EXHAUSTED and reason == "TOO_LARGE" and
                  limit in ("--memory-budget", "--max-upload-bytes"),
                  f"100 MB upload into --memory-budget 512MiB: RESOURCE_EXHAUSTED TOO_LARGE "
                  f"before decoding in {seconds:.1f} s ({message})")
            check(server.peak < 512 * MIB,
                  f"server RSS peak {server.peak / MIB:.0f} MiB < the 512 MiB budget")
        # The same with an upload limit above it: the decoding estimate refuses it.
        server.stop()
        server = Server("--memory-budget", "512MiB", "--max-upload-bytes", "200MiB")
        with grpc.insecure_channel(server.address) as ch:
            stub = service_pb2_grpc.SmoothingServiceStub(ch)
            try:
                stub.SubmitJob((service_pb2.SubmitJobRequest(upload=p)
                                for p in parts(spec, geometry, big)), timeout=300)
                code, message, reason, limit = grpc.StatusCode.OK, "", "", ""
            except grpc.RpcError as e:
                code, message = e.code(), e.details()
                reason, limit = details(e)
            check(code == grpc.StatusCode.RESOURCE_EXHAUSTED and reason == "TOO_LARGE" and
                  limit == "--memory-budget" and "decoding the mesh upload" in message,
                  f"with --max-upload-bytes 200MiB: TOO_LARGE naming --memory-budget before "
                  f"decoding ({message})")
            check(server.peak < 512 * MIB,
                  f"server RSS peak {server.peak / MIB:.0f} MiB < the 512 MiB budget")
            # The server keeps serving.
            mesh = read(os.path.join(sample, "mesh.msh.gz"))
            report = stub.EvaluateQuality((service_pb2.EvaluateQualityRequest(upload=p)
                                           for p in parts(None, geometry, mesh)), timeout=60)
            check(report.report.elements > 0, "still serving")
        big_path = os.path.join(tmp, "big.msh")
        with open(big_path, "wb") as f:
            f.write(big)
        code, err, _, _ = run_cli("submit", "--server", server.address, "--geometry",
                                  os.path.join(sample, "geometry.msh.gz"), "--mesh", big_path)
        check(code == 6, f"CLI submit of the 100 MB mesh exits 6 (too large): {code} {err.strip()}")
    finally:
        check(server.stop() == 0, "server exits 0 on SIGTERM")

    # Busy: one worker, no queue, a long job holding it.
    casting = os.path.join(DATA, "casting_ribs_large")
    server = Server("--threads", "1", "--max-queue", "0")
    try:
        args = ["submit", "--server", server.address, "--geometry",
                os.path.join(casting, "geometry.msh.gz"), "--mesh",
                os.path.join(casting, "mesh.msh.gz")]
        first = run_cli(*args, "--options-json",
                        '{"stage": "STAGE_BOTH", "scheme": "SCHEME_LOCAL", "iterations": 30, '
                        '"convergence": 1e-9}')
        check(first[0] == 0, f"first submit accepted: {first[1].strip()}")
        busy = run_cli(*args)
        check(busy[0] == 75 and "--max-queue" in busy[1],
              f"CLI submit to a busy server exits 75 (retry): {busy[0]} {busy[1].strip()}")
    finally:
        server.stop()


def mixed():
    budget = 512 * MIB
    server = Server("--memory-budget", "512MiB", "--threads", "2", "--max-queue", "8",
                    "--decode-threads", "2", "--upload-idle-timeout", "2",
                    "--write-timeout", "2", "--max-job-seconds", "60",
                    "--max-concurrent-calls", "48", "--max-upload-bytes", "64MiB")
    sample = os.path.join(DATA, "smoke_bent_strip")
    geometry = read(os.path.join(sample, "geometry.msh.gz"))
    mesh = read(os.path.join(sample, "mesh.msh.gz"))
    linkrods = os.path.join(DATA, "linkrods_fillets")
    big_geometry = read(os.path.join(linkrods, "geometry.msh.gz"))
    big_mesh = read(os.path.join(linkrods, "mesh.msh.gz"))
    oversized = os.urandom(1 << 16) * (80 * 16)  # 80 MiB > --max-upload-bytes
    malformed = b"$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 5 1 5\n2 1 0 5\n1\n2\n"
    lock = threading.Lock()
    stats = {}
    bad = []
    accepted = []  # job names accepted by SubmitJob
    stop_at = time.monotonic() + SECONDS
    retained = {}

    def count(kind, outcome):
        with lock:
            stats.setdefault(kind, {}).setdefault(outcome, 0)
            stats[kind][outcome] += 1

    def expect(kind, error, allowed):
        code = error.code() if error is not None else grpc.StatusCode.OK
        count(kind, code.name)
        if code not in allowed:
            with lock:
                bad.append(f"{kind}: {code.name}: {error.details() if error else ''}")
        if code == grpc.StatusCode.RESOURCE_EXHAUSTED:
            reason, limit = details(error)
            if reason not in ("SERVER_BUSY", "TOO_LARGE") or not limit:
                with lock:
                    bad.append(f"{kind}: RESOURCE_EXHAUSTED without details: {error.details()}")

    busy = {grpc.StatusCode.RESOURCE_EXHAUSTED}

    def good_smooth(stub):
        spec = service_pb2.UploadSpec(label="good")
        try:
            report, result = None, 0
            for r in stub.Smooth((service_pb2.SmoothRequest(upload=p)
                                  for p in parts(spec, geometry, mesh)), timeout=120):
                if r.event.HasField("report"):
                    report = r.event.report
                if r.event.HasField("result"):
                    result += len(r.event.result.file_bytes)
            if report is None or result == 0:
                with lock:
                    bad.append("good Smooth without report or result")
            expect("good_smooth", None, {grpc.StatusCode.OK})
        except grpc.RpcError as e:
            expect("good_smooth", e, {grpc.StatusCode.OK} | busy)

    def good_job(stub):
        spec = service_pb2.UploadSpec(label="job")
        heavy = random.random() < 0.3
        g, m = (big_geometry, big_mesh) if heavy else (geometry, mesh)
        try:
            response = stub.SubmitJob((service_pb2.SubmitJobRequest(upload=p)
                                       for p in parts(spec, g, m)), timeout=120)
        except grpc.RpcError as e:
            expect("good_job", e, busy)
            return
        name = response.job.name
        with lock:
            accepted.append(name)
        try:
            for _ in stub.WatchJob(service_pb2.WatchJobRequest(name=name), timeout=180):
                pass
            result = 0
            for r in stub.GetResult(service_pb2.GetResultRequest(name=name), timeout=120):
                if r.event.HasField("result"):
                    result += len(r.event.result.file_bytes)
            if result == 0:
                with lock:
                    bad.append(f"job {name} succeeded without a result")
            with lock:
                retained[name] = True
            expect("good_job", None, {grpc.StatusCode.OK})
        except grpc.RpcError as e:
            # A job may fail with a reason (deadline, memory) or be busy to watch.
            expect("good_job", e, busy | {grpc.StatusCode.DEADLINE_EXCEEDED,
                                          grpc.StatusCode.NOT_FOUND})

    def oversized_upload(stub):
        spec = service_pb2.UploadSpec(label="oversized")
        try:
            stub.SubmitJob((service_pb2.SubmitJobRequest(upload=p)
                            for p in parts(spec, geometry, oversized)), timeout=120)
            expect("oversized", None, set())
        except grpc.RpcError as e:
            expect("oversized", e, busy)

    def malformed_upload(stub):
        spec = service_pb2.UploadSpec(label="malformed")
        try:
            stub.SubmitJob((service_pb2.SubmitJobRequest(upload=p)
                            for p in parts(spec, geometry, malformed)), timeout=60)
            expect("malformed", None, set())
        except grpc.RpcError as e:
            expect("malformed", e, {grpc.StatusCode.INVALID_ARGUMENT} | busy)

    def idle_upload(stub):
        def requests():
            yield service_pb2.SmoothRequest(upload=service_pb2.UploadPart(
                spec=service_pb2.UploadSpec(label="idle")))
            time.sleep(10)  # the server's idle timeout is 2 s
        try:
            for _ in stub.Smooth(requests(), timeout=30):
                pass
            expect("idle", None, set())
        except grpc.RpcError as e:
            expect("idle", e, {grpc.StatusCode.DEADLINE_EXCEEDED} | busy)

    def never_reading(stub):
        with lock:
            names = list(retained)
        if not names:
            good_job(stub)
            return
        call = stub.GetResult(service_pb2.GetResultRequest(name=random.choice(names)),
                              timeout=30)
        try:
            next(call)  # the report; then nothing more is read
            time.sleep(5)
            for _ in call:
                pass
            expect("never_reading", None, {grpc.StatusCode.OK})
        except grpc.RpcError as e:
            expect("never_reading", e, {grpc.StatusCode.DEADLINE_EXCEEDED,
                                        grpc.StatusCode.NOT_FOUND,
                                        grpc.StatusCode.OK} | busy)
        except StopIteration:
            expect("never_reading", None, {grpc.StatusCode.OK})

    def cancelling(stub):
        spec = service_pb2.UploadSpec(label="cancel")
        if random.random() < 0.5:
            call = stub.Smooth((service_pb2.SmoothRequest(upload=p)
                                for p in parts(spec, big_geometry, big_mesh)), timeout=120)
            try:
                for _ in call:
                    call.cancel()
                    break
                count("cancelling", "CANCELLED")
            except grpc.RpcError as e:
                expect("cancelling", e, {grpc.StatusCode.CANCELLED} | busy)
            return
        try:
            response = stub.SubmitJob((service_pb2.SubmitJobRequest(upload=p)
                                       for p in parts(spec, big_geometry, big_mesh)), timeout=120)
        except grpc.RpcError as e:
            expect("cancelling", e, busy)
            return
        with lock:
            accepted.append(response.job.name)
        time.sleep(random.random())
        stub.CancelJob(service_pb2.CancelJobRequest(name=response.job.name), timeout=30)
        count("cancelling", "OK")

    behaviours = [good_smooth, good_job, oversized_upload, malformed_upload, idle_upload,
                  never_reading, cancelling, good_job]

    def client(index):
        options = [("grpc.http2.bdp_probe", 0), ("grpc.http2.lookahead_bytes", 65536),
                   ("grpc.max_receive_message_length", 8 * MIB)]
        with grpc.insecure_channel(server.address, options=options) as ch:
            stub = service_pb2_grpc.SmoothingServiceStub(ch)
            behaviour = behaviours[index % len(behaviours)]
            while time.monotonic() < stop_at:
                try:
                    behaviour(stub)
                except Exception as e:  # noqa: BLE001 - recorded as a failure
                    with lock:
                        bad.append(f"{behaviour.__name__}: client exception {e!r}")
                time.sleep(random.random() * 0.2)

    start = time.monotonic()
    threads = [threading.Thread(target=client, args=(i,)) for i in range(64)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    elapsed = time.monotonic() - start
    alive = server.proc.poll() is None
    check(alive, "the server is alive after the load")
    # Every accepted job completes or fails with a reason.
    unfinished, unexplained, states = [], [], {}
    with grpc.insecure_channel(server.address) as ch:
        stub = service_pb2_grpc.SmoothingServiceStub(ch)
        deadline = time.monotonic() + 120
        for name in accepted:
            job = None
            while True:
                try:
                    job = stub.GetJob(service_pb2.GetJobRequest(name=name), timeout=30).job
                except grpc.RpcError as e:
                    if e.code() == grpc.StatusCode.NOT_FOUND:  # dropped for the result budget
                        states["DROPPED"] = states.get("DROPPED", 0) + 1
                        job = None
                        break
                    raise
                if job.done or time.monotonic() > deadline:
                    break
                time.sleep(0.2)
            if job is None:
                continue
            if not job.done:
                unfinished.append(name)
                continue
            state = service_pb2.JobState.Name(job.state)
            states[state] = states.get(state, 0) + 1
            if job.state != service_pb2.JOB_STATE_SUCCEEDED and not job.error_message:
                unexplained.append(name)
    print(f"mixed load: {elapsed:.0f} s, 64 clients, {len(accepted)} jobs accepted, states "
          f"{states}")
    for kind in sorted(stats):
        print(f"  {kind}: {stats[kind]}")
    print(f"  server RSS peak {server.peak / MIB:.0f} MiB (budget {budget / MIB:.0f} MiB)")
    check(elapsed >= min(SECONDS, 60) - 1, f"ran {elapsed:.0f} s")
    check(not bad, f"every call ended with an allowed code ({len(bad)} not): {bad[:5]}")
    check(not unfinished, f"every accepted job finished ({len(unfinished)} not)")
    check(not unexplained, f"every failed job says why ({len(unexplained)} not)")
    check(server.peak < budget, f"RSS peak {server.peak / MIB:.0f} MiB < budget 512 MiB")
    for kind in ("good_smooth", "good_job", "oversized", "malformed", "idle", "cancelling"):
        check(kind in stats, f"{kind} clients ran")
    check(stats.get("idle", {}).get("DEADLINE_EXCEEDED", 0) > 0, "idle uploads were cut")
    check(stats.get("good_smooth", {}).get("OK", 0) + stats.get("good_job", {}).get("OK", 0) > 0,
          "good jobs completed")
    check(server.stop() == 0, "server exits 0 on SIGTERM")


if __name__ == "__main__":
    {"acceptance": acceptance, "mixed": mixed}[MODE]()
    print(f"{'all checks passed' if not FAILURES else str(len(FAILURES)) + ' checks failed'}")
    sys.exit(1 if FAILURES else 0)
