"""The Python client's fix_sets and select (a dict) on the real shellsmooth-server: the bundled
sample with physical groups added (surface 1 "Flange", tag 5; curve 1, tag 9), smoothed with
fix_sets=["9"] and select=dict(sets=["Flange"]); the report counts "fix-set 9" and "not selected"
(every node of an element outside Flange), those nodes come back unmoved, Flange's own interior
moves; an unknown set is INVALID_ARGUMENT naming it.
Usage: python_sets_test.py BUILD_DIR SOURCE_DIR"""
import gzip
import os
import subprocess
import sys
import tempfile

build_dir, source_dir = sys.argv[1], sys.argv[2]
sys.path[:0] = [os.path.join(build_dir, "python"), os.path.join(source_dir, "client", "python")]

import grpc  # noqa: E402
import shellsmooth_client  # noqa: E402

SAMPLE = os.path.join(source_dir, "tests", "data", "smoke_bent_strip")
SERVER_BIN = os.path.join(build_dir, "bin", "shellsmooth-server")


def sections(text):
    """{"Entities": [lines], "Nodes": [...], ...} of an ASCII MSH 4.1 file."""
    out, name = {}, None
    for line in text.splitlines():
        if line.startswith("$End"):
            name = None
        elif line.startswith("$"):
            name = line[1:]
            out[name] = []
        elif name is not None:
            out[name].append(line)
    return out


def grouped(text):
    """The file with physical groups on its first surface (5 "Flange") and first curve (9);
    returns (new text, tag of that surface)."""
    lines = text.splitlines()
    start = lines.index("$Entities") + 1
    points, curves, surfaces, _ = (int(x) for x in lines[start].split())
    curve_at, surface_at = start + 1 + points, start + 1 + points + curves
    # A curve / surface line: tag, 6 bounds, numPhysicalTags, tags..., then its boundary.
    for at, tag in ((curve_at, 9), (surface_at, 5)):
        f = lines[at].split()
        assert f[7] == "0", lines[at]
        lines[at] = " ".join(f[:7] + ["1", str(tag)] + f[8:])
    surface = int(lines[surface_at].split()[0])
    named = lines[:start - 1] + ["$PhysicalNames", "1", '2 5 "Flange"', "$EndPhysicalNames"]
    return "\n".join(named + lines[start - 1:]) + "\n", surface


def nodes_and_elements(text):
    """({node tag: (x, y, z)}, [(surface tag, [node tags])] of the 2D elements)."""
    s = sections(text)
    xyz, lines, i = {}, s["Nodes"], 1
    while i < len(lines):
        dim, _, parametric, count = (int(x) for x in lines[i].split())
        tags = [int(lines[i + 1 + k]) for k in range(count)]
        for k, tag in enumerate(tags):
            xyz[tag] = tuple(float(v) for v in lines[i + 1 + count + k].split()[:3])
        i += 1 + 2 * count
    elements, lines, i = [], s["Elements"], 1
    while i < len(lines):
        dim, entity, _, count = (int(x) for x in lines[i].split())
        for k in range(count):
            if dim == 2:
                elements.append((entity, [int(v) for v in lines[i + 1 + k].split()[1:]]))
        i += 1 + count
    return xyz, elements


def main():
    with gzip.open(os.path.join(SAMPLE, "mesh.msh.gz"), "rt") as f:
        text, flange = grouped(f.read())
    with tempfile.TemporaryDirectory() as tmp:
        mesh_path = os.path.join(tmp, "grouped.msh")
        with open(mesh_path, "w") as f:
            f.write(text)
        geometry = os.path.join(SAMPLE, "geometry.msh.gz")
        server = subprocess.Popen([SERVER_BIN, "--listen", "127.0.0.1:0"], stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True)
        try:
            line = server.stdout.readline()
            assert line.startswith("listening on"), line + server.stderr.read()
            address = line.split()[-1]
            report, result = shellsmooth_client.smooth(
                geometry, mesh_path, server=address, timeout=120, stage="STAGE_BOTH",
                fix_sets=["9"], select=dict(sets=["Flange"]))
            try:
                shellsmooth_client.smooth(geometry, mesh_path, server=address, timeout=120,
                                          fix_sets=["NO_SUCH_SET"])
            except shellsmooth_client.SmoothError as e:
                assert e.code == grpc.StatusCode.INVALID_ARGUMENT, e
                assert "no node or element set named 'NO_SUCH_SET'" in str(e), e
                assert "Flange" in str(e), e  # the sets that exist
            else:
                raise AssertionError("an unknown set was accepted")
        finally:
            server.terminate()
            server.wait(timeout=30)
    before, elements = nodes_and_elements(text)
    after, _ = nodes_and_elements(result.decode())
    outside = {n for entity, nodes in elements if entity != flange for n in nodes}
    reasons = {r.reason: r.count for r in report.fixed_nodes.by_reason}
    assert set(reasons) == {"fix-set 9", "not selected"}, reasons
    assert reasons["not selected"] == len(outside), (reasons, len(outside))
    assert reasons["fix-set 9"] > 0, reasons
    moved_outside = [n for n in outside if after[n] != before[n]]
    assert not moved_outside, f"nodes of unselected elements moved: {moved_outside[:5]}"
    moved = sum(after[n] != before[n] for n in before)
    assert moved > 0, "no node of the selection moved"
    print(f"ok: {reasons}, {moved} nodes moved")


main()
