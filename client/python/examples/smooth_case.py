#!/usr/bin/python3
"""Smooths one case on a running shellsmooth-server with the installed shellsmooth_client.

Prints the progress, then for every quality metric its threshold and the elements failing it
before and after, and the timings; writes the smoothed mesh (format of OUTPUT's extension).

usage: smooth_case.py --server HOST:PORT GEOMETRY MESH [-o OUTPUT] [--option NAME=VALUE ...]
  --option: a shellsmooth.v1.SmoothOptions field, e.g. iterations=5, stage=STAGE_BOTH,
            no_lift=true (repeatable)
Exit: 0 ok, 2 bad usage, 3 the server refused or failed the job.
"""

import argparse
import sys

import shellsmooth_client


def parse_option(text):
    name, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"'{text}': expected NAME=VALUE")
    if value.lower() in ("true", "false"):
        return name, value.lower() == "true"
    for kind in (int, float):
        try:
            return name, kind(value)
        except ValueError:
            pass
    return name, value  # enum names (STAGE_BOTH, ...)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", required=True, help="HOST:PORT of shellsmooth-server")
    parser.add_argument("geometry", help="faceted B-rep (.msh)")
    parser.add_argument("mesh", help="shell mesh (.msh or Nastran)")
    parser.add_argument("-o", "--output", help="where to write the smoothed mesh")
    parser.add_argument("--option", action="append", default=[], type=parse_option)
    args = parser.parse_args()

    def show(p):
        print(f"{p.stage:6s} iteration {p.iteration:3d} failing {p.failing:5d} "
              f"min_distortion {p.min_distortion:.3f} {p.elapsed_s:.2f} s", flush=True)

    try:
        report, result = shellsmooth_client.smooth(args.geometry, args.mesh, server=args.server,
                                                   on_progress=show, **dict(args.option))
    except (ValueError, KeyError, TypeError) as e:  # a bad option name, enum value or type
        parser.error(str(e))
    except shellsmooth_client.SmoothError as e:
        print(f"smooth_case: {e}", file=sys.stderr)
        return 3

    before, after = report.before, report.after
    print(f"elements {after.elements}, inverted after {after.inverted}")
    print(f"{'metric':16s} {'threshold':>10s} {'failing_before':>14s} {'failing_after':>14s}")
    for name in sorted(after.metrics):
        print(f"{name:16s} {after.metrics[name].threshold:10.4g} "
              f"{before.metrics[name].failing:14d} {after.metrics[name].failing:14d}")
    t = report.timings
    print(f"stop_reason {report.stop_reason or report.local_stop_reason}, "
          f"t_init {t.t_init:.3f} s, t_total {t.t_total:.3f} s")
    if args.output:
        with open(args.output, "wb") as f:
            f.write(result)
        print(f"wrote {len(result)} bytes to {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
