"""A connection to one metachrond: submit, get, wait, frames (resumable), cancel, delete, list."""
import json
import os
import time
import uuid

import grpc

from metachron.spec import SpecError, load_spec, set_path
from metachron.v1 import simulator_pb2, simulator_pb2_grpc

_ENDED = (simulator_pb2.SUCCEEDED, simulator_pb2.FAILED, simulator_pb2.CANCELLED)
# Worth retrying a stream on: the daemon restarted, the network blinked.
_RETRYABLE = (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.DEADLINE_EXCEEDED, grpc.StatusCode.ABORTED,
              grpc.StatusCode.INTERNAL, grpc.StatusCode.UNKNOWN)


class JobFailed(RuntimeError):
    """wait(..., check=True) on a job that did not succeed."""

    def __init__(self, job):
        self.job = job
        state = simulator_pb2.JobState.Name(job.state)
        super().__init__(f"{job.name} {state}: {job.error.message}" if job.error.message else f"{job.name} {state}")


def default_token():
    """The bearer token the CLI would use: the first line of $METACHRON_TOKEN_FILE, else
    $METACHRON_TOKEN, else none."""
    path = os.environ.get("METACHRON_TOKEN_FILE")
    if path:
        try:
            with open(path, encoding="utf-8") as f:
                token = f.read().strip()
        except OSError as e:
            raise ValueError(f"METACHRON_TOKEN_FILE: cannot read '{path}': {e.strerror}") from None
        if not token:
            raise ValueError(f"METACHRON_TOKEN_FILE: '{path}' is empty")
        return token
    return os.environ.get("METACHRON_TOKEN", "")


def summary(job):
    """summary.json of an ended job as a dict (None when it has none, e.g. FAILED)."""
    return json.loads(job.summary.summary_json) if job.summary.summary_json else None


def _target(address):
    """A gRPC target for one address, a list of "ip:port" addresses (a pool), or a target as is."""
    if isinstance(address, (list, tuple)):
        if not address:
            raise ValueError("address: an empty list of daemons")
        if len(address) == 1:
            return address[0]
        if any(not a or not (a[0].isdigit() or a[0] == "[") for a in address):
            raise ValueError("address: a list takes ip:port addresses; for host names use one name that "
                             "resolves to every daemon, dns:///NAME:PORT")
        return ("ipv6:" if address[0].startswith("[") else "ipv4:") + ",".join(address)
    return address


class Client:
    def __init__(self, address=None, token=None, root_certificates=None, certificate_chain=None,
                 private_key=None, timeout=60.0):
        """address: "host:port" (default $METACHRON_SERVER or 127.0.0.1:50051), or for a pool of
        daemons sharing one store a list of "ip:port" addresses or one gRPC target such as
        "dns:///name:port" (calls are spread with gRPC's round_robin policy); token: bearer
        token (default: the file $METACHRON_TOKEN_FILE names, as the CLI's --token-file, else
        $METACHRON_TOKEN itself); root_certificates (PEM bytes) turns on TLS, with
        certificate_chain/private_key for mTLS."""
        self.address = _target(address or os.environ.get("METACHRON_SERVER") or "127.0.0.1:50051")
        token = token if token is not None else default_token()
        self._metadata = (("authorization", f"Bearer {token}"),) if token else ()
        self._timeout = timeout
        options = [("grpc.max_receive_message_length", 128 << 20), ("grpc.max_send_message_length", 128 << 20),
                   ("grpc.lb_policy_name", "round_robin")]
        if root_certificates is not None:
            creds = grpc.ssl_channel_credentials(root_certificates, private_key, certificate_chain)
            self._channel = grpc.secure_channel(self.address, creds, options)
        else:
            self._channel = grpc.insecure_channel(self.address, options)
        self._stub = simulator_pb2_grpc.SimulatorStub(self._channel)

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def submit(self, spec, overrides=None, request_id=None):
        """Submits a spec (JobSpec, dict or JSON path) with optional {path: value} overrides;
        returns the job's name ("jobs/ID"). Retried once on UNAVAILABLE: the request id makes
        the retry return the same job."""
        spec = load_spec(spec)
        for path, value in (overrides or {}).items():
            set_path(spec, path, value)
        req = simulator_pb2.SubmitJobRequest(spec=spec, request_id=request_id or f"py-{uuid.uuid4().hex}")
        for attempt in range(3):
            try:
                return self._stub.SubmitJob(req, timeout=300, metadata=self._metadata).name
            except grpc.RpcError as e:
                if e.code() in (grpc.StatusCode.INVALID_ARGUMENT, grpc.StatusCode.RESOURCE_EXHAUSTED):
                    self._raise_spec_error(spec, e)
                if e.code() != grpc.StatusCode.UNAVAILABLE or attempt == 2:
                    raise
                time.sleep(0.5 * 2 ** attempt)

    def start(self, spec, overrides=None, request_id=None):
        """submit(), returning a metachron.Job handle (wait, summary, frames, arrays, cancel)."""
        from metachron.jobs import Job

        return Job(self, self.submit(spec, overrides, request_id))

    def _raise_spec_error(self, spec, error):
        """SubmitJob refused the spec: SpecError with each problem, from ValidateSpec (the same
        checks); the RpcError as it was when the refusal is not the spec's (a full queue)."""
        try:
            checked = self._validate(spec)
        except grpc.RpcError:
            raise error from None
        if checked.ok:
            raise error
        violations = [(v.field, v.description) for v in checked.violations] or [("spec", checked.message)]
        raise SpecError(None, None, violations, checked.status) from None

    def validate(self, spec, overrides=None):
        """The problems SubmitJob would refuse the spec for, as [(field path, description)];
        [] when it would take it. Nothing is stored."""
        spec = load_spec(spec)
        for path, value in (overrides or {}).items():
            set_path(spec, path, value)
        return [(v.field, v.description) for v in self._validate(spec).violations]

    def _validate(self, spec):
        return self._stub.ValidateSpec(simulator_pb2.ValidateSpecRequest(spec=spec), timeout=300,
                                       metadata=self._metadata)

    def preset(self, name, decks=False):
        """A preset's spec (JobSpec) from the daemon: no C++ build needed on this side.
        decks=True: on the decks' own mesh and force files, as the daemon finds them (it must
        run with --decks; ValueError naming that otherwise)."""
        try:
            return self._stub.GetPreset(simulator_pb2.GetPresetRequest(name=name, decks=decks),
                                        timeout=self._timeout, metadata=self._metadata)
        except grpc.RpcError as e:
            if e.code() in (grpc.StatusCode.NOT_FOUND, grpc.StatusCode.FAILED_PRECONDITION):
                raise ValueError(e.details()) from None
            raise

    def get(self, name, full=False):
        view = simulator_pb2.FULL if full else simulator_pb2.BASIC
        return self._stub.GetJob(simulator_pb2.GetJobRequest(name=name, view=view), timeout=self._timeout,
                                 metadata=self._metadata)

    def wait(self, name, timeout=None, poll=0.25, on_progress=None, check=False):
        """Polls until the job ends; returns the Job. on_progress(job) is called at every poll;
        check=True raises JobFailed unless it SUCCEEDED. Rides out a daemon restart (up to a
        minute of UNAVAILABLE)."""
        deadline = None if timeout is None else time.monotonic() + timeout
        unreachable = 0
        while True:
            try:
                job = self.get(name)
                unreachable = 0
            except grpc.RpcError as e:  # a daemon restart resumes its jobs: wait for it a while
                unreachable += 1
                if e.code() != grpc.StatusCode.UNAVAILABLE or unreachable > 60:
                    raise
                time.sleep(1.0)
                continue
            if on_progress:
                on_progress(job)
            if job.state in _ENDED:
                if check and job.state != simulator_pb2.SUCCEEDED:
                    raise JobFailed(job)
                return job
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError(f"{name} still {simulator_pb2.JobState.Name(job.state)} after {timeout} s")
            time.sleep(poll)

    def frames(self, name, from_frame=0, omit_positions=False, retries=20):
        """Yields the job's frames from from_frame to its end, in order; a dropped stream is
        reopened at the next frame (no frame lost or repeated), up to `retries` times in a row."""
        next_index, failures = from_frame, 0
        while True:
            req = simulator_pb2.StreamFramesRequest(name=name, from_frame=next_index, omit_positions=omit_positions)
            try:
                for frame in self._stub.StreamFrames(req, metadata=self._metadata):
                    if frame.index != next_index:
                        raise RuntimeError(f"{name}: got frame {frame.index}, expected {next_index}")
                    next_index += 1
                    failures = 0
                    yield frame
                return
            except grpc.RpcError as e:
                failures += 1
                if e.code() not in _RETRYABLE or failures > retries:
                    raise
                time.sleep(min(0.25 * 2 ** failures, 5.0))

    def cancel(self, name):
        return self._stub.CancelJob(simulator_pb2.CancelJobRequest(name=name), timeout=self._timeout,
                                    metadata=self._metadata)

    def delete(self, name):
        self._stub.DeleteJob(simulator_pb2.DeleteJobRequest(name=name), timeout=self._timeout,
                             metadata=self._metadata)

    def list(self, states=()):
        """Yields every job, newest first (all pages); states: e.g. ["RUNNING"]."""
        req = simulator_pb2.ListJobsRequest(page_size=500, states=[
            simulator_pb2.JobState.Value(s) if isinstance(s, str) else s for s in states])
        while True:
            page = self._stub.ListJobs(req, timeout=self._timeout, metadata=self._metadata)
            yield from page.jobs
            if not page.next_page_token:
                return
            req.page_token = page.next_page_token
