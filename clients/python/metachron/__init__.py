"""Python client of the metachron job daemon (metachrond, service metachron.v1.Simulator).

    import metachron
    c = metachron.Client("127.0.0.1:50051")
    job = c.submit("spec.json", overrides={"field.magnitude_t": 0.04})
    for frame in c.frames(job):          # resumes by itself if the connection drops
        print(frame.index, frame.centroid_m.x)
    print(metachron.summary(c.wait(job)))  # summary.json as a dict

    results = metachron.sweep(specs, ["host-a:50051", "host-b:50051"])

The package is assembled at build time (BUILD/python/metachron): these modules next to the
stubs generated from proto/metachron/v1/*.proto (metachron.v1.*_pb2). Debian's python3-grpcio
and python3-protobuf are all it needs.
"""
from metachron.client import Client, JobFailed, summary
from metachron.spec import load_spec, set_path
from metachron.sweep import SweepResult, sweep

__all__ = ["Client", "JobFailed", "summary", "load_spec", "set_path", "SweepResult", "sweep"]
