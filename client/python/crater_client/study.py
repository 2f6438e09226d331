"""Studies (crater.v1.StudyService): parameter sweeps with replicas, their tables and plots.

    study = client.submit_study("deploy/scenes/tiny.json",
                                axes=[{"path": "projectile.drop_height", "values": [0.02, 0.05]},
                                      {"path": "bed.settling_friction", "values": [0.1, 0.3]}],
                                replicas={"impact_points": [{"x": 0}, {"x": 0.004}]})
    for event in study.watch():        # members' state changes and rows as they land
        print(event.kind, event.data)
    runs = study.table()               # pandas DataFrame, one row per run
    points = study.summary()           # one row per point: <observable>_mean/_sd/_se, n
    study.plot(x="projectile.drop_height", y="penetration_depth_m", hue="bed.settling_friction")
    study.fetch("study.h5")            # the table and every member's projectile time series
"""
import dataclasses
import hashlib
import json
import pathlib
import time
from typing import Any, Iterator, Optional

import grpc
from google.protobuf import json_format

from . import _stubs  # noqa: F401  (puts the generated modules on sys.path)
from ._rpc import TERMINAL_STATES, CraterError, _call, _error, _message_dict, _spec_text
from crater.v1 import events_pb2, study_pb2, study_pb2_grpc, summary_pb2  # noqa: E402

# The RunSummary's yes/no fields: not in the study's numeric table (no mean of a flag), but a
# column of table() each, so that e.g. a censored t_c can be told from a measured one.
_FLAGS = [f.name for f in summary_pb2.RunSummary.DESCRIPTOR.fields
          if f.type == f.TYPE_BOOL and f.label != f.LABEL_REPEATED]


@dataclasses.dataclass
class StudyEvent:
    """kind: "member" (a member's new state), "row" (a finished run's row) or "state"."""
    seq: int
    kind: str
    data: Any
    message: Any  # the crater.v1.StudyEvent


def _value(text: str):
    """An axis value as Python (numbers, dicts), or a case's label as it is."""
    try:
        return json.loads(text)
    except ValueError:
        return text


def _member_columns(m, axis_names) -> dict:
    row = {"member": m.index, "point": m.point, "replica": m.replica, "job_id": m.job_id,
           "state": events_pb2.JobState.Name(m.state)}
    for name in axis_names:
        row[name] = _value(m.parameters.get(name, ""))
    row.update(seed=m.seed, impact_x_m=m.impact_x_m, impact_z_m=m.impact_z_m)
    return row


def _definition(base, axes, replicas, name) -> "study_pb2.StudyDefinition":
    definition = {"name": name, "base": json.loads(_spec_text(base)), "axes": list(axes or [])}
    if replicas:
        definition["replicas"] = replicas
    return json_format.ParseDict(definition, study_pb2.StudyDefinition())


class Study:
    """A submitted study. `info` is the last crater.v1.Study seen from the server."""

    def __init__(self, client, info):
        self._client, self.info = client, info
        self._stub = study_pb2_grpc.StudyServiceStub(client._channel)

    def _rpc(self, name, request, **kwargs):
        return _call(getattr(self._stub, name), request, client=self._client, metadata=self._client._metadata,
                     timeout=kwargs.get("timeout", self._client._timeout))

    @property
    def id(self) -> str:
        return self.info.id

    @property
    def state(self) -> str:
        return events_pb2.JobState.Name(self.info.state)

    def refresh(self) -> "Study":
        self.info = self._rpc("GetStudy", study_pb2.GetStudyRequest(study_id=self.id))
        return self

    def watch(self, after_seq: int = 0, retries: int = 5) -> Iterator[StudyEvent]:
        """Study events after `after_seq` until the study ends, resumed after a broken stream."""
        failures = 0
        while True:
            request = study_pb2.WatchStudyRequest(study_id=self.id, after_seq=after_seq)
            try:
                for response in self._stub.WatchStudy(request, metadata=self._client._metadata):
                    if response.WhichOneof("kind") != "event":
                        continue
                    e = response.event
                    after_seq, failures = e.seq, 0
                    kind = e.WhichOneof("kind")
                    # Defaults included: the first member's index, point and replica are 0,
                    # which proto3 would leave out.
                    yield StudyEvent(e.seq, kind, _message_dict(getattr(e, kind)), e)
                    if kind == "state" and events_pb2.JobState.Name(e.state.state) in TERMINAL_STATES:
                        return
                return
            except grpc.RpcError as e:  # resume from the last seq seen
                failures += 1
                if e.code() != grpc.StatusCode.UNAVAILABLE or failures > retries:
                    raise _error(e, self._client) from None
                time.sleep(1.0)

    def wait(self, timeout: Optional[float] = None, poll: float = 1.0) -> "Study":
        """Polls until the study has ended (TimeoutError after `timeout` seconds)."""
        give_up = None if timeout is None else time.monotonic() + timeout
        while self.refresh().state not in TERMINAL_STATES:
            if give_up is not None and time.monotonic() > give_up:
                raise TimeoutError(f"study {self.id} still {self.state}")
            time.sleep(poll)
        return self

    def cancel(self) -> "Study":
        self.info = self._rpc("CancelStudy", study_pb2.CancelStudyRequest(study_id=self.id))
        return self

    def fetch(self, path) -> "pathlib.Path":
        """Downloads the study's HDF5 file (/runs, /points, /members/<i>/projectile: see
        solver/apps/crater_study_pack.cpp) to `path`, checking the SHA-256 the server sends."""
        path = pathlib.Path(path)
        partial = path.with_name(path.name + ".part")
        digest, expected = hashlib.sha256(), ""
        with open(partial, "wb") as out:
            request = study_pb2.DownloadStudyRequest(study_id=self.id)
            for chunk in _call(self._stub.DownloadStudy, request, client=self._client,
                               metadata=self._client._metadata):
                out.write(chunk.data)
                digest.update(chunk.data)
                expected = chunk.sha256 or expected
        if expected and digest.hexdigest() != expected:
            partial.unlink()
            raise CraterError("DATA_LOSS", f"download of study {self.id}: SHA-256 mismatch")
        partial.replace(path)
        return path

    def raw_table(self):
        """The crater.v1.StudyTable itself."""
        return self._rpc("GetStudyTable", study_pb2.GetStudyTableRequest(study_id=self.id))

    def table(self):
        """One row per run (pandas DataFrame): member, point, replica, job_id, state, one column
        per axis, seed, impact point, then every RunSummary number (NaN unless SUCCEEDED)."""
        import pandas as pd
        t = self.raw_table()
        rows = []
        for run in t.runs:
            row = _member_columns(run.member, t.axis_names)
            done = run.member.state == events_pb2.SUCCEEDED
            for name in t.observable_names:
                row[name] = getattr(run.summary, name) if done else float("nan")
            for name in _FLAGS:  # yes/no observables (came_to_rest, stopping_time_censored)
                row[name] = bool(getattr(run.summary, name)) if done else None
            rows.append(row)
        return pd.DataFrame(rows)

    def summary(self):
        """One row per point (pandas DataFrame): point, n, one column per axis, and
        <observable>_mean, _sd (sample) and _se for every RunSummary number; sd and se are NaN
        where they are undefined (n < 2), not 0, so that no zero error bar is drawn."""
        import pandas as pd
        t = self.raw_table()
        rows = []
        for p in t.points:
            row = {"point": p.point, "n": p.n}
            for name in t.axis_names:
                row[name] = _value(p.parameters.get(name, ""))
            for name in t.observable_names:
                s = p.observables[name]
                undefined = p.n < 2
                row.update({f"{name}_mean": s.mean if p.n > 0 else float("nan"),
                            f"{name}_sd": float("nan") if undefined else s.sd,
                            f"{name}_se": float("nan") if undefined else s.se})
            rows.append(row)
        return pd.DataFrame(rows)

    def plot(self, x: str, y: str, hue: Optional[str] = None, ax=None):
        """Means of observable `y` against axis `x` with standard-error bars (none where n = 1),
        one line per value of axis `hue`, into `ax` or a new figure; returns the Figure, as the
        crater_client.plots functions do. Chooses no matplotlib backend (Jupyter's stays)."""
        if ax is None:
            import matplotlib.pyplot as plt
            _, ax = plt.subplots(figsize=(6, 4))
        points = self.summary()
        groups = points.groupby(hue, sort=True) if hue else [(None, points)]
        for label, group in groups:
            group = group.sort_values(x)
            ax.errorbar(group[x], group[f"{y}_mean"], yerr=group[f"{y}_se"], marker="o", capsize=3,
                        label=None if hue is None else f"{hue} = {label}")
        ax.set_xlabel(x)
        ax.set_ylabel(f"{y} (mean ± s.e.)")
        if hue:
            ax.legend()
        return ax.figure

    def __repr__(self):
        return f"Study({self.id}, {self.state}, {self.info.members_succeeded}/{self.info.members_total} done)"


def submit_study(client, base, axes=(), replicas=None, name: str = "", request_id: str = "") -> Study:
    stub = study_pb2_grpc.StudyServiceStub(client._channel)
    request = study_pb2.SubmitStudyRequest(study=_definition(base, axes, replicas, name), request_id=request_id)
    info = _call(stub.SubmitStudy, request, client=client, metadata=client._metadata,
                 timeout=client._timeout)
    return Study(client, info)


def get_study(client, study_id: str) -> Study:
    return Study(client, study_pb2.Study(id=study_id)).refresh()


def list_studies(client) -> list:
    stub = study_pb2_grpc.StudyServiceStub(client._channel)
    found, token = [], ""
    while True:
        page = _call(stub.ListStudies, study_pb2.ListStudiesRequest(page_token=token), client=client,
                     metadata=client._metadata, timeout=client._timeout)
        found += [Study(client, s) for s in page.studies]
        token = page.next_page_token
        if not token:
            return found
