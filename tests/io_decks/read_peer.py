"""Reads a deck with an independent reader and prints its nodes and shell count.

Usage: /usr/bin/python3 read_peer.py gmsh|meshio FILE
Output: "nodes N", one "n id x y z" line per node (repr floats), "shells N" (triangles and
quadrangles). Prints "SKIP <why>" when the peer is not installed; exits 1 when it cannot read.
"""
import sys

peer, path = sys.argv[1], sys.argv[2]
if peer == "gmsh":
    try:
        import gmsh
    except ImportError:
        print("SKIP python3-gmsh not installed")
        sys.exit(0)
    gmsh.initialize(["-noenv"])
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.open(path)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    print("nodes", len(tags))
    for i, tag in enumerate(tags):
        print("n", int(tag), *(repr(float(v)) for v in coords[3 * i:3 * i + 3]))
    shells = 0
    for element_type in (2, 3):
        element_tags, _ = gmsh.model.mesh.getElementsByType(element_type)
        shells += len(element_tags)
    print("shells", shells)
    gmsh.finalize()
elif peer == "meshio":
    try:
        import meshio
    except ImportError:
        print("SKIP python3-meshio not installed")
        sys.exit(0)
    fmt = {"bdf": "nastran", "inp": "abaqus"}[path.rsplit(".", 1)[1]]
    mesh = meshio.read(path, file_format=fmt)
    ids = getattr(mesh, "points_id", None)
    if ids is None:
        ids = mesh.point_data.get("abaqus:ref", None) if hasattr(mesh, "point_data") else None
    if ids is None:
        ids = range(1, len(mesh.points) + 1)
    print("nodes", len(mesh.points))
    for i, p in zip(ids, mesh.points):
        print("n", int(i), *(repr(float(v)) for v in p))
    shells = sum(len(block.data) for block in mesh.cells if block.type in ("triangle", "quad", "triangle6", "quad8"))
    print("shells", shells)
else:
    sys.exit(1)
