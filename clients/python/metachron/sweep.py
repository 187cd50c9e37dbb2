"""Sweeps: many jobs at once, spread over one or more daemons, summaries collected."""
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Optional

from metachron.client import Client, summary
from metachron.v1 import simulator_pb2


@dataclass
class SweepResult:
    address: str             # the daemon that ran it (its --daemon-name in a pool)
    name: str                # jobs/ID
    state: str               # SUCCEEDED, FAILED, CANCELLED
    summary: Optional[dict]  # summary.json as a dict (None if the job has none)
    error: str = ""


def sweep(specs, addresses, overrides=None, timeout=None, on_progress=None, pool=False, **client_options):
    """Submits every spec (JobSpec, dict or JSON path; overrides[i] = {path: value} for spec i)
    and waits for all of them; returns one SweepResult per spec, in order.

    pool=False: independent daemons. Jobs go to them in turn (spec i to
    addresses[i % len(addresses)]), all submitted before any is waited for, so every daemon works
    through its queue in parallel with the others.

    pool=True: the daemons share one job store (metachrond --store postgresql://...). One client
    over all the addresses (or one "dns:///name:port" target) submits to the pool, any idle
    daemon runs any job, a job whose daemon dies is finished by another, and each result names
    the daemon that ran it."""
    if isinstance(addresses, str):
        addresses = [addresses]
    if not addresses:
        raise ValueError("sweep: no daemon addresses")
    clients = [Client(list(addresses), **client_options)] if pool else [Client(a, **client_options) for a in addresses]
    try:
        placed = []
        for i, spec in enumerate(specs):
            client = clients[i % len(clients)]
            placed.append((client, client.submit(spec, overrides[i] if overrides else None)))

        def wait(item):
            client, name = item
            job = client.wait(name, timeout=timeout, on_progress=on_progress)
            return SweepResult(job.daemon if pool and job.daemon else client.address, name, simulator_pb2.JobState.Name(job.state), summary(job),
                               job.error.message)

        with ThreadPoolExecutor(max_workers=max(1, min(32, len(placed)))) as pool:
            return list(pool.map(wait, placed))
    finally:
        for c in clients:
            c.close()
