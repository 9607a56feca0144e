#!/usr/bin/python3
"""gmsh (python3-gmsh) as the peer of the shellsmooth MSH reader / writer tests.

Commands:
  dump IN OUT                 what gmsh reads from IN, as canonical text (see below)
  convert IN OUT_ASCII OUT_BIN  gmsh re-writes IN as MSH 4.1 ASCII and binary
  box OUT_ASCII OUT_BIN       an OpenCASCADE box meshed with Mesh.SaveParametric=1
  classify IN OUT_ASCII OUT_BIN  classifySurfaces + createGeometry: files with $Parametrizations

Dump format, entities sorted by (dim, tag), numbers with %.17g:
  entity D T phys P... bound B...   (curves: sorted unique |point tags|; others: signed, in order)
  nodes D T N         then N lines  n TAG X Y Z [U [V]]   (parametric coordinates when stored)
  elements D T TYPE N then N lines  e TAG NODE...
Exit code 0 on success.
"""
import gzip
import os
import sys
import tempfile

import gmsh


def fmt(x):
    return '%.17g' % float(x)


def open_msh(path):
    """gmsh.open, first inflating gzip input (gmsh reads only plain files)."""
    with open(path, 'rb') as f:
        packed = f.read(2) == b'\x1f\x8b'
    if not packed:
        gmsh.open(path)
        return
    fd, plain = tempfile.mkstemp(suffix='.msh')
    try:
        with os.fdopen(fd, 'wb') as out, gzip.open(path, 'rb') as src:
            out.write(src.read())
        gmsh.open(plain)
    finally:
        os.unlink(plain)


def dump(path_in, path_out):
    open_msh(path_in)
    out = []
    entities = sorted(gmsh.model.getEntities())
    for dim, tag in entities:
        phys = sorted(set(int(p) for p in gmsh.model.getPhysicalGroupsForEntity(dim, tag)))
        bound = []
        if dim > 0:
            b = gmsh.model.getBoundary([(dim, tag)], combined=False, oriented=True,
                                       recursive=False)
            bound = [int(t) for _, t in b]
            if dim == 1:
                bound = sorted(set(abs(t) for t in bound))
        out.append('entity %d %d phys %s bound %s' %
                   (dim, tag, ' '.join(map(str, phys)), ' '.join(map(str, bound))))
    for dim, tag in entities:
        tags, coord, param = gmsh.model.mesh.getNodes(dim, tag, False, True)
        if len(tags) == 0:
            continue
        out.append('nodes %d %d %d' % (dim, tag, len(tags)))
        npar = len(param) // len(tags)
        for i, t in enumerate(tags):
            vals = [coord[3 * i], coord[3 * i + 1], coord[3 * i + 2]]
            vals += [param[npar * i + k] for k in range(npar)]
            out.append('n %d %s' % (int(t), ' '.join(fmt(v) for v in vals)))
    for dim, tag in entities:
        types, etags, enodes = gmsh.model.mesh.getElements(dim, tag)
        for typ, et, en in sorted(zip(types, etags, enodes), key=lambda x: int(x[0])):
            if len(et) == 0:
                continue
            npe = len(en) // len(et)
            out.append('elements %d %d %d %d' % (dim, tag, int(typ), len(et)))
            for i, t in enumerate(et):
                out.append('e %d %s' % (int(t), ' '.join(str(int(n)) for n in
                                                         en[npe * i:npe * (i + 1)])))
    with open(path_out, 'w') as f:
        f.write('\n'.join(out) + '\n')


def write_both(out_ascii, out_bin):
    gmsh.option.setNumber('Mesh.MshFileVersion', 4.1)
    gmsh.option.setNumber('Mesh.Binary', 0)
    gmsh.write(out_ascii)
    gmsh.option.setNumber('Mesh.Binary', 1)
    gmsh.write(out_bin)


def main(argv):
    gmsh.initialize()
    gmsh.option.setNumber('General.Terminal', 0)
    cmd = argv[1]
    if cmd == 'dump':
        dump(argv[2], argv[3])
    elif cmd == 'convert':
        open_msh(argv[2])
        write_both(argv[3], argv[4])
    elif cmd == 'box':
        gmsh.model.add('box')
        gmsh.model.occ.addBox(0, 0, 0, 1, 2, 3)
        gmsh.model.occ.synchronize()
        gmsh.model.addPhysicalGroup(2, [1, 2], 7)
        gmsh.model.setPhysicalName(2, 7, 'two walls')
        gmsh.option.setNumber('Mesh.MeshSizeMax', 1.0)
        gmsh.model.mesh.generate(2)
        gmsh.option.setNumber('Mesh.SaveParametric', 1)
        gmsh.option.setNumber('Mesh.SaveAll', 1)
        write_both(argv[2], argv[3])
    elif cmd == 'classify':
        open_msh(argv[2])
        gmsh.model.mesh.classifySurfaces(0.7)
        gmsh.model.mesh.createGeometry()
        write_both(argv[3], argv[4])
    else:
        print('unknown command ' + cmd, file=sys.stderr)
        return 2
    gmsh.finalize()
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
