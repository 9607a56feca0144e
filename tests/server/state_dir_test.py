#!/usr/bin/python3
"""The state directory and the drain on the real shellsmooth-server binary (127.0.0.1, free
port). Results are compared byte for byte with the same job run in-process by the CLI
(`shellsmooth smooth`).

usage: state_dir_test.py BUILD_DIR SOURCE_DIR {crash|drain|corrupt}
  crash:   --state-dir D --threads 1; 6 jobs accepted; SIGKILL while one runs and four wait;
           restarted on D every job completes under its name and each result is byte-identical
           to the in-process run; new names differ from the old ones.
  drain:   SIGTERM while a job runs and another waits: health NOT_SERVING, a new job is refused
           UNAVAILABLE, the running job finishes within --grace-period, the process exits 0
           and every stderr line is a JSON log event (server_started … server_stopped);
           after a restart on D the finished result is served and the waiting job runs.
  corrupt: a stored result with a flipped byte is never served: the job runs again; a stored
           input with a flipped byte makes the job fail with a reason naming the file.
Exits 0 on success, 1 on a failed check.
"""

import json
import os
import signal
import subprocess
import sys
import tempfile
import time

BUILD, SOURCE, MODE = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path[:0] = [os.path.join(BUILD, "python"), os.path.join(SOURCE, "client", "python")]
import grpc  # noqa: E402
from shellsmooth.v1 import mesh_pb2, service_pb2, service_pb2_grpc, smoothing_pb2  # noqa: E402
from script_checks import FAILURES, check, read  # noqa: E402

SERVER_BIN = os.path.join(BUILD, "bin", "shellsmooth-server")
CLI_BIN = os.path.join(BUILD, "bin", "shellsmooth")
CASE = os.path.join(SOURCE, "tests", "data", "linkrods_fillets")
GEOMETRY, MESH = os.path.join(CASE, "geometry.msh.gz"), os.path.join(CASE, "mesh.msh.gz")
MSH = mesh_pb2.FILE_FORMAT_MSH
# The jobs: distinct options (each a distinct result, checked) so that a result given to the
# wrong job would show. The convergence test is off, so every iteration runs: the job with
# SLOW iterations takes seconds, long enough for the others to be uploaded while it runs.
SLOW = 80
ITERATIONS = [2, SLOW, 3, 4, 5, 6]
CONVERGENCE = 1e-9


class Server:
    def __init__(self, state_dir, *flags):
        self.proc = subprocess.Popen(
            [SERVER_BIN, "--listen", "127.0.0.1:0", "--state-dir", state_dir, *flags],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        if not line.startswith("listening on"):
            raise RuntimeError("server did not start: " + line + self.proc.stderr.read())
        self.address = line.split()[-1]
        self.channel = grpc.insecure_channel(self.address)
        self.stub = service_pb2_grpc.SmoothingServiceStub(self.channel)
        # grpc.health.v1.Health/Check with hand-coded messages: the request is empty, the
        # response's field 1 is the status (1 SERVING, 2 NOT_SERVING).
        self.health = self.channel.unary_unary("/grpc.health.v1.Health/Check",
                                               request_serializer=lambda _: b"",
                                               response_deserializer=lambda b: b)

    def kill(self):
        self.channel.close()
        self.proc.kill()
        self.proc.wait(timeout=30)

    def stderr(self):
        return self.proc.stderr.read()


def parts(iterations):
    spec = service_pb2.UploadSpec(label=f"it{iterations}",
                                  options=smoothing_pb2.SmoothOptions(iterations=iterations,
                                                                      convergence=CONVERGENCE))
    yield service_pb2.SubmitJobRequest(upload=service_pb2.UploadPart(spec=spec))
    for role, path in (("geometry", GEOMETRY), ("mesh", MESH)):
        chunk = mesh_pb2.DataChunk(file_bytes=read(path), format=MSH)
        yield service_pb2.SubmitJobRequest(upload=service_pb2.UploadPart(**{role: chunk}))


def submit(server, iterations):
    return server.stub.SubmitJob(parts(iterations), timeout=60).job.name


def state(server, name):
    return server.stub.GetJob(service_pb2.GetJobRequest(name=name), timeout=10).job


def wait_state(server, name, states, timeout):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        job = state(server, name)
        if job.state in states:
            return job
        time.sleep(0.02)
    return state(server, name)


def wait_done(server, name, timeout=300):
    return wait_state(server, name, {service_pb2.JOB_STATE_SUCCEEDED, service_pb2.JOB_STATE_FAILED,
                                     service_pb2.JOB_STATE_CANCELLED}, timeout)


def result(server, name):
    data = bytearray()
    for r in server.stub.GetResult(service_pb2.GetResultRequest(name=name), timeout=60):
        if r.event.HasField("result"):
            data += r.event.result.file_bytes
    return bytes(data)


REFERENCE = {}


def reference(iterations, tmp):
    """The same job run in-process by the CLI: the smoothed mesh file bytes."""
    if iterations not in REFERENCE:
        out = os.path.join(tmp, f"ref{iterations}.msh")
        r = subprocess.run([CLI_BIN, "smooth", "--geometry", GEOMETRY, "--mesh", MESH, "-o", out,
                            "--iterations", str(iterations), "--convergence", str(CONVERGENCE), "-q"],
                           capture_output=True, text=True, timeout=600)
        if r.returncode != 0:
            raise RuntimeError("in-process smooth failed: " + r.stderr)
        REFERENCE[iterations] = read(out)
    return REFERENCE[iterations]


NOT_SERVING = b"\x08\x02"  # HealthCheckResponse{status: NOT_SERVING}
STATE_NAMES = {v: k for k, v in service_pb2.JobState.items()}


def crash(tmp):
    state_dir = os.path.join(tmp, "state")
    server = Server(state_dir, "--threads", "1", "--instance-id", "first")
    names = [submit(server, ITERATIONS[0])]
    first = wait_done(server, names[0])
    check(first.state == service_pb2.JOB_STATE_SUCCEEDED, "first job succeeded before the crash")
    names += [submit(server, it) for it in ITERATIONS[1:]]
    running = wait_state(server, names[1], {service_pb2.JOB_STATE_RUNNING}, 60)
    states = [state(server, n).state for n in names]
    server.kill()
    check(running.state == service_pb2.JOB_STATE_RUNNING, "second job running at the kill")
    check(states == [service_pb2.JOB_STATE_SUCCEEDED, service_pb2.JOB_STATE_RUNNING]
          + [service_pb2.JOB_STATE_QUEUED] * 4,
          "at SIGKILL: one done, one running, four waiting: " + str([STATE_NAMES[s] for s in states]))
    server = Server(state_dir, "--threads", "1", "--instance-id", "second")
    try:
        listed = server.stub.ListJobs(service_pb2.ListJobsRequest(), timeout=10).jobs
        check([j.name for j in listed] == names, "after the restart ListJobs has the 6 jobs in order")
        for name, iterations in zip(names, ITERATIONS):
            job = wait_done(server, name)
            check(job.state == service_pb2.JOB_STATE_SUCCEEDED,
                  f"{name} ({iterations} iterations) succeeded after the restart: "
                  f"{STATE_NAMES[job.state]} {job.error_message}")
            check(job.label == f"it{iterations}", f"{name} keeps its label")
            got = result(server, name)
            check(got == reference(iterations, tmp),
                  f"{name}: result after the restart byte-identical to the in-process run "
                  f"({len(got)} bytes)")
        refs = [reference(it, tmp) for it in ITERATIONS]
        check(len(set(refs)) == len(refs), "the six in-process results are pairwise distinct")
        new = submit(server, 3)
        check(new not in names and new.startswith("jobs/second-"), "a new job gets a new name")
    finally:
        server.kill()


def drain(tmp):
    state_dir = os.path.join(tmp, "state")
    grace = 120
    server = Server(state_dir, "--threads", "1", "--grace-period", str(grace))
    names = [submit(server, ITERATIONS[1]), submit(server, ITERATIONS[2])]
    wait_state(server, names[0], {service_pb2.JOB_STATE_RUNNING}, 60)
    start = time.monotonic()
    server.proc.send_signal(signal.SIGTERM)
    # Health turns NOT_SERVING and new jobs are refused UNAVAILABLE while the job drains.
    serving, refused = None, None
    end = time.monotonic() + 10
    while time.monotonic() < end and (serving is None or refused is None):
        try:
            if server.health(None, timeout=5) == NOT_SERVING:
                serving = NOT_SERVING
        except grpc.RpcError:
            pass
        try:
            submit(server, 3)
        except grpc.RpcError as e:
            if e.code() == grpc.StatusCode.UNAVAILABLE:
                refused = e.code()
        time.sleep(0.05)
    check(serving == NOT_SERVING, "draining: health NOT_SERVING")
    check(refused == grpc.StatusCode.UNAVAILABLE, "draining: new job refused UNAVAILABLE")
    code = server.proc.wait(timeout=grace + 60)
    took = time.monotonic() - start
    log = server.stderr()
    check(code == 0, f"exit code 0 after SIGTERM (got {code})")
    check(took < grace, f"drained in {took:.1f} s, within the grace of {grace} s")
    check("all running jobs finished" in log, "the running job finished during the drain")
    # Operators' log collectors read stderr as one JSON object per line, start to stop.
    events = []
    for line in log.splitlines():
        try:
            record = json.loads(line)
            events.append(record["event"])
            check("ts" in record, f"log line has ts: {line}")
        except (ValueError, KeyError):
            check(False, f"stderr line is a JSON log event: {line!r}")
    for event in ("server_started", "job_accepted", "job_finished", "drain_started",
                  "drain_finished", "server_stopped"):
        check(event in events, f"the log has {event}: {events}")
    check(events and events[-1] == "server_stopped", "server_stopped is the last line")
    server = Server(state_dir, "--threads", "1")
    try:
        job = state(server, names[0])
        check(job.state == service_pb2.JOB_STATE_SUCCEEDED,
              "after the restart the drained job is SUCCEEDED (not run again)")
        check(result(server, names[0]) == reference(ITERATIONS[1], tmp),
              "its result is fetchable and byte-identical to the in-process run")
        job = wait_done(server, names[1])
        check(job.state == service_pb2.JOB_STATE_SUCCEEDED,
              "the job that waited during the drain ran after the restart")
        check(result(server, names[1]) == reference(ITERATIONS[2], tmp),
              "its result is byte-identical to the in-process run")
    finally:
        server.kill()


def flip_byte(path):
    data = bytearray(read(path))
    data[len(data) // 2] ^= 0x01
    with open(path, "wb") as f:
        f.write(data)


def corrupt(tmp):
    state_dir = os.path.join(tmp, "state")
    server = Server(state_dir, "--threads", "1")
    names = [submit(server, ITERATIONS[0]), submit(server, ITERATIONS[1])]
    for n in names:
        wait_done(server, n)
    server.kill()
    jobs = os.path.join(state_dir, "jobs")
    ids = [n.split("/", 1)[1] for n in names]
    flip_byte(os.path.join(jobs, ids[0] + ".outcome"))
    flip_byte(os.path.join(jobs, ids[1] + ".input"))
    os.remove(os.path.join(jobs, ids[1] + ".outcome"))
    server = Server(state_dir, "--threads", "1")
    try:
        job = wait_done(server, names[0])
        check(job.state == service_pb2.JOB_STATE_SUCCEEDED and
              result(server, names[0]) == reference(ITERATIONS[0], tmp),
              "corrupt stored result: not served, the job ran again to the in-process result")
        job = wait_done(server, names[1])
        check(job.state == service_pb2.JOB_STATE_FAILED and "checksum" in job.error_message
              and ids[1] + ".input" in job.error_message,
              "corrupt stored input: the job fails naming the file: " + job.error_message)
    finally:
        server.kill()
    log = server.stderr()
    check("checksum mismatch" in log and ids[0] + ".outcome" in log,
          "the corrupt result is logged with its file")


def main():
    tmp = tempfile.mkdtemp(prefix="shellsmooth-state-")
    {"crash": crash, "drain": drain, "corrupt": corrupt}[MODE](tmp)
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
