#!/usr/bin/env python3
"""Behaviour-preservation check for restructurings.

  check_identical_outputs.py run BINARY OUTDIR [--stages both,global,local] [--cases a,b]
      runs `BINARY smooth` on every bundled case (tests/data/<case>) and each stage, writing
      OUTDIR/<case>.<stage>.msh, .bdf and .report.json;
  check_identical_outputs.py compare DIR_A DIR_B
      compares two such folders: meshes byte for byte, reports as JSON with every timing field
      (a key naming seconds, milliseconds, wall or CPU time) removed. Exit 0 when all agree.

Run it on the commit before and after a change that must not change behaviour.
"""
import argparse
import json
import pathlib
import subprocess
import sys
import time

REPO = pathlib.Path(__file__).resolve().parent.parent
TIMING_WORDS = ("seconds", "_ms", "millis", "wall", "cpu", "elapsed", "duration", "time")


def cases(selected):
    found = sorted(p.name for p in (REPO / "tests" / "data").iterdir()
                   if (p / "case.json").is_file())
    return [c for c in found if not selected or c in selected]


def run(args):
    out = pathlib.Path(args.outdir)
    out.mkdir(parents=True, exist_ok=True)
    for case in cases(args.cases.split(",") if args.cases else None):
        data = REPO / "tests" / "data" / case
        for stage in args.stages.split(","):
            stem = out / f"{case}.{stage}"
            cmd = [args.binary, "smooth", "--geometry", str(data / "geometry.msh.gz"),
                   "--mesh", str(data / "mesh.msh.gz"), "--stage", stage,
                   "-o", f"{stem}.msh", "--report", f"{stem}.report.json"]
            start = time.monotonic()
            done = subprocess.run(cmd, capture_output=True, text=True)
            (stem.parent / f"{stem.name}.exit").write_text(f"{done.returncode}\n")
            if done.returncode == 0:
                subprocess.run([args.binary, "convert", f"{stem}.msh", f"{stem}.bdf"],
                               check=True, capture_output=True)
            print(f"{case} {stage}: exit {done.returncode} in {time.monotonic() - start:.1f} s",
                  flush=True)


def strip_timings(value):
    if isinstance(value, dict):
        return {k: strip_timings(v) for k, v in value.items()
                if not any(w in k.lower() for w in TIMING_WORDS)}
    if isinstance(value, list):
        return [strip_timings(v) for v in value]
    return value


def compare(args):
    a, b = pathlib.Path(args.dir_a), pathlib.Path(args.dir_b)
    names = sorted({p.name for p in a.iterdir()} | {p.name for p in b.iterdir()})
    differ = 0
    for name in names:
        pa, pb = a / name, b / name
        if not pa.exists() or not pb.exists():
            print(f"MISSING {name} in {'A' if not pa.exists() else 'B'}")
            differ += 1
            continue
        if name.endswith(".json"):
            same = strip_timings(json.loads(pa.read_text())) == strip_timings(
                json.loads(pb.read_text()))
        else:
            same = pa.read_bytes() == pb.read_bytes()
        if not same:
            print(f"DIFFERS {name}")
            differ += 1
    print(f"{len(names) - differ} of {len(names)} files identical")
    return 1 if differ else 0


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run")
    r.add_argument("binary")
    r.add_argument("outdir")
    r.add_argument("--stages", default="both,global,local")
    r.add_argument("--cases", default="")
    c = sub.add_parser("compare")
    c.add_argument("dir_a")
    c.add_argument("dir_b")
    args = parser.parse_args()
    if args.command == "run":
        run(args)
        return 0
    return compare(args)


if __name__ == "__main__":
    sys.exit(main())
