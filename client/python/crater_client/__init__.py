"""Python client of the crater impact service (crater.v1.ImpactService over gRPC).

    from crater_client import Client
    client = Client("127.0.0.1:50151", token="...")
    job = client.submit("deploy/scenes/tiny.json")
    for event in job.watch():          # live; resumes by sequence number after a disconnect
        if event.kind == "kinematics":
            print(event.data["time"][-1], event.data["velocity"][-1, 1])
    print(job.result()["penetration_depth_m"])
    job.fetch("result.h5")             # then h5py.File("result.h5")
    study = client.submit_study(base, axes=[...], replicas={...})  # crater_client.study

    python3 -m crater_client.plots result.h5 --out plots/   # kinematics, θ slices, crater, movie

crater_client.scaling calls the solver's scaling laws (Uehara, Katsuragi & Durian, Seguin, t_o)
through its shared library crater_scaling; crater_client.fits fits them with error bars
(docs/scaling_laws.md).

The gRPC stubs are generated from proto/ at build time (the build writes them to
crater_client/_generated/); Debian's python3-grpcio, python3-protobuf and python3-numpy are
all it needs.
"""
__all__ = ["Client", "CraterError", "Event", "Job", "Study"]


def __getattr__(name):
    # Loaded on first use, so that crater_client.plots works without the gRPC stubs.
    if name == "Study":
        from . import study
        return study.Study
    if name in __all__:
        from . import client
        return getattr(client, name)
    raise AttributeError(f"module 'crater_client' has no attribute {name!r}")
