"""Client, Job and Event: a thin, typed layer over the generated gRPC stubs."""
import dataclasses
import hashlib
import json
import os
import pathlib
import time
import warnings
from typing import Any, Iterator, Optional

import grpc
import numpy as np

from ._rpc import (TERMINAL_STATES, CraterError, _call, _error,  # noqa: F401  (re-exported)
                   _message_dict, _spec_text)
from ._stubs import events_pb2, service_pb2, service_pb2_grpc, summary_pb2



class EmptyResultWarning(UserWarning):
    """A job SUCCEEDED but measured nothing: its projectile rests at or above the surface it
    struck (δ ≤ 0) or its surface shows no crater. Its numbers are kept; check the bed."""


DEFAULT_SERVER = "127.0.0.1:50151"



def connection_settings(address: Optional[str] = None, token: Optional[str] = None,
                        config=None) -> dict:
    """The server, token and CA file as the crater CLI finds them: the arguments, else the
    environment (CRATER_SERVER, CRATER_TOKEN), else a JSON config file {"server", "token",
    "ca"} (`config`, else CRATER_CONFIG, else ~/.config/crater/client.json if it exists), else
    the default server 127.0.0.1:50151 and no token."""
    settings = {"server": DEFAULT_SERVER, "token": "", "ca": ""}
    explicit = config or os.environ.get("CRATER_CONFIG")
    path = pathlib.Path(explicit) if explicit else pathlib.Path.home() / ".config" / "crater" / "client.json"
    if explicit or path.exists():
        try:
            found = json.loads(path.read_text())
        except (OSError, ValueError) as e:
            raise ValueError(f"the config file {path}: {e}") from None
        if not isinstance(found, dict):
            raise ValueError(f"the config file {path}: not a JSON object")
        settings.update({k: str(found[k]) for k in ("server", "token", "ca") if k in found})
    settings["server"] = os.environ.get("CRATER_SERVER", settings["server"])
    settings["token"] = os.environ.get("CRATER_TOKEN", settings["token"])
    if address is not None:
        settings["server"] = address
    if token is not None:
        settings["token"] = token
    return settings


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
    return _message_dict(getattr(e, kind))


class _PhaseBars:
    """tqdm progress bars, one per solver phase (insert, settle, relax, trim, impact, ...): a new
    phase closes the previous bar at 100 % and opens its own at 0, so no bar runs backwards. A
    phase whose fraction is unknown shows its step only. Without tqdm installed it does nothing."""

    def __init__(self, job_id: str):
        try:
            from tqdm.auto import tqdm
        except ImportError:
            tqdm = None
        self._tqdm, self._job_id, self._bar, self._phase = tqdm, job_id, None, None
        self.phases = []  # the phases a bar was opened for, in order

    def _open(self, phase: str):
        self._close(done=True)
        self._phase = phase
        self.phases.append(phase)
        if self._tqdm is None:
            return
        options = dict(total=100.0, desc=f"job {self._job_id} {phase}", unit="%",
                       bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f} % {postfix}")
        try:
            self._bar = self._tqdm(**options)
        except ImportError:  # Jupyter without ipywidgets: tqdm's notebook bar cannot draw
            from tqdm.std import tqdm
            self._tqdm = tqdm
            self._bar = tqdm(**options)

    def _close(self, done: bool):
        if self._bar is not None:
            if done:
                self._bar.n = 100.0
                self._bar.refresh()
            self._bar.close()
        self._bar = None

    def progress(self, p):
        if p.phase != self._phase:
            self._open(p.phase)
        if self._bar is None:
            return
        if p.fraction_done >= 0:
            self._bar.n = max(0.0, min(100.0, 100.0 * p.fraction_done))
        eta = f", ETA {p.eta_seconds:.0f} s" if p.eta_seconds >= 0 else ""
        self._bar.set_postfix_str(f"step {p.step}{eta}")
        self._bar.refresh()

    def state(self, state: str):
        if self._bar is not None:
            self._bar.set_postfix_str(state)
        self._close(done=state == "SUCCEEDED")

    def close(self):
        self._close(done=False)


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

    @property
    def resumes(self) -> int:
        """Times the daemon resumed this job from a checkpoint (its solver died with the daemon)."""
        return self.info.resumes

    @property
    def resumed_from(self) -> str:
        """Where the last resume started, "step N (checkpoint-N.h5)"; "" if never resumed."""
        return self.info.resumed_from

    def refresh(self) -> "Job":
        self.info = self._client._rpc("GetJob", service_pb2.GetJobRequest(job_id=self.id))
        return self

    def _responses(self, after_seq: int, retries: int, timeout: Optional[float]):
        """Events and heartbeats (None) after `after_seq` until the job ends. A broken stream is
        resumed from the last sequence number received (up to `retries` times in a row), so no
        event is seen twice. `timeout`: seconds for the whole watch (DEADLINE_EXCEEDED after)."""
        last, failures = after_seq, 0
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            request = service_pb2.WatchJobRequest(job_id=self.id, after_seq=last)
            remaining = None if deadline is None else max(0.0, deadline - time.monotonic())
            try:
                for response in self._client._stub.WatchJob(request, metadata=self._client._metadata,
                                                            timeout=remaining):
                    failures = 0
                    if response.WhichOneof("kind") != "event":
                        yield None  # a heartbeat: the job is quiet (e.g. queued)
                        continue
                    e = response.event
                    last = e.seq
                    event = Event(e.seq, e.WhichOneof("kind"), _event_data(e), e)
                    yield event
                    if event.kind == "state" and event.data["state"] in TERMINAL_STATES:
                        return
                return
            except grpc.RpcError as err:
                if err.code() == grpc.StatusCode.DEADLINE_EXCEEDED and deadline is not None:
                    raise TimeoutError(f"job {self.id} still running after {timeout} s") from None
                if err.code() not in (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.DEADLINE_EXCEEDED):
                    raise _error(err, self._client) from None
                failures += 1
                if failures > retries:
                    raise _error(err, self._client) from None
                time.sleep(min(2.0 ** failures * 0.1, 5.0))

    def watch(self, after_seq: int = 0, retries: int = 5, progress: bool = False) -> Iterator[Event]:
        """Events after `after_seq` until the job ends. A broken stream is resumed from the last
        sequence number received (up to `retries` times in a row), so no event is seen twice.
        progress=True shows tqdm progress bars (in a notebook too) while iterating, one per
        solver phase, each with its ETA once the solver has measured its rate."""
        bars = _PhaseBars(self.id) if progress else None
        try:
            for event in self._responses(after_seq, retries, None):
                if event is None:
                    continue
                if bars is not None and event.kind == "progress":
                    bars.progress(event.message.progress)
                elif bars is not None and event.kind == "state" and event.data["state"] in TERMINAL_STATES:
                    bars.state(event.data["state"])
                yield event
        finally:
            if bars is not None:
                bars.close()

    def wait(self, timeout: Optional[float] = None) -> "Job":
        """Blocks until the job has ended; returns it refreshed. Raises TimeoutError after
        `timeout` seconds, also while the job is queued and nothing but heartbeats arrive."""
        deadline = None if timeout is None else time.monotonic() + timeout
        for _ in self._responses(0, 5, timeout):
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError(f"job {self.id} still running after {timeout} s")
        return self.refresh()

    def summary(self) -> "summary_pb2.RunSummary":
        """The run's summary as the typed crater.v1.RunSummary message (summary.penetration_depth_m, ...).
        A physically empty result (δ ≤ 0 or no crater: the solver's "physically empty" warnings)
        also raises an EmptyResultWarning (Python's warnings, shown once per place)."""
        summary = self._client._rpc("GetResult", service_pb2.GetResultRequest(job_id=self.id))
        for text in summary.warnings:
            if text.startswith("physically empty"):
                warnings.warn(f"job {self.id}: {text}", EmptyResultWarning, stacklevel=3)
        return summary

    def result(self) -> dict:
        """The run's summary (crater.v1.RunSummary) as a dict with the summary.json keys."""
        return _message_dict(self.summary())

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
            for chunk in _call(self._client._stub.DownloadResult, request, client=self._client,
                               metadata=self._client._metadata):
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
    """A connection to craterd. The server and token are found as the crater CLI finds them
    (connection_settings): the arguments, else CRATER_SERVER and CRATER_TOKEN, else the JSON
    config file (`config`, CRATER_CONFIG or ~/.config/crater/client.json), else 127.0.0.1:50151.
    `token` is the user's bearer token from the server's config; `root_certificates` (PEM bytes
    of the server's certificate or its CA, or the config file's "ca" path) makes it a TLS
    connection, as a server with a `tls` section in its config requires."""

    def __init__(self, address: Optional[str] = None, token: Optional[str] = None,
                 timeout: float = 60.0, root_certificates: Optional[bytes] = None, config=None):
        settings = connection_settings(address, token, config)
        self.address = settings["server"]
        if root_certificates is None and settings["ca"]:
            root_certificates = pathlib.Path(settings["ca"]).expanduser().read_bytes()
        if root_certificates is None:
            self._channel = grpc.insecure_channel(self.address)
        else:
            credentials = grpc.ssl_channel_credentials(root_certificates=root_certificates)
            self._channel = grpc.secure_channel(self.address, credentials)
        self._stub = service_pb2_grpc.ImpactServiceStub(self._channel)
        token = settings["token"]
        self._metadata = [("authorization", f"Bearer {token}")] if token else []
        self._timeout = timeout

    def _rpc(self, name: str, request):
        return _call(getattr(self._stub, name), request, client=self, metadata=self._metadata,
                     timeout=self._timeout)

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
        return [_message_dict(b) for b in response.beds]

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
