"""Builds a graded quad mesh of a plate with a hole with gmsh's OpenCASCADE kernel, as a test case.

Usage: /usr/bin/python3 graded_plate.py OUT_DIR
Writes OUT_DIR/geometry.msh (a fine triangulation of the plate: the faceted B-rep) and
OUT_DIR/mesh.msh (the shell mesh), MSH 4.1 ASCII. The plate is 120 x 80 mm with a hole of
radius 8 mm at its centre; the mesh size grows from 1 mm on the hole to 4 mm at 30 mm from it
(4:1 refinement toward the hole), quads by recombination, 5 gmsh smoothing passes. Then every
20th interior node is moved deterministically by 0.3 x its local size, so that the mesh has
elements failing distortion < 0.3 for the smoother to repair.
"""
import math
import os
import sys

import gmsh

FINE, COARSE = 1.0, 4.0   # mm: the mesh size on the hole and from DIST_MAX on
DIST_MAX = 30.0           # mm from the hole where the size reaches COARSE
HOLE = 8.0                # mm, hole radius


def build():
    occ = gmsh.model.occ
    plate = occ.addRectangle(-60, -40, 0, 120, 80)
    hole = occ.addDisk(0, 0, 0, HOLE, HOLE)
    occ.cut([(2, plate)], [(2, hole)])
    occ.synchronize()


def size_at(x, y):
    d = max(0.0, math.hypot(x, y) - HOLE)
    return FINE + (COARSE - FINE) * min(1.0, d / DIST_MAX)


def start(size):
    gmsh.initialize(["-noenv"])
    gmsh.option.setNumber("General.Terminal", 0)
    build()
    for name, value in (("General.NumThreads", 1), ("Mesh.MaxNumThreads2D", 1),
                        ("Mesh.RandomSeed", 1), ("Mesh.MshFileVersion", 4.1),
                        ("Mesh.Binary", 0)):
        gmsh.option.setNumber(name, value)


def write_geometry(path):
    start(FINE)
    for name, value in (("Mesh.Algorithm", 6), ("Mesh.MeshSizeMax", 2.0),
                        ("Mesh.MeshSizeMin", 0.1), ("Mesh.MeshSizeFromCurvature", 160)):
        gmsh.option.setNumber(name, value)
    gmsh.model.mesh.generate(2)
    gmsh.write(path)
    gmsh.finalize()


def write_mesh(path):
    start(FINE)
    for name, value in (("Mesh.Algorithm", 6), ("Mesh.RecombineAll", 1),
                        ("Mesh.RecombinationAlgorithm", 1), ("Mesh.Smoothing", 5),
                        ("Mesh.MeshSizeExtendFromBoundary", 0),
                        ("Mesh.MeshSizeFromPoints", 0), ("Mesh.MeshSizeFromCurvature", 0)):
        gmsh.option.setNumber(name, value)
    gmsh.model.mesh.setSizeCallback(lambda dim, tag, x, y, z: size_at(x, y))
    gmsh.model.mesh.generate(2)
    # Deterministic distortion of every 20th interior (surface) node.
    tags, coords, params = gmsh.model.mesh.getNodes(2, -1, includeBoundary=False)
    for k, tag in enumerate(tags):
        if k % 20 != 3:
            continue
        x, y = coords[3 * k], coords[3 * k + 1]
        r = 0.3 * size_at(x, y)
        a = 2.399963 * k  # golden angle: directions spread evenly
        gmsh.model.mesh.setNode(tag, [x + r * math.cos(a), y + r * math.sin(a), 0.0], [])
    gmsh.write(path)
    gmsh.finalize()


out = sys.argv[1]
os.makedirs(out, exist_ok=True)
write_geometry(os.path.join(out, "geometry.msh"))
write_mesh(os.path.join(out, "mesh.msh"))
