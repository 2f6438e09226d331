"""Loads the protoc-generated modules (they import each other as crater.v1.*)."""
import os
import pathlib
import sys

_GENERATED = pathlib.Path(os.environ.get("CRATER_PYTHON_STUBS", pathlib.Path(__file__).parent / "_generated"))
if not (_GENERATED / "crater" / "v1" / "service_pb2.py").exists():
    raise ImportError(f"crater_client: no generated stubs in {_GENERATED}; build the project first "
                      "(cmake --build build --target crater_python_client) or set CRATER_PYTHON_STUBS")
if str(_GENERATED) not in sys.path:
    sys.path.insert(0, str(_GENERATED))

from crater.v1 import events_pb2, service_pb2, service_pb2_grpc, summary_pb2  # noqa: E402,F401
