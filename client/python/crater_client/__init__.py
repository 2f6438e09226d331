"""Python client of the crater impact service (crater.v1.ImpactService over gRPC).

    from crater_client import Client
    client = Client("127.0.0.1:50151", token="...")   # or Client(): as the crater CLI, from
                                       # CRATER_SERVER/CRATER_TOKEN or ~/.config/crater/client.json
    job = client.submit("deploy/scenes/tiny.json")
    for event in job.watch():          # live; resumes by sequence number after a disconnect
        if event.kind == "kinematics":
            print(event.data["time"][-1], event.data["velocity"][-1, 1])
    print(job.result()["penetration_depth_m"])
    job.fetch("result.h5")
    r = read_result("result.h5")       # numpy/pandas: r.kinematics, r.temperature, r.profile ...
    study = client.submit_study(base, axes=[...], replicas={...})  # crater_client.study

    python3 -m crater_client.plots result.h5 --out plots/   # kinematics, θ slices, crater, movie

crater_client.scaling calls the solver's scaling laws (Uehara, Katsuragi & Durian, Seguin, t_o)
through its shared library crater_scaling; crater_client.fits fits them with error bars
(docs/scaling_laws.md).

The gRPC stubs are generated from proto/ at build time (the build writes them to
crater_client/_generated/); Debian's python3-grpcio, python3-protobuf and python3-numpy are
all it needs.
"""
import pathlib as _pathlib

__all__ = ["Client", "CraterError", "EmptyResultWarning", "Event", "Job", "Study", "read_result",
           "__version__"]


def _project_version() -> str:
    """The project's version (CMake's project(VERSION)), which the build writes beside the stubs:
    the same as every executable's --version and summary.json's engine_version."""
    try:
        return (_pathlib.Path(__file__).parent / "_generated" / "VERSION").read_text().strip()
    except OSError:
        return "0+unbuilt"


__version__ = _project_version()


def __getattr__(name):
    # Loaded on first use, so that crater_client.plots works without the gRPC stubs.
    if name == "read_result":
        from . import results
        return results.read_result
    if name == "Study":
        from . import study
        return study.Study
    if name in ("Client", "CraterError", "EmptyResultWarning", "Event", "Job"):
        from . import client
        return getattr(client, name)
    raise AttributeError(f"module 'crater_client' has no attribute {name!r}")
