"""The Python client's upload formats (client/python/shellsmooth_client.py file_format): CAD
models (.step/.stp, .iges/.igs, .brep/.brp, also .gz) are geometry uploads of their FileFormat
and refused as meshes; facet_deflection reaches the wire as an option.
Usage: python_formats_test.py BUILD_DIR SOURCE_DIR"""
import os
import sys

build_dir, source_dir = sys.argv[1], sys.argv[2]
sys.path[:0] = [os.path.join(build_dir, "python"), os.path.join(source_dir, "client", "python")]

import shellsmooth_client as ss  # noqa: E402
from shellsmooth.v1 import mesh_pb2  # noqa: E402

for name, fmt in (("part.step", mesh_pb2.FILE_FORMAT_STEP), ("PART.STP", mesh_pb2.FILE_FORMAT_STEP),
                  ("part.stp.gz", mesh_pb2.FILE_FORMAT_STEP),
                  ("part.iges", mesh_pb2.FILE_FORMAT_IGES), ("part.igs", mesh_pb2.FILE_FORMAT_IGES),
                  ("part.brep", mesh_pb2.FILE_FORMAT_BREP), ("part.brp", mesh_pb2.FILE_FORMAT_BREP),
                  ("geometry.msh", mesh_pb2.FILE_FORMAT_MSH)):
    got = ss.file_format(name, "geometry")
    assert got == fmt, (name, got, fmt)
try:
    ss.file_format("part.step", "mesh")
except ValueError as e:
    assert "part.step" in str(e) and "geometry" in str(e), e
else:
    raise AssertionError("a STEP model was accepted as a mesh")
assert ss.file_format("mesh.bdf") == mesh_pb2.FILE_FORMAT_NASTRAN
options = ss._options(facet_deflection=0.0015)
assert options.HasField("facet_deflection") and options.facet_deflection == 0.0015, options
assert not ss._options().HasField("facet_deflection")
print("ok")
