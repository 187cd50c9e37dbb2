"""Python client of the metachron job daemon (metachrond, service metachron.v1.Simulator).

    import metachron
    c = metachron.Client("127.0.0.1:50051")
    job = c.submit("spec.json", overrides={"field.magnitude_t": 0.04})
    for frame in c.frames(job):          # resumes by itself if the connection drops
        print(frame.index, frame.centroid_m.x)
    print(metachron.summary(c.wait(job)))  # summary.json as a dict

    results = metachron.sweep(specs, ["host-a:50051", "host-b:50051"])

    jobs = [c.start(spec, {"solver.seed": s}) for s in range(4)]   # Job handles
    for j in metachron.as_completed(jobs):
        tips = j.arrays()["tips_m"]       # numpy, frames x cilia x 3

Install it with `pip install --no-build-isolation ./clients/python` (clients/python/README.md;
the gRPC stubs, metachron.v1.*_pb2, are generated from proto/ as it installs), or use the copy
the C++ build assembles in BUILD/python. Debian's python3-grpcio, python3-protobuf and
python3-numpy are all it needs; plots need python3-matplotlib, Job.dataframe() python3-pandas.
"""
# The client's names are imported on first use, so that `python3 -m metachron.plot` (and
# metachron.spec) work without the grpc packages and the generated stubs.
_LAZY = {
    "Client": "metachron.client", "JobFailed": "metachron.client", "summary": "metachron.client",
    "load_spec": "metachron.spec", "set_path": "metachron.spec", "SpecError": "metachron.spec",
    "UnknownEnumValue": "metachron.spec",
    "SweepResult": "metachron.sweep", "sweep": "metachron.sweep",
    "Job": "metachron.jobs", "as_completed": "metachron.jobs", "replicate": "metachron.jobs",
    "Replicates": "metachron.jobs",
}

__all__ = list(_LAZY)


def __getattr__(name):
    if name not in _LAZY:
        raise AttributeError(f"module 'metachron' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(_LAZY[name]), name)
