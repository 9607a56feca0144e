"""Server throughput: small jobs through the real shellsmooth-server; a large job loopback cost.

Usage: PYTHONPATH=<build>/python:<source>/client/python /usr/bin/python3 server_throughput.py
           [--bin-dir DIR] [--data-dir DIR] [--threads N] [--jobs N] [--concurrency N]
           [--small CASE] [--large CASE] [--repeat N] [--stage global|both] [--json FILE]

Starts `shellsmooth-server --listen 127.0.0.1:0 --threads N` (the port it prints), then:
1. small jobs: --jobs Smooth calls of the --small case (default smoke_bent_strip) with the
   Python client (shellsmooth_client.smooth, one channel per call), at most --concurrency in
   flight; after 2 warm-up calls. Prints jobs/s (jobs / wall s of the whole load) and the
   p50 / p99 / max latency of one call (s, client side: upload, queue, smoothing, result).
2. large job: the --large case (default casting_ribs_large) --repeat times one at a time
   through the server (client wall s of the call; the first call initialises the geometry,
   later calls may take it from the server's geometry cache) against the same smoothing
   in-process (`shellsmooth smooth`, wall s of the process, and its report's t_total), and the
   ratio loopback / in-process (medians; "cold" = the first call alone).
Every call must succeed (exit 1 otherwise); the load is bounded by --jobs and the server is
stopped (SIGTERM, then SIGKILL after 20 s) at the end.
"""
import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
COLUMNS = ("case", "threads", "concurrency", "jobs", "wall_s", "jobs_per_s", "p50_s", "p99_s",
           "max_s")
LARGE_COLUMNS = ("case", "stage", "in_process_wall_s", "in_process_t_total_s",
                 "loopback_cold_s", "loopback_warm_s", "ratio_cold", "ratio_warm")


def case_file(data, case, stem):
    for ext in (".msh.gz", ".msh"):
        path = os.path.join(data, case, stem + ext)
        if os.path.isfile(path):
            return path
    raise SystemExit(f"server_throughput: no {stem}.msh[.gz] in {os.path.join(data, case)}")


def percentile(sorted_values, q):
    """Nearest-rank percentile (q in [0, 100]) of an ascending list."""
    rank = max(1, int(-(-q * len(sorted_values) // 100)))
    return sorted_values[min(rank, len(sorted_values)) - 1]


class Server:
    def __init__(self, binary, threads):
        self.log = tempfile.TemporaryFile(mode="w+")
        self.proc = subprocess.Popen(
            [binary, "--listen", "127.0.0.1:0", "--threads", str(threads)],
            stdout=subprocess.PIPE, stderr=self.log, text=True)
        self.address = None
        found = threading.Event()

        def read():
            for line in self.proc.stdout:
                if line.startswith("listening on ") and self.address is None:
                    self.address = line.split()[-1]
                    found.set()
            found.set()  # end of output: the server has exited
        threading.Thread(target=read, daemon=True).start()
        found.wait(30)
        if self.address is None:
            self.stop()
            self.log.seek(0)
            raise SystemExit("server_throughput: the server printed no 'listening on' (it "
                             "exited, or 30 s passed): " + self.log.read().strip()[-2000:])

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def timed_call(ss, address, geometry, mesh, stage):
    t0 = time.perf_counter()
    report, result = ss.smooth(geometry, mesh, server=address, stage=stage, timeout=600)
    elapsed = time.perf_counter() - t0
    if report is None or not result:
        raise RuntimeError(f"{mesh}: the server sent no report or no result")
    return elapsed


def small_jobs(ss, address, args, geometry, mesh):
    for _ in range(2):
        timed_call(ss, address, geometry, mesh, args.stage_enum)
    latencies = []
    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=args.concurrency) as pool:
        futures = [pool.submit(timed_call, ss, address, geometry, mesh, args.stage_enum)
                   for _ in range(args.jobs)]
        for f in futures:
            latencies.append(f.result())
    wall = time.perf_counter() - t0
    latencies.sort()
    return dict(case=args.small, threads=args.threads, concurrency=args.concurrency,
                jobs=args.jobs, wall_s=wall, jobs_per_s=args.jobs / wall,
                p50_s=percentile(latencies, 50), p99_s=percentile(latencies, 99),
                max_s=latencies[-1])


def in_process(shellsmooth, geometry, mesh, stage, work):
    out = os.path.join(work, "in_process.msh")
    report = os.path.join(work, "in_process.json")
    t0 = time.perf_counter()
    done = subprocess.run([shellsmooth, "smooth", "--geometry", geometry, "--mesh", mesh, "-o",
                           out, "--stage", stage, "--report", report, "-q"],
                          capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"shellsmooth smooth exited {done.returncode}: {done.stderr.strip()}")
    with open(report) as f:
        return wall, json.load(f)["timings"]["t_total"]


def large_job(ss, address, args, shellsmooth, geometry, mesh):
    with tempfile.TemporaryDirectory(prefix="server_throughput_") as work:
        local = [in_process(shellsmooth, geometry, mesh, args.stage, work)
                 for _ in range(args.repeat)]
    remote = [timed_call(ss, address, geometry, mesh, args.stage_enum)
              for _ in range(args.repeat)]
    local_wall = statistics.median(w for w, _ in local)
    warm = statistics.median(remote[1:]) if len(remote) > 1 else remote[0]
    return dict(case=args.large, stage=args.stage, in_process_wall_s=local_wall,
                in_process_t_total_s=statistics.median(t for _, t in local),
                loopback_cold_s=remote[0], loopback_warm_s=warm,
                ratio_cold=remote[0] / local_wall, ratio_warm=warm / local_wall)


def print_table(columns, row):
    print("| " + " | ".join(columns) + " |")
    print("|" + "---|" * len(columns))
    print("| " + " | ".join(f"{row[c]:.3f}" if isinstance(row[c], float) else str(row[c])
                            for c in columns) + " |")
    sys.stdout.flush()


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--bin-dir", default=os.path.join(ROOT, "build", "bin"))
    p.add_argument("--data-dir", default=os.path.join(ROOT, "tests", "data"))
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--jobs", type=int, default=200)
    p.add_argument("--concurrency", type=int, default=4)
    p.add_argument("--small", default="smoke_bent_strip")
    p.add_argument("--large", default="casting_ribs_large", help="'none' skips the large job")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--stage", choices=("global", "both"), default="global")
    p.add_argument("--json", help="also write both rows as JSON to this file")
    args = p.parse_args()
    if min(args.threads, args.jobs, args.concurrency, args.repeat) < 1:
        p.error("--threads, --jobs, --concurrency and --repeat must be >= 1")
    args.stage_enum = "STAGE_GLOBAL" if args.stage == "global" else "STAGE_BOTH"
    try:
        import shellsmooth_client as ss
    except ImportError as e:
        p.error(f"cannot import the Python client ({e}); set PYTHONPATH=<build>/python:"
                f"<source>/client/python")
    shellsmooth = os.path.join(args.bin_dir, "shellsmooth")
    server_bin = os.path.join(args.bin_dir, "shellsmooth-server")
    for b in (shellsmooth, server_bin):
        if not os.access(b, os.X_OK):
            p.error(f"no executable {b} (build it or give --bin-dir)")
    small = (case_file(args.data_dir, args.small, "geometry"),
             case_file(args.data_dir, args.small, "mesh"))
    large = None
    if args.large != "none":
        large = (case_file(args.data_dir, args.large, "geometry"),
                 case_file(args.data_dir, args.large, "mesh"))
    print(f"# load average at start: {os.getloadavg()[0]:.2f}")
    server = Server(server_bin, args.threads)
    rows = {}
    try:
        rows["small"] = small_jobs(ss, server.address, args, *small)
        print_table(COLUMNS, rows["small"])
        if large is not None:
            rows["large"] = large_job(ss, server.address, args, shellsmooth, *large)
            print_table(LARGE_COLUMNS, rows["large"])
    except (ss.SmoothError, RuntimeError) as e:
        sys.stderr.write(f"server_throughput: {e}\n")
        return 1
    finally:
        server.stop()
    print(f"# load average at end: {os.getloadavg()[0]:.2f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
