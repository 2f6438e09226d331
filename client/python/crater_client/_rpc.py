"""What the client's modules share about calling craterd: the error a refused call raises, a
job's final states, and how a spec and a message are turned into text and dicts. client.py and
study.py both import this, so neither imports the other at load time."""
import json
import pathlib

import grpc
from google.protobuf import json_format

TERMINAL_STATES = ("SUCCEEDED", "FAILED", "CANCELLED")


class CraterError(Exception):
    """A refused or failed call: `code` is the gRPC status name, `details` the server's words."""

    def __init__(self, code: str, details: str):
        super().__init__(f"{code}: {details}")
        self.code, self.details = code, details


TOKEN_HINT = ("set CRATER_TOKEN, pass Client(token=...), or put \"token\" in "
              "~/.config/crater/client.json (the service's operator gives out tokens)")


def _error(err, client=None) -> CraterError:
    """A gRPC error as a CraterError; for an unreachable server and a missing or refused token,
    what to do about it instead of gRPC's words (the code stays the gRPC status name)."""
    code, details = err.code().name, err.details() or ""
    address = getattr(client, "address", None) or "the server"
    if code == "UNAVAILABLE":
        text = (f"cannot reach craterd at {address} \u2014 is it running? Start it with "
                "`craterd --config FILE` (docs/operations.md), or name another server with "
                "Client(address) or CRATER_SERVER")
        if details and "Connection refused" not in details:
            # Something else than nobody listening (a TLS mismatch, a name that does not
            # resolve): keep gRPC's words after the advice.
            text += f" (gRPC: {details})"
        return CraterError(code, text)
    if code == "UNAUTHENTICATED" and client is not None:
        if not client._metadata:
            return CraterError(code, f"no token given: {TOKEN_HINT}")
        return CraterError(code, f"{details} (check the token: {TOKEN_HINT})")
    return CraterError(code, details)


def _call(fn, *args, client=None, **kwargs):
    try:
        return fn(*args, **kwargs)
    except grpc.RpcError as e:
        raise _error(e, client) from None


def _message_dict(message) -> dict:
    """A message as a dict with every field, defaults included, under its proto name: protobuf
    5.26 renamed including_default_value_fields to always_print_fields_with_no_presence, and
    Debian 12's 3.21 knows only the old name."""
    try:
        return json_format.MessageToDict(message, preserving_proto_field_name=True,
                                         always_print_fields_with_no_presence=True)
    except TypeError:
        return json_format.MessageToDict(message, preserving_proto_field_name=True,
                                         including_default_value_fields=True)


def _spec_text(spec) -> str:
    """A scene as JSON text, from a dict, a JSON string or the path of a JSON file."""
    if isinstance(spec, dict):
        return json.dumps(spec)
    if isinstance(spec, pathlib.Path) or (isinstance(spec, str) and not spec.lstrip().startswith("{")):
        return pathlib.Path(spec).read_text()
    return spec
