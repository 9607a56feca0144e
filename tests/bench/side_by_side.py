"""Side by side: shellsmooth global and both-stage smoothing against gmsh's 2D smoothers.

Usage: /usr/bin/python3 side_by_side.py [--bin-dir DIR] [--data-dir DIR] [--repeat N]
                                        [--niter N] [--json FILE] [CASE ...]

For each case (default: every case under --data-dir) and each of N repetitions, in separate
processes: `shellsmooth smooth --stage global` and `--stage both` (default options, the core's
SmoothMesh), and gmsh_peer.py with gmsh's optimize("Relocate2D") and optimize("Laplace2D")
(niter = --niter) on the same discrete geometry. Separate processes so that each peak RSS is that
program's own (ru_maxrss of the reaped child, KiB) and gmsh's Python API stays out of ours.

Times are seconds, min / median over the repetitions: ours incl. init = the report's t_total,
excl. init = t_total - t_init; gmsh's incl. init = reading both files and createGeometry plus
the optimize call, excl. = the optimize call alone. x_paper = the paper's body panel 1 rate
(22.65 s for 61,592 smoothed nodes) / ours (t_total per n_edge + n_face node, median);
nodes = ours: n_edge + n_face (movable); gmsh: nodes its optimize call moved.
/gmsh = ours excl. init / gmsh Relocate2D excl. init (medians). Failing counts (distortion < 0.3,
taper > 0.5, the quality report's default thresholds) and inverted elements come from
`shellsmooth quality --geometry --json` on every output, gmsh's included, so one implementation
counts them. Exit status 1 when a run fails, 2 on bad arguments.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
PAPER_US_PER_NODE = 1e6 * 22.65 / 61592.0
COLUMNS = ("case", "run", "nodes", "t_incl_min", "t_incl_med", "t_excl_min", "t_excl_med",
           "x_paper", "per_gmsh_relocate", "dist_fail", "taper_fail", "inverted", "rss_mib")


class BenchError(RuntimeError):
    pass


def run_child(argv, stdout_path=None):
    """Runs ARGV to completion; returns (wall s, peak RSS KiB, stdout text)."""
    t0 = time.perf_counter()
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        proc = subprocess.Popen(argv, stdout=out, stderr=err)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - t0
        out.seek(0)
        err.seek(0)
        text, errors = out.read().decode(), err.read().decode()
    if proc.returncode != 0:
        raise BenchError(f"{' '.join(argv)} exited {proc.returncode}: {errors.strip()[-2000:]}")
    return wall, usage.ru_maxrss, text


def case_files(folder):
    found = []
    for stem in ("geometry", "mesh"):
        for ext in (".msh.gz", ".msh"):
            if os.path.isfile(os.path.join(folder, stem + ext)):
                found.append(os.path.join(folder, stem + ext))
                break
        else:
            return None
    return found


def quality(shellsmooth, mesh, geometry):
    _, _, text = run_child([shellsmooth, "quality", mesh, "--geometry", geometry, "--json"])
    r = json.loads(text)
    return {"dist_fail": r["metrics"]["distortion"]["failing"],
            "taper_fail": r["metrics"]["taper"]["failing"], "inverted": r.get("inverted", 0),
            "elements": r["elements"]}


def ours(shellsmooth, geometry, mesh, stage, work):
    out = os.path.join(work, f"ours_{stage}.msh")
    report = os.path.join(work, f"ours_{stage}.json")
    _, rss, _ = run_child([shellsmooth, "smooth", "--geometry", geometry, "--mesh", mesh, "-o",
                           out, "--stage", stage, "--report", report, "-q"])
    with open(report) as f:
        t = json.load(f)["timings"]
    return {"incl": t["t_total"], "excl": t["t_total"] - t["t_init"], "rss": rss,
            "nodes": t["n_edge"] + t["n_face"], "out": out}


def peer(python, geometry, mesh, method, niter, work):
    out = os.path.join(work, f"gmsh_{method}.msh")
    _, rss, text = run_child([python, os.path.join(HERE, "gmsh_peer.py"), geometry, mesh, out,
                              method, str(niter)])
    r = json.loads(text.strip().splitlines()[-1])
    return {"incl": r["t_load"] + r["t_optimize"], "excl": r["t_optimize"], "rss": rss,
            "nodes": r["moved"], "out": out}


def bench_case(name, folder, args, shellsmooth):
    files = case_files(folder)
    if files is None:
        raise BenchError(f"{folder}: no geometry.msh[.gz] + mesh.msh[.gz]")
    geometry, mesh = files
    runs = {"ours global": [], "ours both": [], "gmsh Relocate2D": [], "gmsh Laplace2D": []}
    with tempfile.TemporaryDirectory(prefix=f"side_by_side_{name}_") as work:
        for _ in range(args.repeat):
            runs["ours global"].append(ours(shellsmooth, geometry, mesh, "global", work))
            runs["ours both"].append(ours(shellsmooth, geometry, mesh, "both", work))
            for method in ("Relocate2D", "Laplace2D"):
                runs[f"gmsh {method}"].append(
                    peer(args.python, geometry, mesh, method, args.niter, work))
        counts = {run: quality(shellsmooth, r[-1]["out"], geometry) for run, r in runs.items()}
        counts["input"] = quality(shellsmooth, mesh, geometry)
    med = {run: statistics.median(x["excl"] for x in r) for run, r in runs.items()}
    rows = [dict(case=name, run="input", nodes=None, t_incl_min=None, t_incl_med=None,
                 t_excl_min=None, t_excl_med=None, x_paper=None, per_gmsh_relocate=None,
                 rss_mib=None, **{k: counts["input"][k] for k in
                                  ("dist_fail", "taper_fail", "inverted")})]
    for run, r in runs.items():
        incl = [x["incl"] for x in r]
        excl = [x["excl"] for x in r]
        mine = run.startswith("ours")
        x_paper = None
        if mine:
            us = 1e6 * statistics.median(incl) / max(1, r[0]["nodes"])
            x_paper = PAPER_US_PER_NODE / us
        relocate = med["gmsh Relocate2D"]
        rows.append(dict(
            case=name, run=run, nodes=r[0]["nodes"], t_incl_min=min(incl),
            t_incl_med=statistics.median(incl), t_excl_min=min(excl),
            t_excl_med=statistics.median(excl), x_paper=x_paper,
            per_gmsh_relocate=(med[run] / relocate if mine and relocate > 0 else None),
            rss_mib=statistics.median(x["rss"] for x in r) / 1024.0,
            **{k: counts[run][k] for k in ("dist_fail", "taper_fail", "inverted")}))
    return rows


def cell(value, digits=3):
    if value is None:
        return "—"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def print_table(rows):
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for row in rows:
        cells = [cell(row["case"]), cell(row["run"]), cell(row["nodes"])]
        cells += [cell(row[k]) for k in ("t_incl_min", "t_incl_med", "t_excl_min", "t_excl_med")]
        cells += [cell(row["x_paper"], 1), cell(row["per_gmsh_relocate"], 2)]
        cells += [cell(row[k]) for k in ("dist_fail", "taper_fail", "inverted")]
        cells += [cell(row["rss_mib"], 1)]
        print("| " + " | ".join(cells) + " |")
    sys.stdout.flush()


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--bin-dir", default=os.path.join(ROOT, "build", "bin"))
    p.add_argument("--data-dir", default=os.path.join(ROOT, "tests", "data"))
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--niter", type=int, default=5)
    p.add_argument("--python", default="/usr/bin/python3", help="the Python that has gmsh")
    p.add_argument("--json", help="also write the rows as a JSON list to this file")
    p.add_argument("cases", nargs="*")
    args = p.parse_args()
    if args.repeat < 1 or args.niter < 1:
        p.error("--repeat and --niter must be >= 1")
    shellsmooth = os.path.join(args.bin_dir, "shellsmooth")
    if not os.access(shellsmooth, os.X_OK):
        p.error(f"no executable {shellsmooth} (build the 'shellsmooth' target or give --bin-dir)")
    names = args.cases or sorted(
        n for n in os.listdir(args.data_dir)
        if case_files(os.path.join(args.data_dir, n)) is not None)
    if not names:
        p.error(f"no case under {args.data_dir}")
    print(f"# load average at start: {os.getloadavg()[0]:.2f}; repeat {args.repeat}, "
          f"gmsh niter {args.niter}")
    rows = []
    for name in names:
        try:
            case_rows = bench_case(name, os.path.join(args.data_dir, name), args, shellsmooth)
        except BenchError as e:
            sys.stderr.write(f"side_by_side: {name}: {e}\n")
            return 1
        rows += case_rows
        print_table(case_rows)
    print(f"# load average at end: {os.getloadavg()[0]:.2f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
