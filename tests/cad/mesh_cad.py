"""Meshes a CAD file with gmsh (quad-dominant) into a Nastran deck.

Usage: /usr/bin/python3 mesh_cad.py IN.step OUT.bdf SIZE
Writes the quad-dominant surface mesh of every face (one physical group) as OUT.bdf.
Prints "SKIP ..." when python3-gmsh is missing.
"""
import sys

try:
    import gmsh
except ImportError:
    print("SKIP python3-gmsh not installed")
    sys.exit(0)

src, out, size = sys.argv[1], sys.argv[2], float(sys.argv[3])
gmsh.initialize(["-noenv"])
gmsh.option.setNumber("General.Terminal", 0)
gmsh.open(src)
for name, value in (("General.NumThreads", 1), ("Mesh.MaxNumThreads2D", 1),
                    ("Mesh.RandomSeed", 1), ("Mesh.Algorithm", 6), ("Mesh.MeshSizeMax", size),
                    ("Mesh.MeshSizeMin", size / 10), ("Mesh.MeshSizeFromPoints", 0),
                    ("Mesh.RecombineAll", 1), ("Mesh.RecombinationAlgorithm", 1)):
    gmsh.option.setNumber(name, value)
gmsh.model.mesh.generate(2)
faces = [tag for _, tag in gmsh.model.getEntities(2)]
gmsh.model.addPhysicalGroup(2, faces, 1)
gmsh.option.setNumber("Mesh.SaveAll", 0)
gmsh.write(out)
print("faces", len(faces))
gmsh.finalize()
