"""Client, Job and Event: a thin, typed layer over the generated gRPC stubs."""
import dataclasses
import hashlib
import json
import pathlib
import time
from typing import Any, Iterator, Optional

import grpc
import numpy as np
from google.protobuf import json_format

from ._stubs import events_pb2, service_pb2, service_pb2_grpc

TERMINAL_STATES = ("SUCCEEDED", "FAILED", "CANCELLED")


class CraterError(Exception):
    """A refused or failed call: `code` is the gRPC status name, `details` the server's words."""

    def __init__(self, code: str, details: str):
        super().__init__(f"{code}: {details}")
        self.code, self.details = code, details


def _call(fn, *args, **kwargs):
    try:
        return fn(*args, **kwargs)
    except grpc.RpcError as e:
        raise CraterError(e.code().name, e.details()) from None


@dataclasses.dataclass
class Event:
    """One event of a job: kind is "state", "progress", "kinematics", "temperature" or "summary".
    data holds numpy arrays for kinematics (time, position, velocity, acceleration,
    angular_velocity, contact_force; vectors as (n, 3)) and temperature (theta as (ny, nx),
    grain_count, x and y cell centres)."""
    seq: int
    kind: str
    data: Any
    message: Any  # the crater.v1.JobEvent itself


def _vectors(values) -> np.ndarray:
    return np.asarray(values, dtype=float).reshape(-1, 3)


def _event_data(e) -> Any:
    kind = e.WhichOneof("kind")
    if kind == "state":
        return {"state": events_pb2.JobState.Name(e.state.state), "reason": e.state.reason,
                "phase": e.state.phase}
    if kind == "kinematics":
        k = e.kinematics
        return {"step": np.asarray(k.step), "time": np.asarray(k.time_s),
                "position": _vectors(k.position_m), "velocity": _vectors(k.velocity_m_s),
                "acceleration": _vectors(k.acceleration_m_s2),
                "angular_velocity": _vectors(k.angular_velocity_rad_s),
                "contact_force": _vectors(k.contact_force_n)}
    if kind == "temperature":
        t = e.temperature
        return {"step": t.step, "time": t.time_s, "plane_z": t.plane_z_m, "cell": t.cell_m,
                "theta": np.asarray(t.theta_m2_s2).reshape(t.ny, t.nx),
                "grain_count": np.asarray(t.grain_count).reshape(t.ny, t.nx),
                "x": t.origin_x_m + (np.arange(t.nx) + 0.5) * t.cell_m,
                "y": t.origin_y_m + (np.arange(t.ny) + 0.5) * t.cell_m}
    return json_format.MessageToDict(getattr(e, kind), preserving_proto_field_name=True)


def _spec_text(spec) -> str:
    """A scene as JSON text, from a dict, a JSON string or the path of a JSON file."""
    if isinstance(spec, dict):
        return json.dumps(spec)
    if isinstance(spec, pathlib.Path) or (isinstance(spec, str) and not spec.lstrip().startswith("{")):
        return pathlib.Path(spec).read_text()
    return spec


class Job:
    """A submitted impact. `info` is the last crater.v1.Job seen from the server."""

    def __init__(self, client: "Client", info):
        self._client, self.info = client, info

    @property
    def id(self) -> str:
        return self.info.id

    @property
    def state(self) -> str:
        return events_pb2.JobState.Name(self.info.state)

    def refresh(self) -> "Job":
        self.info = self._client._rpc("GetJob", service_pb2.GetJobRequest(job_id=self.id))
        return self

    def watch(self, after_seq: int = 0, retries: int = 5) -> Iterator[Event]:
        """Events after `after_seq` until the job ends. A broken stream is resumed from the last
        sequence number received (up to `retries` times in a row), so no event is seen twice."""
        last, failures = after_seq, 0
        while True:
            request = service_pb2.WatchJobRequest(job_id=self.id, after_seq=last)
            try:
                for response in self._client._stub.WatchJob(request, metadata=self._client._metadata):
                    failures = 0
                    if response.WhichOneof("kind") != "event":
                        continue  # heartbeat
                    e = response.event
                    last = e.seq
                    event = Event(e.seq, e.WhichOneof("kind"), _event_data(e), e)
                    yield event
                    if event.kind == "state" and event.data["state"] in TERMINAL_STATES:
                        return
                return
            except grpc.RpcError as err:
                if err.code() not in (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.DEADLINE_EXCEEDED):
                    raise CraterError(err.code().name, err.details()) from None
                failures += 1
                if failures > retries:
                    raise CraterError(err.code().name, err.details()) from None
                time.sleep(min(2.0 ** failures * 0.1, 5.0))

    def wait(self, timeout: Optional[float] = None) -> "Job":
        """Blocks until the job has ended; returns it refreshed."""
        deadline = None if timeout is None else time.monotonic() + timeout
        for _ in self.watch():
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError(f"job {self.id} still running after {timeout} s")
        return self.refresh()

    def result(self) -> dict:
        """The run's summary (crater.v1.RunSummary) as a dict with the summary.json keys."""
        summary = self._client._rpc("GetResult", service_pb2.GetResultRequest(job_id=self.id))
        return json_format.MessageToDict(summary, preserving_proto_field_name=True,
                                         including_default_value_fields=True)

    def fetch(self, path, file: str = "h5") -> pathlib.Path:
        """Downloads result.h5 (or the .xmf sidecar with file="xmf") to `path`, checking the
        SHA-256 the server sends; the file appears under its name only when complete."""
        which = {"h5": service_pb2.DownloadResultRequest.RESULT_H5,
                 "xmf": service_pb2.DownloadResultRequest.RESULT_XMF}[file]
        path = pathlib.Path(path)
        partial = path.with_name(path.name + ".part")
        digest, expected = hashlib.sha256(), ""
        with open(partial, "wb") as out:
            request = service_pb2.DownloadResultRequest(job_id=self.id, file=which)
            for chunk in _call(self._client._stub.DownloadResult, request, metadata=self._client._metadata):
                out.write(chunk.data)
                digest.update(chunk.data)
                expected = chunk.sha256 or expected
        if expected and digest.hexdigest() != expected:
            partial.unlink()
            raise CraterError("DATA_LOSS", f"download of job {self.id}: SHA-256 mismatch")
        partial.replace(path)
        return path

    def cancel(self) -> "Job":
        self.info = self._client._rpc("CancelJob", service_pb2.CancelJobRequest(job_id=self.id))
        return self

    def __repr__(self):
        return f"Job({self.id}, {self.state})"


class Client:
    """A connection to craterd. `token` is the user's bearer token from the server's config;
    `root_certificates` (PEM bytes of the server's certificate or its CA) makes it a TLS
    connection, as a server with a `tls` section in its config requires."""

    def __init__(self, address: str = "127.0.0.1:50151", token: str = "", timeout: float = 60.0,
                 root_certificates: Optional[bytes] = None):
        if root_certificates is None:
            self._channel = grpc.insecure_channel(address)
        else:
            credentials = grpc.ssl_channel_credentials(root_certificates=root_certificates)
            self._channel = grpc.secure_channel(address, credentials)
        self._stub = service_pb2_grpc.ImpactServiceStub(self._channel)
        self._metadata = [("authorization", f"Bearer {token}")] if token else []
        self._timeout = timeout

    def _rpc(self, name: str, request):
        return _call(getattr(self._stub, name), request, metadata=self._metadata, timeout=self._timeout)

    def submit(self, spec, request_id: str = "") -> Job:
        """Submits a scene: a dict, a JSON string, or the path of a JSON file."""
        info = self._rpc("SubmitImpact", service_pb2.SubmitImpactRequest(spec_json=_spec_text(spec), request_id=request_id))
        return Job(self, info)

    def prepare_bed(self, spec, request_id: str = "") -> Job:
        """Prepares (and shares) the bed of a scene: a job of kind BED; watch or wait on it."""
        info = self._rpc("PrepareBed", service_pb2.PrepareBedRequest(spec_json=_spec_text(spec), request_id=request_id))
        return Job(self, info)

    def beds(self) -> list:
        """The prepared beds, newest first, as dicts (bed_hash, grains, packing_fraction, ...)."""
        response = self._rpc("ListBeds", service_pb2.ListBedsRequest())
        return [json_format.MessageToDict(b, preserving_proto_field_name=True) for b in response.beds]

    def job(self, job_id: str) -> Job:
        return Job(self, self._rpc("GetJob", service_pb2.GetJobRequest(job_id=job_id)))

    def jobs(self, state: str = "", owner: str = "") -> list:
        """All jobs visible to this user (newest first), optionally of one state."""
        found, token = [], ""
        while True:
            request = service_pb2.ListJobsRequest(owner=owner, page_token=token)
            if state:
                request.state = events_pb2.JobState.Value(state)
            page = self._rpc("ListJobs", request)
            found += [Job(self, j) for j in page.jobs]
            token = page.next_page_token
            if not token:
                return found

    def submit_study(self, base, axes=(), replicas=None, name: str = "", request_id: str = ""):
        """Submits a study (crater_client.study): `base` a scene (dict, JSON text or path), `axes`
        a list of {"path", "values"[, "zip"]} or {"name", "cases"} dicts, `replicas` a dict of
        "seeds", "impact_points" and/or "count". Every member is validated before any is queued."""
        from .study import submit_study
        return submit_study(self, base, axes, replicas, name, request_id)

    def study(self, study_id: str):
        from .study import get_study
        return get_study(self, study_id)

    def studies(self) -> list:
        """All studies visible to this user, newest first."""
        from .study import list_studies
        return list_studies(self)

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
