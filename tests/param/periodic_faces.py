"""Builds periodic faces of awkward topology with gmsh's OpenCASCADE kernel, as a test case.

Usage: /usr/bin/python3 periodic_faces.py SHAPE OUT_DIR
Writes OUT_DIR/geometry.msh (a fine triangulation of every face: the faceted B-rep) and
OUT_DIR/mesh.msh (a coarser quad-dominant mesh of the same model), MSH 4.1 ASCII. SHAPE:
  torus           a whole torus: one face bounded by two seams that cross at one point
  torus_half      half a torus: one seam, two end circles
  torus_hole      a torus with a hole drilled through the crossing of its two seams
  cylinder_split  a cylinder wall whose seam a hole cuts into two curves
  cylinder_end    a hole across the seam that also cuts into the end circle
  cylinder_touch  a diamond hole whose corner touches the seam (one vertex shared)
  cylinder_touch2 two diamond holes, one each side of the seam, touching it and each other at
                  one point (the boundary passes that point four times)
"""
import os
import sys

import gmsh

GEOMETRY_SIZE = 0.2  # mm, the facets (their chordal error stays below the smoother's tolerance)
MESH_SIZE = 1.0      # mm, the shell mesh


def build(shape):
    occ = gmsh.model.occ
    if shape == "torus":
        occ.addTorus(0, 0, 0, 10, 3)
    elif shape == "torus_half":
        occ.addTorus(0, 0, 0, 10, 3, angle=3.14159265358979)
    elif shape == "torus_hole":
        torus = occ.addTorus(0, 0, 0, 10, 3)
        drill = occ.addCylinder(13, 0, -5, 0, 0, 10, 1.2)
        occ.cut([(3, torus)], [(3, drill)])
    elif shape in ("cylinder_split", "cylinder_end"):
        wall = occ.addCylinder(0, 0, 0, 0, 0, 20, 5)
        z = 10 if shape == "cylinder_split" else 0.5
        drill = occ.addCylinder(-8, 0, z, 16, 0, 0, 2)
        occ.cut([(3, wall)], [(3, drill)])
    elif shape in ("cylinder_touch", "cylinder_touch2"):
        wall = occ.addCylinder(0, 0, 0, 0, 0, 20, 5)
        a = 1.5
        prism = []
        for side in ((1,) if shape == "cylinder_touch" else (1, -1)):
            corners = [occ.addPoint(0, side * y, z)
                       for y, z in ((0, 10), (a, 10 - a), (2 * a, 10), (a, 10 + a))]
            lines = [occ.addLine(corners[i], corners[(i + 1) % 4]) for i in range(4)]
            diamond = occ.addPlaneSurface([occ.addCurveLoop(lines)])
            prism += [t for d, t in occ.extrude([(2, diamond)], 8, 0, 0) if d == 3]
        occ.cut([(3, wall)], [(3, t) for t in prism])
    else:
        sys.exit(f"unknown shape '{shape}'")
    occ.synchronize()


def write(shape, path, size, quads):
    gmsh.initialize(["-noenv"])
    gmsh.option.setNumber("General.Terminal", 0)
    build(shape)
    for name, value in (("General.NumThreads", 1), ("Mesh.MaxNumThreads2D", 1),
                        ("Mesh.RandomSeed", 1), ("Mesh.Algorithm", 6),
                        ("Mesh.MeshSizeMax", size), ("Mesh.MeshSizeMin", size / 10),
                        ("Mesh.MeshSizeFromCurvature", 0 if quads else 24),
                        ("Mesh.RecombineAll", 1 if quads else 0),
                        ("Mesh.RecombinationAlgorithm", 1), ("Mesh.MshFileVersion", 4.1),
                        ("Mesh.Binary", 0)):
        gmsh.option.setNumber(name, value)
    gmsh.model.mesh.generate(2)
    gmsh.write(path)
    gmsh.finalize()


shape, out = sys.argv[1], sys.argv[2]
os.makedirs(out, exist_ok=True)
write(shape, os.path.join(out, "geometry.msh"), GEOMETRY_SIZE, False)
write(shape, os.path.join(out, "mesh.msh"), MESH_SIZE, True)
