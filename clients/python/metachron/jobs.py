"""Job handles over a Client: a submitted job you can wait for, stream, cancel and read as
numpy arrays, and as_completed() over many.

    import metachron
    c = metachron.Client()
    jobs = [c.start("spec.json", {"solver.seed": s}) for s in range(4)]
    for job in metachron.as_completed(jobs):
        a = job.arrays()                  # tips_m: frames x cilia x 3, ...
        print(job.name, job.summary()["displacement_per_cycle_mm"])
    job.plot_live()                       # its tips drawn as the frames stream in
    df = job.dataframe()                  # pandas: one row per frame and cilium
    r = metachron.replicate(c, "spec.json", seeds=range(1, 5))
    print(r)                              # mean +- standard error over the seeds
"""
import math
import statistics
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
        tips_m, contact_force_n, friction_n, mean_contact_force_n (the floor force averaged over
        the interval since the previous frame) (frames x cilia x 3), contact_nodes (frames x cilia),
        centroid_m (frames x 3). SI units, cilium 1 (smallest x) first."""
        import numpy as np

        self.wait(check=False)
        frames = list(self.frames())
        vec = lambda v: (v.x, v.y, v.z)  # noqa: E731
        return {
            "time_s": np.array([f.time_s for f in frames]),
            "field_angle_deg": np.array([f.field_angle_deg for f in frames]),
            "tips_m": np.array([[vec(c.tip_m) for c in f.cilia] for f in frames]).reshape(len(frames), -1, 3),
            "contact_force_n": np.array([[vec(c.contact_force_n) for c in f.cilia] for f in frames]).reshape(
                len(frames), -1, 3),
            "friction_n": np.array([[vec(c.contact_tangential_n) for c in f.cilia] for f in frames]).reshape(
                len(frames), -1, 3),
            "mean_contact_force_n": np.array([[vec(c.mean_contact_force_n) for c in f.cilia] for f in frames]).reshape(
                len(frames), -1, 3),
            "contact_nodes": np.array([[c.contact_nodes for c in f.cilia] for f in frames], dtype=int).reshape(
                len(frames), -1),
            "centroid_m": np.array([vec(f.centroid_m) for f in frames]).reshape(len(frames), 3),
        }

    def dataframe(self):
        """The frames as a pandas DataFrame (python3-pandas), one row per frame and cilium:
        frame, time_s, field_angle_deg, cilium (1 = smallest x), tip_{x,y,z}_m,
        contact_force_{x,y,z}_n, friction_{x,y,z}_n, mean_contact_force_{x,y,z}_n, contact_nodes,
        centroid_{x,y,z}_m."""
        import numpy as np
        import pandas as pd

        a = self.arrays()
        frames, cilia = a["contact_nodes"].shape
        cols = {
            "frame": np.repeat(np.arange(frames), cilia),
            "time_s": np.repeat(a["time_s"], cilia),
            "field_angle_deg": np.repeat(a["field_angle_deg"], cilia),
            "cilium": np.tile(np.arange(1, cilia + 1), frames),
        }
        for name in ("tips_m", "contact_force_n", "friction_n", "mean_contact_force_n"):
            stem, unit = ("tip", "m") if name == "tips_m" else (name[:-2], "n")
            for k, axis in enumerate("xyz"):
                cols[f"{stem}_{axis}_{unit}"] = a[name][:, :, k].reshape(-1)
        cols["contact_nodes"] = a["contact_nodes"].reshape(-1)
        for k, axis in enumerate("xyz"):
            cols[f"centroid_{axis}_m"] = np.repeat(a["centroid_m"][:, k], cilia)
        return pd.DataFrame(cols)

    def plot_live(self, ax=None, refresh_s=1.0):
        """Draws each cilium's tip x (mm) against time as the frames stream in, redrawn at most
        every `refresh_s` seconds (in a notebook the figure updates in place), until the job
        ends. Returns (times_s, tips_x_mm) as numpy arrays (frames, frames x cilia)."""
        import matplotlib.pyplot as plt
        import numpy as np

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 3))
        fig = ax.figure
        display = _notebook_display()
        times, tips_x, lines, last = [], [], [], 0.0
        ax.set_xlabel("time (s)")
        ax.set_ylabel("tip x (mm)")
        ax.set_title(f"{self.name}: each cilium's tip")

        def redraw():
            x = np.array(tips_x)
            if not lines:
                lines.extend(ax.plot(times, x, lw=1))
            for k, line in enumerate(lines):
                line.set_data(times, x[:, k])
            ax.relim()
            ax.autoscale_view()
            if display is not None:
                display(fig)
            elif plt.isinteractive():
                plt.pause(0.001)  # draws and lets the window's event loop run
            else:
                fig.canvas.draw_idle()

        for frame in self.frames():
            times.append(frame.time_s)
            tips_x.append([c.tip_m.x * 1e3 for c in frame.cilia])
            if time.monotonic() - last >= refresh_s:
                redraw()
                last = time.monotonic()
        if times:
            redraw()
        return np.array(times), np.array(tips_x)

    @staticmethod
    def _state_name(job):
        from metachron.v1 import simulator_pb2

        return simulator_pb2.JobState.Name(job.state)

    def _is_ended(self, job):
        return self._state_name(job) in _ENDED_NAMES


def _notebook_display():
    """In a notebook, a function that shows a figure in place of the last one; else None."""
    try:
        from IPython import get_ipython
        from IPython.display import clear_output, display
    except ImportError:
        return None
    shell = get_ipython()
    if shell is None or "IPKernelApp" not in getattr(shell, "config", {}):
        return None

    def show(fig):
        clear_output(wait=True)
        display(fig)

    return show


class Replicates:
    """One spec over several noise seeds: each seed's value of a summary field, their mean,
    sample standard deviation and standard error."""

    def __init__(self, field, jobs, values):
        self.field = field
        self.jobs = jobs        # seed -> Job
        self.values = values    # seed -> value
        v = list(values.values())
        self.mean = statistics.mean(v) if v else math.nan
        self.sd = statistics.stdev(v) if len(v) > 1 else math.nan
        self.se = self.sd / math.sqrt(len(v)) if len(v) > 1 else math.nan

    def __repr__(self):
        return (f"{self.field}: {self.mean:+.4g} +- {self.se:.2g} (mean +- SE, sd {self.sd:.2g}, "
                f"{len(self.values)} seeds)")


def replicate(client, spec, seeds, field="displacement_per_cycle_mm", overrides=None, timeout=None):
    """Runs `spec` once per noise seed (solver.seed; the spec needs noise, solver.temperature_j
    > 0), all submitted at once, and returns their Replicates of summary `field`. A seed whose
    job did not succeed raises JobFailed naming it; the others keep running."""
    jobs = {}
    for seed in seeds:
        o = dict(overrides or {})
        o["solver.seed"] = int(seed)
        jobs[int(seed)] = client.start(spec, o)
    by_name = {j.name: s for s, j in jobs.items()}
    values = {}
    for job in as_completed(jobs.values(), timeout=timeout):
        values[by_name[job.name]] = job.summary()[field]
    return Replicates(field, jobs, dict(sorted(values.items())))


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
