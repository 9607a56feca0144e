#!/usr/bin/python3
"""Smooths a case on a running shellsmooth-server and writes the result and the report.

usage: example_smooth.py SERVER GEOMETRY MESH OUT [ITERATIONS]
"""

import sys

from google.protobuf import json_format

import shellsmooth_client


def main(argv):
    if len(argv) < 5:
        print(__doc__, file=sys.stderr)
        return 2
    server, geometry, mesh, out = argv[1:5]
    options = {"iterations": int(argv[5])} if len(argv) > 5 else {}

    def show(p):
        print(f"{p.stage:6s} iter {p.iteration:3d} curves {p.active_curves:5d} "
              f"faces {p.active_faces:5d} failing {p.failing:6d} "
              f"min_dist {p.min_distortion:.3f} {p.elapsed_s:.2f}s", flush=True)

    try:
        report, result = shellsmooth_client.smooth(geometry, mesh, server=server,
                                                   on_progress=show, **options)
    except shellsmooth_client.SmoothError as e:
        print(f"example_smooth: error: {e}", file=sys.stderr)
        return 3
    with open(out, "wb") as f:
        f.write(result)
    print(json_format.MessageToJson(report.timings, preserving_proto_field_name=True))
    print(f"stop_reason: {report.stop_reason}; wrote {len(result)} bytes to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
