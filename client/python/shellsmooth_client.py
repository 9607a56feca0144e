"""Python client of the shellsmooth gRPC service (docs/api.md) for CAE scripting.

Needs Debian's python3-grpcio and the stubs generated at build time into <build>/python
(put it on PYTHONPATH). Example:

    import shellsmooth_client as ss
    report, mesh_bytes = ss.smooth("geometry.msh", "mesh.msh", server="127.0.0.1:50051",
                                   on_progress=lambda p: print(p.iteration, p.failing),
                                   iterations=5)
"""

import os

import grpc
from shellsmooth.v1 import mesh_pb2, service_pb2, service_pb2_grpc, smoothing_pb2

CHUNK_BYTES = 1 << 20  # raw upload chunk (messages stay below the 4 MiB default limit)

_FORMATS = {
    ".msh": mesh_pb2.FILE_FORMAT_MSH,
    ".bdf": mesh_pb2.FILE_FORMAT_NASTRAN,
    ".nas": mesh_pb2.FILE_FORMAT_NASTRAN,
    ".dat": mesh_pb2.FILE_FORMAT_NASTRAN,
    ".vtu": mesh_pb2.FILE_FORMAT_VTU,
}


class SmoothError(RuntimeError):
    """A failed call: `code` is the grpc.StatusCode, the message names what is wrong."""

    def __init__(self, code, message):
        super().__init__(f"{code.name}: {message}")
        self.code = code


def file_format(path):
    base = path[:-3] if path.lower().endswith(".gz") else path  # gzip bytes: the server inflates
    ext = os.path.splitext(base)[1].lower()
    if ext not in _FORMATS:
        raise ValueError(f"{path}: unknown mesh format '{ext}'")
    return _FORMATS[ext]


def _options(**options):
    """SmoothOptions from keyword arguments named as its fields (e.g. iterations=5,
    stage="STAGE_BOTH", layers=2, no_lift=True)."""
    message = smoothing_pb2.SmoothOptions()
    for key, value in options.items():
        field = message.DESCRIPTOR.fields_by_name.get(key)
        if field is None:
            raise ValueError(f"unknown smoothing option '{key}'")
        if field.enum_type is not None and isinstance(value, str):
            value = field.enum_type.values_by_name[value].number
        setattr(message, key, value)
    return message


def _file_chunks(path, role):
    fmt = file_format(path)
    with open(path, "rb") as f:
        first = True
        while True:
            data = f.read(CHUNK_BYTES)
            if not data and not first:
                return
            chunk = mesh_pb2.DataChunk(file_bytes=data, format=fmt if first else 0)
            part = service_pb2.UploadPart(**{role: chunk})
            first = False
            yield part
            if not data:
                return


def _requests(spec, geometry_path, mesh_path):
    yield service_pb2.SmoothRequest(upload=service_pb2.UploadPart(spec=spec))
    for part in _file_chunks(geometry_path, "geometry"):
        yield service_pb2.SmoothRequest(upload=part)
    for part in _file_chunks(mesh_path, "mesh"):
        yield service_pb2.SmoothRequest(upload=part)


def channel(server, ca_cert=None):
    if ca_cert:
        with open(ca_cert, "rb") as f:
            return grpc.secure_channel(server, grpc.ssl_channel_credentials(f.read()))
    return grpc.insecure_channel(server)


def smooth(geometry_path, mesh_path, server="127.0.0.1:50051", on_progress=None,
           result_format=None, token=None, ca_cert=None, timeout=None, **options):
    """Smooths `mesh_path` on `geometry_path` with one Smooth call.

    Calls on_progress(progress) for every shellsmooth.v1.Progress streamed back. Returns
    (report, result_bytes): the shellsmooth.v1.SmoothingReport and the smoothed mesh file
    content (format of the mesh unless result_format, e.g. "FILE_FORMAT_VTU"). Raises
    SmoothError with the gRPC code on failure (INVALID_ARGUMENT names the node / element).
    """
    spec = service_pb2.UploadSpec(options=_options(**options),
                                  label=os.path.basename(os.path.dirname(
                                      os.path.abspath(mesh_path))))
    if result_format:
        spec.result_format = mesh_pb2.FileFormat.Value(result_format)
    metadata = [("authorization", f"Bearer {token}")] if token else None
    report, result = None, bytearray()
    with channel(server, ca_cert) as ch:
        stub = service_pb2_grpc.SmoothingServiceStub(ch)
        try:
            for response in stub.Smooth(_requests(spec, geometry_path, mesh_path),
                                        metadata=metadata, timeout=timeout):
                event = response.event
                kind = event.WhichOneof("event")
                if kind == "progress" and on_progress is not None:
                    on_progress(event.progress)
                elif kind == "report":
                    report = event.report
                elif kind == "result":
                    result += event.result.file_bytes
        except grpc.RpcError as e:
            raise SmoothError(e.code(), e.details()) from None
    return report, bytes(result)
