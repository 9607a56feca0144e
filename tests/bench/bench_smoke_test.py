"""Smoke test of the benchmark programs side_by_side.py and server_throughput.py on the smoke case.

Usage: /usr/bin/python3 bench_smoke_test.py BUILD_DIR SOURCE_DIR

Runs both once on tests/data/smoke_bent_strip (one repetition, a handful of server jobs) and
checks that every column is printed and every value is sane: times positive and finite,
counts whole and non-negative, ratios positive, peak RSS positive, no inverted element after
shellsmooth, the node counts of the case. No timing threshold. Exit 77 (skipped) without
python3-gmsh or grpcio, 1 on a failed check.
"""
import importlib.util
import json
import math
import os
import subprocess
import sys
import tempfile

SMOKE = "smoke_bent_strip"
SMOKE_MOVABLE = 123  # n_edge + n_face of the smoke case (44 + 79)
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def positive(x):
    return isinstance(x, (int, float)) and math.isfinite(x) and x > 0


def count(x):
    return isinstance(x, int) and x >= 0


def run(argv, env=None):
    done = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=120)
    if done.returncode != 0:
        sys.stderr.write(f"{' '.join(argv)} exited {done.returncode}\n{done.stdout}\n"
                         f"{done.stderr}\n")
        sys.exit(1)
    return done.stdout


def side_by_side(build, source, tmp):
    sys.path.insert(0, os.path.join(source, "tests", "bench"))
    import side_by_side as sbs
    out = os.path.join(tmp, "side_by_side.json")
    text = run(["/usr/bin/python3", os.path.join(source, "tests", "bench", "side_by_side.py"),
                "--bin-dir", os.path.join(build, "bin"), "--repeat", "1", "--json", out, SMOKE])
    check("| " + " | ".join(sbs.COLUMNS) + " |" in text, "side_by_side: header row missing")
    with open(out) as f:
        rows = json.load(f)
    runs = {r["run"]: r for r in rows}
    check(set(runs) == {"input", "ours global", "ours both", "gmsh Relocate2D",
                        "gmsh Laplace2D"}, f"side_by_side: runs {sorted(runs)}")
    for r in rows:
        check(set(sbs.COLUMNS) <= set(r), f"side_by_side {r['run']}: columns {sorted(r)}")
        check(r["case"] == SMOKE and r["run"] in text, f"side_by_side {r['run']}: not printed")
        for k in ("dist_fail", "taper_fail", "inverted"):
            check(count(r.get(k)), f"side_by_side {r['run']}: {k} = {r.get(k)}")
        if r["run"] == "input":
            continue
        for k in ("t_incl_min", "t_incl_med", "t_excl_min", "t_excl_med", "rss_mib"):
            check(positive(r.get(k)), f"side_by_side {r['run']}: {k} = {r.get(k)}")
        check(r["t_excl_min"] <= r["t_incl_min"] and r["t_incl_min"] <= r["t_incl_med"],
              f"side_by_side {r['run']}: times out of order")
        if r["run"].startswith("ours"):
            check(r["nodes"] == SMOKE_MOVABLE, f"side_by_side {r['run']}: nodes {r['nodes']}")
            check(positive(r["x_paper"]) and positive(r["per_gmsh_relocate"]),
                  f"side_by_side {r['run']}: ratios {r['x_paper']}, {r['per_gmsh_relocate']}")
            check(r["inverted"] == 0, f"side_by_side {r['run']}: inverted {r['inverted']}")
            check(r["dist_fail"] < runs["input"]["dist_fail"],
                  f"side_by_side {r['run']}: distortion failing not reduced")
        else:
            check(0 < r["nodes"] <= SMOKE_MOVABLE, f"side_by_side {r['run']}: moved {r['nodes']}")


def server(build, source, tmp):
    sys.path.insert(0, os.path.join(source, "tests", "bench"))
    import server_throughput as st
    out = os.path.join(tmp, "server.json")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [os.path.join(build, "python"), os.path.join(source, "client", "python")]))
    text = run(["/usr/bin/python3", os.path.join(source, "tests", "bench", "server_throughput.py"),
                "--bin-dir", os.path.join(build, "bin"), "--jobs", "8", "--concurrency", "2",
                "--large", SMOKE, "--repeat", "2", "--json", out], env=env)
    for columns in (st.COLUMNS, st.LARGE_COLUMNS):
        check("| " + " | ".join(columns) + " |" in text, f"server: header {columns} missing")
    with open(out) as f:
        rows = json.load(f)
    small, large = rows.get("small", {}), rows.get("large", {})
    check(small.get("jobs") == 8 and small.get("threads") == 2, f"server: small row {small}")
    for k in ("wall_s", "jobs_per_s", "p50_s", "p99_s", "max_s"):
        check(positive(small.get(k)), f"server: {k} = {small.get(k)}")
    if all(positive(small.get(k)) for k in ("p50_s", "p99_s", "max_s")):
        check(small["p50_s"] <= small["p99_s"] <= small["max_s"], "server: percentiles order")
    for k in st.LARGE_COLUMNS[2:]:
        check(positive(large.get(k)), f"server: {k} = {large.get(k)}")


def main():
    if len(sys.argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    build, source = sys.argv[1:]
    for module in ("gmsh", "grpc"):
        if importlib.util.find_spec(module) is None:
            print(f"SKIP {module} is not installed")
            return 77
    with tempfile.TemporaryDirectory(prefix="bench_smoke_") as tmp:
        side_by_side(build, source, tmp)
        server(build, source, tmp)
    for f in failures:
        sys.stderr.write(f"FAIL {f}\n")
    if not failures:
        print("bench smoke: every column present, every value sane")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
