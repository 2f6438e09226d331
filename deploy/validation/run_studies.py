#!/usr/bin/python3
"""Runs the reproduction's studies through craterd and collects what the report reads
(deploy/validation/reproduce.sh calls it; see there for the whole procedure).

- Each study file is submitted with request id <file stem>-<sha256 of the file>: a rerun finds
  the study already submitted (also after a daemon restart) instead of queueing it twice, and
  an edited file is a new study.
- A member that FAILED (a solver killed when the machine stopped, for one) is run again as a
  single job with request id <its job id>-retry<k>, at most --retries times; its result stands
  in for the member's. A failure the solver reports about the impact itself (the projectile
  reached the container bottom) is not retried: it is the member's outcome, and the runs table
  keeps its `reason`.
- Collected into --collect: <stem>_runs.csv (one row per member: axes, seed, impact point, job,
  state, every RunSummary number) and results/<job id>.h5 of every finished run (the time series
  the figures need), each fetched once.
- With --archive DIR (the repository's docs/validation/data), the same layout again with each
  result file cut to what the report reads (the summary, the crater profile and height maps, the
  projectile's motion and, for runs struck on the axis, the θ slices; never the grains' frames,
  but for spun members struck on the axis a fine map of the final surface drawn from the last),
  compressed: small enough to commit as members finish, so the report can be written from the
  repository alone when the machine that ran the study is gone.
- A study carried to a new machine (its daemon's store gone, the archive committed): the members
  the archive holds as finished are not run again. The study is submitted whole (the same member
  numbering), each such member's job is cancelled as soon as it is seen queued or running, and its
  row is the archive's (its job id names its archived result).

usage: run_studies.py --server HOST:PORT --token T --collect DIR [--archive DIR] [--no-wait] STUDY.json ...
"""
import argparse
import hashlib
import json
import pathlib
import sys
import time

from crater_client import Client, CraterError

import top_view

POLL_S = 30.0


def request_id(path):
    return f"{path.stem}-{hashlib.sha256(path.read_bytes()).hexdigest()[:16]}"


def submit(client, path):
    definition = json.loads(path.read_text())
    return client.submit_study(definition["base"], axes=definition.get("axes", []),
                               replicas=definition.get("replicas"), name=definition.get("name", ""),
                               request_id=request_id(path))


# Failures the solver reports about the impact itself, not the machine: the solver is
# deterministic for one spec, so a retry ends the same way. Kept as the member's outcome (the
# runs table's `reason`), not retried.
PHYSICAL_FAILURES = ("the projectile reached the container bottom",)


def is_physical(reason):
    return any(reason.startswith(text) for text in PHYSICAL_FAILURES)


def retry_of(client, job_id, retries):
    """The retry job standing in for the FAILED member job `job_id`: the first of its retries that
    did not fail (submitting it if new: a submit with a known request id returns that job), else
    the last. None while the daemon refuses a new job because the user's queue is full: the next
    poll submits it."""
    job = client.job(job_id)
    if is_physical(job.info.reason):
        return job
    spec = job.info.spec_json
    for k in range(1, retries + 1):
        try:
            job = client.submit(spec, request_id=f"{job_id}-retry{k}")
        except CraterError as e:
            if e.code != "RESOURCE_EXHAUSTED":
                raise
            return None
        if job.state != "FAILED":
            break
    return job


def carried_over(archive_dir, stem):
    """The members of study `stem` the archive holds as finished, by member number: its runs
    table's SUCCEEDED rows whose cut result is archived too."""
    import pandas as pd
    path = archive_dir / f"{stem}_runs.csv" if archive_dir else None
    if path is None or not path.exists():
        return {}
    # Job ids are hex: read as text, or an id of digits alone would become a number.
    old = pd.read_csv(path, dtype={"job_id": str, "retry_job_id": str})
    return {int(row["member"]): row for _, row in old[old["state"] == "SUCCEEDED"].iterrows()
            if (archive_dir / "results" / f"{row['job_id']}.h5").exists()}


def _same_value(a, b):
    try:
        return float(a) == float(b) or (a != a and b != b)  # NaN == NaN: an absent axis value
    except (TypeError, ValueError):
        return str(a) == str(b)


def same_member(row, old):
    """Whether the archive's row `old` is the live table's member `row`: the same point, replica,
    axis values, seed and impact point (an edited study file renumbers its members)."""
    columns = list(row.index)
    identity = [c for c in columns[:columns.index("impact_z_m") + 1] if c not in ("job_id", "state")]
    return all(c in old.index and _same_value(row[c], old[c]) for c in identity)


def take_carried_over(client, table, carried):
    """Puts the archive's row in place of each carried-over member's, cancelling the job this
    daemon made for it while that job has not ended (it would only run the member again).
    Returns the table and the archived job ids put in (results no daemon here holds)."""
    from crater_client import CraterError
    put_in = set()
    for i, row in table.iterrows():
        old = carried.get(int(row["member"]))
        if old is None or row["job_id"] == old["job_id"] or not same_member(row, old):
            continue
        if row["state"] in ("QUEUED", "RUNNING"):
            try:
                client.job(row["job_id"]).cancel()
            except CraterError as e:  # it ended meanwhile: nothing left to stop
                if e.code not in ("FAILED_PRECONDITION", "NOT_FOUND"):
                    raise
        for name in table.columns.intersection(old.index):
            table.loc[i, name] = old[name]
        put_in.add(old["job_id"])
    return table, put_in


def member_rows(client, study, retries, carried=None):
    """(rows, all ended?, archived job ids) of one study: the table's runs, a FAILED member
    replaced by its retry, a member finished on an earlier machine by its archived row
    (`carried`; the ids of those rows' jobs are returned)."""
    table, put_in = take_carried_over(client, study.table(), carried or {})
    ended = True
    for i, row in table.iterrows():
        if row["state"] in ("QUEUED", "RUNNING"):
            ended = False
        if row["state"] != "FAILED" or retries == 0:
            continue
        job = retry_of(client, row["job_id"], retries)
        if job is None:
            ended = False
            continue
        if job.id != row["job_id"]:
            table.loc[i, "retry_job_id"] = job.id
        if job.state == "FAILED":
            table.loc[i, "reason"] = job.info.reason
        if job.state in ("QUEUED", "RUNNING"):
            ended = False
        elif job.state == "SUCCEEDED":
            summary = job.summary()
            for name in table.columns:
                if hasattr(summary, name):
                    table.loc[i, name] = getattr(summary, name)
            table.loc[i, ["job_id", "state"]] = [job.id, "SUCCEEDED"]
    return table, ended, put_in


def fetch_results(client, table, results, elsewhere=()):
    """Fetches every finished member's result once, but those of `elsewhere` (an earlier
    machine's jobs, whose results only the archive holds)."""
    results.mkdir(parents=True, exist_ok=True)
    for job_id in table.loc[table["state"] == "SUCCEEDED", "job_id"]:
        target = results / f"{job_id}.h5"
        if not target.exists() and job_id not in elsewhere:
            client.job(job_id).fetch(target)


# What every archived member keeps: the summary, the crater's profile and maps, and the
# projectile's vertical motion (the per-bed fits read every run's), its values as float32 (7
# digits, half the bytes); the θ slices only for runs struck on the axis (the temperature figure
# and the per-bed fraction read those).
ARCHIVED = ("h5md", "parameters", "observables/summary", "observables/crater_profile",
            "observables/height_map", "observables/projectile/position",
            "observables/projectile/velocity", "observables/projectile/acceleration")
ON_AXIS_ONLY = ("observables/granular_temperature_slice",)
NARROWED = ("observables/projectile/position/value", "observables/projectile/velocity/value",
            "observables/projectile/acceleration/value")


def h5py_address(item):
    import h5py
    return h5py.h5o.get_info(item.id).addr


def _copy_tree(src, dst, name, seen):
    """Copies object `name` of file `src` into `dst`, gzip-compressing datasets; an object reached
    again through another hard link (H5MD shares one time dataset between series) is linked, not
    copied twice."""
    item = src[name]
    address = h5py_address(item)
    if address in seen:
        dst[name] = dst[seen[address]]
        return
    seen[address] = name
    if hasattr(item, "keys"):
        group = dst.require_group(name)
        for key, value in item.attrs.items():
            group.attrs[key] = value
        for child in item:
            _copy_tree(src, dst, f"{name}/{child}", seen)
        return
    compress = {"compression": "gzip", "shuffle": True} if item.shape and item.size > 16 else {}
    data = item[()].astype("float32") if name in NARROWED else item[()]
    out = dst.create_dataset(name, data=data, maxshape=item.maxshape, **compress)
    for key, value in item.attrs.items():
        out.attrs[key] = value


def archive_result(source, target, on_axis=True, with_top_view=False):
    """Copies what the report reads of result file `source` to `target` (ARCHIVED, and with
    `on_axis` the θ slices); never the grains' frames (/particles, /xdmf: megabytes per run),
    but with `with_top_view` the final surface drawn from the last one (top_view.py)."""
    import h5py
    tmp = target.with_suffix(".tmp")
    with h5py.File(source, "r") as src, h5py.File(tmp, "w") as dst:
        for key, value in src.attrs.items():
            dst.attrs[key] = value
        seen = {}
        for name in ARCHIVED + (ON_AXIS_ONLY if on_axis else ()):
            if name in src:
                _copy_tree(src, dst, name, seen)
        if with_top_view:
            top_view.write(src, dst)
    tmp.replace(target)


def _lacks_top_view(target):
    import h5py
    with h5py.File(target, "r") as f:
        return top_view.GROUP not in f


def archive(table, stem, collect, archive_dir):
    """The study's runs table and its finished members' cut result files, each written once."""
    results = archive_dir / "results"
    results.mkdir(parents=True, exist_ok=True)
    table.to_csv(archive_dir / f"{stem}_runs.csv", index=False)
    done = table[table["state"] == "SUCCEEDED"]
    for _, row in done.iterrows():
        target = results / f"{row['job_id']}.h5"
        on_axis = abs(row["impact_x_m"]) < 1e-9 and abs(row["impact_z_m"]) < 1e-9
        # The spin figure's top views (the corona) are drawn from spun members struck on the axis;
        # members archived before the top view existed gain it while their full result is here.
        with_top_view = on_axis and "spin" in stem
        source = collect / "results" / f"{row['job_id']}.h5"
        if not target.exists() or (with_top_view and source.exists() and _lacks_top_view(target)):
            archive_result(source, target, on_axis=on_axis, with_top_view=with_top_view)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--server", required=True)
    parser.add_argument("--token", required=True)
    parser.add_argument("--collect", required=True, type=pathlib.Path)
    parser.add_argument("--archive", type=pathlib.Path, help="also keep the runs and cut results here (to commit)")
    parser.add_argument("--retries", type=int, default=2)
    parser.add_argument("--no-wait", action="store_true", help="collect what has finished and return")
    parser.add_argument("studies", nargs="+", type=pathlib.Path)
    args = parser.parse_args()
    client = Client(args.server, token=args.token, timeout=600)
    try:
        studies = {path.stem: submit(client, path) for path in args.studies}
    except CraterError as e:
        sys.exit(f"run_studies: a study was refused: {e}")
    args.collect.mkdir(parents=True, exist_ok=True)
    carried = {stem: carried_over(args.archive, stem) for stem in studies}
    for stem, members in carried.items():
        if members:
            print(f"{stem}: {len(members)} members carried over from the archive", flush=True)
    while True:
        all_ended = True
        for stem, study in studies.items():
            table, ended, elsewhere = member_rows(client, study, args.retries, carried[stem])
            all_ended = all_ended and ended
            table.to_csv(args.collect / f"{stem}_runs.csv", index=False)
            fetch_results(client, table, args.collect / "results", elsewhere)
            if args.archive:
                archive(table, stem, args.collect, args.archive)
            done = int((table["state"] == "SUCCEEDED").sum())
            print(f"{stem}: {done}/{len(table)} members done ({study.id})", flush=True)
        if all_ended or args.no_wait:
            return
        time.sleep(POLL_S)


if __name__ == "__main__":
    main()
