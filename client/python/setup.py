"""Build step of the shellsmooth-client distribution (metadata: pyproject.toml).

build_py also generates the shellsmooth.v1 stubs (*_pb2.py, *_pb2_grpc.py) from the .proto files
into the build directory, so the installed package carries them and the source tree carries
none. Tools, each overridable through the environment:
  SHELLSMOOTH_PROTO_DIR  folder holding shellsmooth/v1/*.proto (default: ../../proto, i.e. the
                         shellsmooth source tree this folder belongs to)
  PROTOC                 protoc (default: protoc on PATH; Debian: protobuf-compiler)
  GRPC_PYTHON_PLUGIN     gRPC's Python plugin (default: /usr/bin/grpc_python_plugin;
                         Debian: protobuf-compiler-grpc)
"""

import glob
import os
import shutil
import subprocess

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE_INIT = '"""{} (generated from the shellsmooth protos when the package was built)."""\n'


def _proto_dir():
    root = os.path.abspath(os.environ.get("SHELLSMOOTH_PROTO_DIR")
                           or os.path.join(HERE, "..", "..", "proto"))
    protos = sorted(glob.glob(os.path.join(root, "shellsmooth", "v1", "*.proto")))
    if not protos:
        raise SystemExit(f"shellsmooth-client: no shellsmooth/v1/*.proto under {root}; build "
                         "from the shellsmooth source tree or set SHELLSMOOTH_PROTO_DIR")
    return root, protos


def _tool(variable, name, default=None):
    path = os.environ.get(variable) or shutil.which(name) or default
    if not path or not os.access(path, os.X_OK):
        raise SystemExit(f"shellsmooth-client: {name} not found (install it or set {variable})")
    return path


class BuildPyWithStubs(build_py):
    """build_py that also writes the gRPC / protobuf stubs of shellsmooth.v1 into build_lib."""

    def run(self):
        super().run()
        root, protos = _proto_dir()
        protoc = _tool("PROTOC", "protoc")
        plugin = _tool("GRPC_PYTHON_PLUGIN", "grpc_python_plugin", "/usr/bin/grpc_python_plugin")
        out = os.path.abspath(self.build_lib)
        # Afresh: stubs of a proto since removed must not reach the wheel from an earlier build.
        shutil.rmtree(os.path.join(out, "shellsmooth"), ignore_errors=True)
        package_dir = os.path.join(out, "shellsmooth", "v1")
        os.makedirs(package_dir)
        command = [protoc, f"--proto_path={root}", f"--python_out={out}", f"--grpc_out={out}",
                   f"--plugin=protoc-gen-grpc={plugin}", *protos]
        self.announce("generating shellsmooth.v1 stubs: " + " ".join(command), level=2)
        subprocess.run(command, check=True)
        self._generated = []
        for package, name in ((os.path.join(out, "shellsmooth"), "shellsmooth"),
                              (package_dir, "shellsmooth.v1")):
            init = os.path.join(package, "__init__.py")
            with open(init, "w", encoding="utf-8") as f:
                f.write(PACKAGE_INIT.format(name))
            self._generated.append(init)
        self._generated += sorted(glob.glob(os.path.join(package_dir, "*_pb2*.py")))

    def get_outputs(self, include_bytecode=1):
        return super().get_outputs(include_bytecode) + list(getattr(self, "_generated", []))


setup(cmdclass={"build_py": BuildPyWithStubs})
