#!/usr/bin/python3
"""The --metrics-listen endpoint of the real shellsmooth-server (127.0.0.1, free ports): the
counters move with the load and agree with the jobs the server lists.

usage: metrics_test.py BUILD_DIR SOURCE_DIR
Exits 0 on success, 1 on a failed check.
"""

import json
import os
import re
import subprocess
import sys
import time
import urllib.error
import urllib.request

BUILD, SOURCE = sys.argv[1], sys.argv[2]
sys.path[:0] = [os.path.join(BUILD, "python"), os.path.join(SOURCE, "client", "python")]
import grpc  # noqa: E402
from shellsmooth.v1 import mesh_pb2, service_pb2, service_pb2_grpc  # noqa: E402
from script_checks import FAILURES, check, read  # noqa: E402

SERVER_BIN = os.path.join(BUILD, "bin", "shellsmooth-server")
CASE = os.path.join(SOURCE, "tests", "data", "smoke_bent_strip")
GEOMETRY, MESH = os.path.join(CASE, "geometry.msh.gz"), os.path.join(CASE, "mesh.msh.gz")
MSH = mesh_pb2.FILE_FORMAT_MSH
JOBS = 3


def parts(mesh_bytes):
    yield service_pb2.SubmitJobRequest(upload=service_pb2.UploadPart(
        spec=service_pb2.UploadSpec(label="metrics")))
    for role, data in (("geometry", read(GEOMETRY)), ("mesh", mesh_bytes)):
        chunk = mesh_pb2.DataChunk(file_bytes=data, format=MSH)
        yield service_pb2.SubmitJobRequest(upload=service_pb2.UploadPart(**{role: chunk}))


def scrape(address):
    """{'name{labels}': value} of every sample on the page."""
    with urllib.request.urlopen(f"http://{address}/metrics", timeout=10) as r:
        check(r.headers["Content-Type"].startswith("text/plain; version=0.0.4"),
              "metrics content type is the Prometheus text format")
        text = r.read().decode()
    samples = {}
    for line in text.splitlines():
        if not line or line.startswith("#"):
            continue
        m = re.fullmatch(r"(\S+) (\S+)", line)
        if m is None:
            check(False, f"sample line parses: {line}")
        else:
            samples[m.group(1)] = float(m.group(2))
    return samples


def http_status(url, method="GET"):
    try:
        with urllib.request.urlopen(urllib.request.Request(url, method=method), timeout=10) as r:
            return r.status
    except urllib.error.HTTPError as e:
        return e.code


def main():
    proc = subprocess.Popen([SERVER_BIN, "--listen", "127.0.0.1:0", "--threads", "1",
                             "--metrics-listen", "127.0.0.1:0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        first, second = proc.stdout.readline(), proc.stdout.readline()
        check(first.startswith("metrics on 127.0.0.1:"), "metrics endpoint on loopback: " + first)
        check(second.startswith("listening on"), "gRPC listening: " + second)
        metrics, address = first.split()[-1], second.split()[-1]
        before = scrape(metrics)
        check(before.get('shellsmooth_jobs_finished_total{state="succeeded"}') == 0,
              "no job finished at start")
        channel = grpc.insecure_channel(address)
        stub = service_pb2_grpc.SmoothingServiceStub(channel)
        names = [stub.SubmitJob(parts(read(MESH)), timeout=60).job.name for _ in range(JOBS)]
        try:
            stub.SubmitJob(parts(b"$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\ngarbage\n"),
                           timeout=60)
            check(False, "malformed mesh refused")
        except grpc.RpcError as e:
            check(e.code() == grpc.StatusCode.INVALID_ARGUMENT, "malformed mesh INVALID_ARGUMENT")
        end = time.monotonic() + 120
        while time.monotonic() < end:
            jobs = stub.ListJobs(service_pb2.ListJobsRequest(), timeout=10).jobs
            if all(j.done for j in jobs):
                break
            time.sleep(0.05)
        jobs = stub.ListJobs(service_pb2.ListJobsRequest(), timeout=10).jobs
        succeeded = sum(j.state == service_pb2.JOB_STATE_SUCCEEDED for j in jobs)
        check([j.name for j in jobs] == names and succeeded == JOBS,
              f"{JOBS} jobs listed and succeeded")
        after = scrape(metrics)
        check(after.get('shellsmooth_jobs{state="succeeded"}') == succeeded,
              "jobs gauge by state agrees with ListJobs")
        check(after.get('shellsmooth_jobs{state="queued"}') == 0 and
              after.get('shellsmooth_jobs{state="running"}') == 0, "none queued or running")
        check(after.get('shellsmooth_jobs_finished_total{state="succeeded"}') == JOBS,
              "finished counter moved by the jobs run")
        check(after.get("shellsmooth_jobs_started_total") == JOBS, "started counter")
        check(after.get("shellsmooth_job_duration_seconds_count") == JOBS and
              after.get('shellsmooth_job_duration_seconds_bucket{le="+Inf"}') == JOBS and
              after.get("shellsmooth_job_duration_seconds_sum", 0) > 0,
              "job duration histogram counts each job")
        check(after.get("shellsmooth_job_queue_wait_seconds_count") == JOBS,
              "queue wait histogram counts each job")
        check(after.get('shellsmooth_rejected_calls_total{code="INVALID_ARGUMENT",reason="error"}',
                        0) >= 1, "the malformed upload is counted as rejected")
        hits = after.get('shellsmooth_geometry_cache_events_total{event="hit"}', 0)
        misses = after.get('shellsmooth_geometry_cache_events_total{event="miss"}', 0)
        inserted = after.get('shellsmooth_geometry_cache_events_total{event="insertion"}', 0)
        # Each job looks its geometry up; jobs uploaded while the first one still prepares it
        # miss too.
        check(misses >= 1 and hits + misses >= JOBS and inserted >= 1,
              f"cache: {misses} miss(es), {hits} hit(s), {inserted} insertion(s)")
        check(after.get('shellsmooth_memory_bytes{use="results"}', 0) > 0,
              "results held against the budget")
        check(after.get('shellsmooth_memory_budget_bytes{limit="total"}', 0) > 0, "budget shown")
        check(http_status(f"http://{metrics}/other") == 404, "other paths 404")
        check(http_status(f"http://{metrics}/metrics", "POST") == 405, "POST 405")
        channel.close()
    finally:
        proc.kill()
        proc.wait(timeout=30)
    # Structured logs: one JSON object per line for every job event, with job and tenant.
    events = {}
    for line in proc.stderr.read().splitlines():
        if line.startswith("{"):
            entry = json.loads(line)
            check("ts" in entry and "event" in entry, "log line has ts and event: " + line)
            events.setdefault(entry["event"], []).append(entry)
    for event in ("job_accepted", "job_finished"):
        got = sorted(e.get("job") for e in events.get(event, []) if e.get("kind", "job") == "job")
        check(got == sorted(names) and all("tenant" in e for e in events.get(event, [])),
              f"{event}: one JSON log line per job with its name and tenant")
    check(all(e.get("state") == "JOB_STATE_SUCCEEDED" and e.get("run_s", -1) >= 0
              for e in events.get("job_finished", [])), "job_finished carries state and run time")
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
