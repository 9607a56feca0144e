"""Smooths a case's shell mesh with one of gmsh's 2D smoothers on the case's discrete geometry.

Usage: /usr/bin/python3 gmsh_peer.py GEOMETRY.msh[.gz] MESH.msh[.gz] OUT.msh METHOD NITER

METHOD is a gmsh.model.mesh.optimize method ("Relocate2D" or "Laplace2D"), NITER its iteration
count. The geometry's facets become gmsh's discrete curves and surfaces (createGeometry builds
their parametrisations), the facets are then cleared and the shell mesh is merged onto the same
entity tags, so every mesh node is classified on the discrete entity the MSH file names; then
optimize(METHOD, niter=NITER) moves the nodes and OUT.msh (MSH 4.1, same entities) is written.

Prints one JSON object on stdout: {"method", "niter", "t_load" (reading both files and
createGeometry, s), "t_optimize" (the optimize call alone, s), "nodes" (in the mesh),
"moved" (nodes whose position the optimize call changed)}. Exit status 2 with a
message on stderr when gmsh is missing or an argument is wrong, 1 when gmsh fails.
"""
import gzip
import json
import os
import shutil
import sys
import tempfile
import time

METHODS = ("Relocate2D", "Laplace2D")


def plain_msh(path, folder, name):
    """Returns a path gmsh can read: PATH itself, or its gunzipped copy in FOLDER."""
    if not path.endswith(".gz"):
        return path
    out = os.path.join(folder, name)
    with gzip.open(path, "rb") as src, open(out, "wb") as dst:
        shutil.copyfileobj(src, dst)
    return out


def main(argv):
    if len(argv) != 6:
        sys.stderr.write(__doc__)
        return 2
    geometry, mesh, out, method, niter_text = argv[1:]
    if method not in METHODS:
        sys.stderr.write(f"gmsh_peer: METHOD '{method}' is not one of {', '.join(METHODS)}\n")
        return 2
    try:
        niter = int(niter_text)
    except ValueError:
        niter = -1
    if niter < 1:
        sys.stderr.write(f"gmsh_peer: NITER '{niter_text}' must be an integer >= 1\n")
        return 2
    for path in (geometry, mesh):
        if not os.path.isfile(path):
            sys.stderr.write(f"gmsh_peer: no file {path}\n")
            return 2
    try:
        import gmsh
    except ImportError:
        sys.stderr.write("gmsh_peer: python3-gmsh is not installed\n")
        return 2
    with tempfile.TemporaryDirectory(prefix="gmsh_peer_") as tmp:
        geometry = plain_msh(geometry, tmp, "geometry.msh")
        mesh = plain_msh(mesh, tmp, "mesh.msh")
        gmsh.initialize(["-noenv"])
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.option.setNumber("General.NumThreads", 1)
            t0 = time.perf_counter()
            gmsh.open(geometry)
            gmsh.model.mesh.createGeometry()
            gmsh.model.mesh.clear()
            gmsh.merge(mesh)
            tags, before, _ = gmsh.model.mesh.getNodes()
            t1 = time.perf_counter()
            gmsh.model.mesh.optimize(method, niter=niter)
            t2 = time.perf_counter()
            moved_tags, after, _ = gmsh.model.mesh.getNodes()
            where = dict(zip(tags, zip(before[0::3], before[1::3], before[2::3])))
            moved = sum(1 for i, tag in enumerate(moved_tags)
                        if where.get(tag) != (after[3 * i], after[3 * i + 1], after[3 * i + 2]))
            gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
            gmsh.option.setNumber("Mesh.SaveAll", 1)
            gmsh.write(out)
        except Exception as e:  # gmsh raises plain Exception with its last error
            sys.stderr.write(f"gmsh_peer: gmsh failed on {mesh}: {e}\n")
            return 1
        finally:
            gmsh.finalize()
    print(json.dumps({"method": method, "niter": niter, "t_load": t1 - t0,
                      "t_optimize": t2 - t1, "nodes": len(tags), "moved": moved}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
