"""Job handles over a Client: a submitted job you can wait for, stream, cancel and read as
numpy arrays, and as_completed() over many.

    import metachron
    c = metachron.Client()
    jobs = [c.start("spec.json", {"solver.seed": s}) for s in range(4)]
    for job in metachron.as_completed(jobs):
        a = job.arrays()                  # tips_m: frames x cilia x 3, ...
        print(job.name, job.summary()["displacement_per_cycle_mm"])
"""
import time

from metachron.client import JobFailed, summary as job_summary

_ENDED_NAMES = ("SUCCEEDED", "FAILED", "CANCELLED")


class Job:
    """A job on a daemon, by name. Nothing is fetched until asked for."""

    def __init__(self, client, name):
        self.client = client
        self.name = name
        self._ended = None  # the Job message once it ended

    def __repr__(self):
        return f"Job({self.name!r})"

    def status(self):
        """The Job message as it is now (state, progress, error, summary)."""
        job = self.client.get(self.name)
        if self._is_ended(job):
            self._ended = job
        return job

    def state(self):
        """The state's name now: QUEUED, RUNNING, SUCCEEDED, FAILED or CANCELLED."""
        return self._state_name(self._ended if self._ended is not None else self.status())

    def done(self):
        return self._ended is not None or self._is_ended(self.status())

    def wait(self, timeout=None, check=True, on_progress=None):
        """Waits until it ends; returns the Job message. check=True raises JobFailed unless it
        SUCCEEDED."""
        if self._ended is None:
            self._ended = self.client.wait(self.name, timeout=timeout, on_progress=on_progress)
        if check and self._state_name(self._ended) != "SUCCEEDED":
            raise JobFailed(self._ended)
        return self._ended

    def summary(self, timeout=None):
        """summary.json of the ended job as a dict (waits for it; JobFailed unless it SUCCEEDED)."""
        return job_summary(self.wait(timeout=timeout))

    def frames(self, from_frame=0, omit_positions=True):
        """Its frames in order, live while it runs (resumes a dropped stream by itself)."""
        return self.client.frames(self.name, from_frame=from_frame, omit_positions=omit_positions)

    def cancel(self):
        return self.client.cancel(self.name)

    def arrays(self):
        """Every frame as numpy arrays (waits for the end): time_s and field_angle_deg (frames),
        tips_m, contact_force_n, friction_n (frames x cilia x 3), contact_nodes (frames x cilia),
        centroid_m (frames x 3). SI units, cilium 1 (smallest x) first."""
        import numpy as np

        self.wait(check=False)
        frames = list(self.frames())
        vec = lambda v: (v.x, v.y, v.z)  # noqa: E731
        return {
            "time_s": np.array([f.time_s for f in frames]),
            "field_angle_deg": np.degrees([f.field_angle_rad for f in frames]),
            "tips_m": np.array([[vec(c.tip_m) for c in f.cilia] for f in frames]).reshape(len(frames), -1, 3),
            "contact_force_n": np.array([[vec(c.contact_force_n) for c in f.cilia] for f in frames]).reshape(
                len(frames), -1, 3),
            "friction_n": np.array([[vec(c.contact_tangential_n) for c in f.cilia] for f in frames]).reshape(
                len(frames), -1, 3),
            "contact_nodes": np.array([[c.contact_nodes for c in f.cilia] for f in frames], dtype=int).reshape(
                len(frames), -1),
            "centroid_m": np.array([vec(f.centroid_m) for f in frames]).reshape(len(frames), 3),
        }

    @staticmethod
    def _state_name(job):
        from metachron.v1 import simulator_pb2

        return simulator_pb2.JobState.Name(job.state)

    def _is_ended(self, job):
        return self._state_name(job) in _ENDED_NAMES


def as_completed(jobs, timeout=None, poll=0.25):
    """Yields the jobs as they end, first ended first (each once); TimeoutError after `timeout`
    seconds with the ones still running named."""
    pending = list(jobs)
    deadline = None if timeout is None else time.monotonic() + timeout
    while pending:
        still = []
        for job in pending:
            if job.done():
                yield job
            else:
                still.append(job)
        pending = still
        if not pending:
            return
        if deadline is not None and time.monotonic() > deadline:
            raise TimeoutError(f"{len(pending)} job(s) still running after {timeout} s: "
                               + ", ".join(j.name for j in pending))
        time.sleep(poll)
