"""Generates the gRPC stubs (metachron/v1/*_pb2*.py) from proto/ while the package is built.

pyproject.toml holds the package's metadata; this file only adds the stubs, so that
`pip install ./clients/python` works from a clone without the C++ build tree. The protos are
found at $METACHRON_PROTO_DIR, else at ../../proto beside this file (the repository's layout).
"""
import os
import shutil
import subprocess
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
PROTOS = ("metachron/v1/jobspec.proto", "metachron/v1/simulator.proto")


def proto_dir() -> Path:
    d = Path(os.environ.get("METACHRON_PROTO_DIR", HERE.parent.parent / "proto"))
    missing = [p for p in PROTOS if not (d / p).is_file()]
    if missing:
        raise SystemExit(f"metachron: the protos {', '.join(missing)} are not under {d}: "
                         "install from a clone of the repository or set METACHRON_PROTO_DIR")
    return d


def tool(name: str, package: str) -> str:
    path = shutil.which(name)
    if path is None:
        raise SystemExit(f"metachron: {name} is needed to generate the gRPC stubs "
                         f"(Debian: apt-get install {package})")
    return path


class BuildWithStubs(build_py):
    def run(self):
        super().run()
        out = Path(self.build_lib)
        (out / "metachron" / "v1").mkdir(parents=True, exist_ok=True)
        protoc = tool("protoc", "protobuf-compiler")
        plugin = tool("grpc_python_plugin", "protobuf-compiler-grpc")
        src = proto_dir()
        subprocess.run([protoc, f"--proto_path={src}", f"--python_out={out}",
                        f"--grpc_python_out={out}", f"--plugin=protoc-gen-grpc_python={plugin}",
                        *(str(src / p) for p in PROTOS)], check=True)
        (out / "metachron" / "v1" / "__init__.py").touch()


setup(cmdclass={"build_py": BuildWithStubs})
