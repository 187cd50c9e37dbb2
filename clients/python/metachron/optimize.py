"""Design studies: optimize a robot over spec parameters (docs/design.md).

A study file (JSON) names a base spec, the parameters to vary (as `--set` paths with ranges), the
objective (a path into each run's summary.json and a direction), constraints, the noise seeds per
candidate and how they are aggregated, and a budget. Trials are asked of Optuna (TPE by default,
CMA-ES or random), run as jobs — on one or more daemons, or locally with the `metachron` CLI —
and told back; the study's state is Optuna's storage (a SQLite file in the study's output folder),
so an interrupted study resumes where it stopped (`--resume`), rerunning only the trials that
were in flight. What it writes: trials.csv, best_spec.json and the plots.

    metachron optimize STUDY.json [--out DIR] [--server A,B,...] [--local N] [--resume] [--storage URL]
    python3 -m metachron.optimize STUDY.json ...
"""
import argparse
import concurrent.futures
import copy
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import warnings

from google.protobuf import json_format

from metachron.spec import SpecError, load_spec, set_path
from metachron.v1 import jobspec_pb2

KINDS = ("float", "log", "int", "choice")
SAMPLERS = ("tpe", "cmaes", "random")
AGGREGATES = ("mean", "mean-k-se")
STUDY_KEYS = ("name", "base", "set", "parameters", "enqueue", "objective", "constraints", "seeds", "budget",
              "sampler", "parallel")


class StudyError(ValueError):
    """A study file that cannot be run; `path` names the field (e.g. "parameters[1].float")."""

    def __init__(self, path, message):
        super().__init__(f"{path}: {message}")
        self.path = path


# --- the study file --------------------------------------------------------------------------

def _number(path, v):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise StudyError(path, f"{v!r} is not a finite number")
    return float(v)


def _summary_path(path, where):
    """A summary path as steps: "cilia_results[0].tip_excursion_m" -> ["cilia_results", 0, "tip_excursion_m"]."""
    if not isinstance(path, str) or not path:
        raise StudyError(where, "a summary.json path is required, e.g. displacement_per_cycle_mm")
    steps = []
    for part in path.split("."):
        m = re.fullmatch(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)", part)
        if not m:
            raise StudyError(where, f"'{path}' is not a summary path (names and [N] indices joined by '.')")
        steps.append(m.group(1))
        steps.extend(int(i) for i in re.findall(r"\[(\d+)\]", m.group(2)))
    return steps


def summary_value(summary, steps):
    """The value at `steps` in a summary dict; KeyError naming the first step that is missing."""
    v = summary
    for s in steps:
        if isinstance(s, int):
            if not isinstance(v, list) or s >= len(v):
                raise KeyError(s)
            v = v[s]
        else:
            if not isinstance(v, dict) or s not in v:
                raise KeyError(s)
            v = v[s]
    return v


class Study:
    """A study file, checked: every error names its field before any job is submitted."""

    def __init__(self, doc, study_dir=".", cli=None):
        if not isinstance(doc, dict):
            raise StudyError("study", "a JSON object is required")
        for key in doc:
            if key not in STUDY_KEYS:
                raise StudyError(key, f"unknown field (fields: {', '.join(STUDY_KEYS)})")
        self.name = doc.get("name") or "study"
        if not re.fullmatch(r"[A-Za-z0-9._-]{1,64}", str(self.name)):
            raise StudyError("name", f"'{self.name}': 1-64 letters, digits, '.', '_' or '-'")
        self.base = self._base(doc.get("base"), study_dir, cli)
        self.fixed = doc.get("set") or {}
        if not isinstance(self.fixed, dict):
            raise StudyError("set", "an object of {spec path: value}")
        for path, value in self.fixed.items():
            try:
                set_path(self.base, path, value)
            except (SpecError, ValueError, TypeError) as e:
                raise StudyError(f"set.{path}", str(e)) from None
        self.parameters = self._parameters(doc.get("parameters"))
        self.enqueue = self._enqueue(doc.get("enqueue") or [])
        obj = doc.get("objective")
        if not isinstance(obj, dict):
            raise StudyError("objective", 'required: {"path": SUMMARY_PATH, "direction": "maximize"|"minimize"}')
        self.objective_path = obj.get("path")
        self.objective_steps = _summary_path(self.objective_path, "objective.path")
        self.direction = obj.get("direction", "maximize")
        if self.direction not in ("maximize", "minimize"):
            raise StudyError("objective.direction", f"'{self.direction}' is not maximize or minimize")
        self.constraints = self._constraints(doc.get("constraints") or [])
        seeds = doc.get("seeds") or {}
        self.seed_count = int(_number("seeds.count", seeds.get("count", 1)))
        if not 1 <= self.seed_count <= 64 or seeds.get("count", 1) != self.seed_count:
            raise StudyError("seeds.count", f"{seeds.get('count')!r}: a whole number 1..64")
        self.aggregate = seeds.get("aggregate", "mean")
        if self.aggregate not in AGGREGATES:
            raise StudyError("seeds.aggregate", f"'{self.aggregate}' is not one of {', '.join(AGGREGATES)}")
        self.k = _number("seeds.k", seeds.get("k", 1.0))
        if self.aggregate == "mean-k-se" and self.seed_count < 2:
            raise StudyError("seeds.aggregate", "mean-k-se needs seeds.count >= 2 (a standard error)")
        if self.seed_count > 1 and self.base.solver.mode == jobspec_pb2.Solver.DESIGN:
            raise StudyError("seeds.count", f"{self.seed_count} seeds of a solver.mode DESIGN run (deterministic) "
                                            "are one run repeated (allowed 1 with DESIGN)")
        if self.seed_count > 1 and not self.base.solver.temperature_j > 0:
            raise StudyError("seeds.count", f"{self.seed_count} seeds of a run without noise (solver.temperature_j 0) "
                                            "are one run repeated")
        budget = doc.get("budget")
        if not isinstance(budget, dict) or "trials" not in budget:
            raise StudyError("budget.trials", "required: the number of trials, 1..100000")
        self.trials = budget["trials"]
        if isinstance(self.trials, bool) or not isinstance(self.trials, int) or not 1 <= self.trials <= 100000:
            raise StudyError("budget.trials", f"{self.trials!r}: a whole number 1..100000")
        self.wall_s = _number("budget.wall_s", budget.get("wall_s", math.inf)) if "wall_s" in budget else math.inf
        if not self.wall_s > 0:
            raise StudyError("budget.wall_s", f"{self.wall_s}: must be > 0")
        sampler = doc.get("sampler") or {}
        self.sampler = sampler.get("name", "tpe")
        if self.sampler not in SAMPLERS:
            raise StudyError("sampler.name", f"'{self.sampler}' is not one of {', '.join(SAMPLERS)}")
        if self.sampler == "cmaes" and any(p["kind"] == "choice" for p in self.parameters):
            raise StudyError("sampler.name", "cmaes takes numeric parameters only (a choice parameter is given)")
        self.sampler_seed = sampler.get("seed")
        self.parallel = doc.get("parallel", 1)
        if isinstance(self.parallel, bool) or not isinstance(self.parallel, int) or not 1 <= self.parallel <= 256:
            raise StudyError("parallel", f"{self.parallel!r}: trials in flight at once, 1..256")
        self.definition = self._definition(doc, study_dir)

    # What a trial's value means: every field but the budget, the trials in flight and the
    # enqueued trials (stored once, at the start), with a base spec file by its content, not its
    # path, so that an archived study resumes on another machine. A --resume of a study whose
    # definition changed would mix two experiments' trials in one ranking: open_study refuses it.
    DEFINITION_KEYS = ("name", "base", "set", "parameters", "objective", "constraints", "seeds", "sampler")

    @classmethod
    def _definition(cls, doc, study_dir):
        d = {k: doc[k] for k in cls.DEFINITION_KEYS if k in doc}
        spec = d["base"].get("spec")
        if isinstance(spec, str):
            path = spec if os.path.isabs(spec) else os.path.join(study_dir, spec)
            with open(path) as f:  # read by _base already
                d["base"] = {**d["base"], "spec": json.load(f)}
        return d

    @staticmethod
    def _base(base, study_dir, cli):
        if not isinstance(base, dict) or ("preset" in base) == ("spec" in base):
            raise StudyError("base", 'required: {"preset": NAME} (with "reference_dir") or {"spec": FILE or {...}}')
        if "spec" in base:
            spec = base["spec"]
            if isinstance(spec, str) and not os.path.isabs(spec):
                spec = os.path.join(study_dir, spec)
            try:
                return load_spec(spec)
            except (OSError, ValueError) as e:
                raise StudyError("base.spec", str(e)) from None
        cmd = [cli or "metachron", "preset", str(base["preset"])]
        if base.get("reference_dir"):
            ref = base["reference_dir"]
            cmd += ["--reference-dir", ref if os.path.isabs(ref) else os.path.join(study_dir, ref)]
        try:
            out = subprocess.run(cmd, capture_output=True, text=True, check=False)
        except OSError as e:
            raise StudyError("base.preset", f"cannot run '{cmd[0]}' to get the preset: {e.strerror}") from None
        if out.returncode != 0:
            raise StudyError("base.preset", (out.stderr.strip() or out.stdout.strip()).removeprefix("metachron: "))
        return load_spec(json.loads(out.stdout))

    def _parameters(self, params):
        if not isinstance(params, list) or not params:
            raise StudyError("parameters", "a list of {\"path\": SPEC_PATH, KIND: RANGE}, at least one")
        out, seen = [], set()
        for i, p in enumerate(params):
            where = f"parameters[{i}]"
            if not isinstance(p, dict) or not isinstance(p.get("path"), str):
                raise StudyError(f"{where}.path", "required: the spec path to vary, e.g. field.magnitude_t")
            kinds = [k for k in KINDS if k in p]
            if len(kinds) != 1:
                raise StudyError(where, f"one of {', '.join(KINDS)} is required, with its range")
            kind, rng = kinds[0], p[kinds[0]]
            path = p["path"]
            if path in seen:
                raise StudyError(f"{where}.path", f"'{path}' is varied twice")
            seen.add(path)
            if kind == "choice":
                if not isinstance(rng, list) or not rng:
                    raise StudyError(f"{where}.choice", "a non-empty list of values")
                probes = rng
            else:
                if not isinstance(rng, list) or len(rng) != 2:
                    raise StudyError(f"{where}.{kind}", "[low, high] is required")
                lo, hi = _number(f"{where}.{kind}[0]", rng[0]), _number(f"{where}.{kind}[1]", rng[1])
                if not lo < hi:
                    raise StudyError(f"{where}.{kind}", f"[{rng[0]}, {rng[1]}] is an empty range (low < high)")
                if kind == "log" and lo <= 0:
                    raise StudyError(f"{where}.log", f"[{rng[0]}, {rng[1]}]: a log range needs low > 0")
                if kind == "int" and (lo != int(lo) or hi != int(hi)):
                    raise StudyError(f"{where}.int", f"[{rng[0]}, {rng[1]}]: whole numbers")
                probes = [int(lo), int(hi)] if kind == "int" else [lo, hi]
            also = self._also(where, p.get("also", []), kind, seen)
            for v in probes:  # the paths exist and take the range's values (the validator checks the physics)
                for field, target, value in [(f"{where}.path", path, v)] + [
                        (f"{where}.also[{j}].path", a["path"], _mapped(a, v)) for j, a in enumerate(also)]:
                    try:
                        set_path(copy.deepcopy(self.base), target, value)
                    except (SpecError, ValueError, TypeError) as e:
                        raise StudyError(field, str(e)) from None
            out.append({"path": path, "kind": kind, "range": rng, "also": also})
        return out

    @staticmethod
    def _also(where, also, kind, seen):
        """Further spec paths a parameter sets (a symmetric design: both ends of a robot), each to
        scale * value + offset (default 1 and 0; a choice's values are copied as they are)."""
        if not isinstance(also, list):
            raise StudyError(f"{where}.also", 'a list of {"path": SPEC_PATH, "scale": A, "offset": B}')
        out = []
        for j, a in enumerate(also):
            at = f"{where}.also[{j}]"
            if not isinstance(a, dict) or not isinstance(a.get("path"), str):
                raise StudyError(f"{at}.path", "required: the spec path set with the parameter")
            unknown = set(a) - {"path", "scale", "offset"}
            if unknown:
                raise StudyError(at, f"unknown key(s) {', '.join(sorted(unknown))} (allowed: path, scale, offset)")
            if a["path"] in seen:
                raise StudyError(f"{at}.path", f"'{a['path']}' is set twice")
            seen.add(a["path"])
            scale, offset = _number(f"{at}.scale", a.get("scale", 1)), _number(f"{at}.offset", a.get("offset", 0))
            if kind == "choice" and (scale != 1 or offset != 0):
                raise StudyError(at, "a choice's value is copied as it is: no scale or offset")
            if kind == "int" and (scale != int(scale) or offset != int(offset)):
                raise StudyError(at, "an int parameter's scale and offset must be whole numbers")
            out.append({"path": a["path"], "scale": scale, "offset": offset})
        return out

    def _enqueue(self, trials):
        """Trials to run first, in order (a baseline such as the unmodified robot): each an object of
        parameter path -> value inside the parameter's range; parameters left out are sampled."""
        if not isinstance(trials, list):
            raise StudyError("enqueue", "a list of {PARAMETER_PATH: VALUE} objects, the trials to run first")
        kinds = {p["path"]: p for p in self.parameters}
        for i, t in enumerate(trials):
            where = f"enqueue[{i}]"
            if not isinstance(t, dict) or not t:
                raise StudyError(where, "an object {PARAMETER_PATH: VALUE, ...}")
            for path, v in t.items():
                p = kinds.get(path)
                if p is None:
                    raise StudyError(f"{where}.{path}", f"not a parameter of the study (parameters: {', '.join(kinds)})")
                if p["kind"] == "choice":
                    if v not in p["range"]:
                        raise StudyError(f"{where}.{path}", f"{v!r} is not one of the choices {p['range']}")
                    continue
                lo, hi = p["range"]
                if (isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= v <= hi
                        or (p["kind"] == "int" and v != int(v))):
                    whole = " (a whole number)" if p["kind"] == "int" else ""
                    raise StudyError(f"{where}.{path}", f"{v!r}: outside the parameter's range [{lo}, {hi}]{whole}")
        return [{path: (int(v) if kinds[path]["kind"] == "int" else v) for path, v in t.items()} for t in trials]

    @staticmethod
    def _constraints(cs):
        if not isinstance(cs, list):
            raise StudyError("constraints", 'a list of {"path": SUMMARY_PATH, "min"|"max"|"equals": VALUE}')
        out = []
        for i, c in enumerate(cs):
            where = f"constraints[{i}]"
            if not isinstance(c, dict):
                raise StudyError(where, 'an object {"path": SUMMARY_PATH, "min"|"max"|"equals": VALUE}')
            steps = _summary_path(c.get("path"), f"{where}.path")
            tests = [k for k in ("min", "max", "equals") if k in c]
            if not tests:
                raise StudyError(where, "one of min, max or equals is required")
            for k in ("min", "max"):
                if k in c:
                    _number(f"{where}.{k}", c[k])
            out.append({"path": c["path"], "steps": steps, **{k: c[k] for k in tests}})
        return out

    def trial_spec(self, params, seed_index):
        spec = copy.deepcopy(self.base)
        for p in self.parameters:
            if p["path"] not in params:
                continue
            value = params[p["path"]]
            set_path(spec, p["path"], value)
            for a in p["also"]:
                set_path(spec, a["path"], _mapped(a, value))
        if seed_index:
            spec.solver.seed = spec.solver.seed + seed_index
        return spec


def _mapped(also, value):
    """The value an `also` path gets: scale * value + offset, a choice's value as it is."""
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        return value
    out = also["scale"] * value + also["offset"]
    return int(out) if isinstance(value, int) else out


def check_summary_paths(study, cli):
    """The objective's and the constraints' paths checked against the summary.json of the base
    spec run for a microsecond with the local CLI (every run's summary has the same fields, some
    of them null until a cycle has passed), so that a wrong path fails before any trial runs."""
    spec = copy.deepcopy(study.base)
    spec.solver.duration_s = max(1e-6, spec.solver.time_step_s)
    spec.solver.replicas = 0
    spec.output.ClearField("frame_interval_s")
    spec.output.full_state_every = 0
    with tempfile.TemporaryDirectory(prefix="metachron-probe-") as d:
        path = os.path.join(d, "spec.json")
        with open(path, "w") as f:
            f.write(json_format.MessageToJson(spec, preserving_proto_field_name=True))
        try:
            p = subprocess.run([cli, "run", path, "--out", os.path.join(d, "run"), "--quiet"], capture_output=True,
                               text=True)
        except OSError as e:
            raise StudyError("base", f"cannot run '{cli}' to check the summary paths: {e.strerror}") from None
        if p.returncode != 0:
            why = (p.stderr.strip() or p.stdout.strip()).removeprefix("metachron: ")
            raise StudyError("base", f"the base spec does not run: {why}")
        with open(os.path.join(d, "run", "summary.json")) as f:
            summary = json.load(f)
    checks = [("objective.path", study.objective_path, study.objective_steps)]
    checks += [(f"constraints[{i}].path", c["path"], c["steps"]) for i, c in enumerate(study.constraints)]
    for where, path, steps in checks:
        try:
            summary_value(summary, steps)
        except KeyError:
            raise StudyError(where, f"'{path}' is not a field of summary.json (its fields: {', '.join(summary)}; "
                                    "docs/results.md lists them)") from None


# --- running trials ---------------------------------------------------------------------------

class Failed(Exception):
    """A run that gave no value: `infeasible` when its spec was refused (the validator's words)."""

    def __init__(self, message, infeasible=False, job=""):
        super().__init__(message)
        self.infeasible = infeasible
        self.job = job


class BadPath(Failed):
    """The objective or a constraint names a path the runs' summary.json does not have: every
    trial would fail the same way, so the study stops, naming the field."""

    def __init__(self, field, message):
        super().__init__(message)
        self.field = field


class LocalRunner:
    """Runs each trial's seeds with the `metachron` CLI, N at once, in OUT/runs/."""

    def __init__(self, cli, out_dir):
        self.cli, self.out_dir = cli, out_dir

    def run(self, spec, label):
        run_dir = os.path.join(self.out_dir, "runs", label)
        shutil.rmtree(run_dir, ignore_errors=True)  # a rerun of a trial that was in flight
        os.makedirs(os.path.dirname(run_dir), exist_ok=True)
        with tempfile.NamedTemporaryFile("w", suffix=".json", dir=os.path.dirname(run_dir), delete=False) as f:
            f.write(json_format.MessageToJson(spec, preserving_proto_field_name=True))
            path = f.name
        try:
            p = subprocess.run([self.cli, "run", path, "--out", run_dir, "--quiet"], capture_output=True, text=True)
        finally:
            os.unlink(path)
        message = (p.stderr.strip() or p.stdout.strip()).removeprefix("metachron: ")
        if p.returncode == 2:  # the CLI's exit code for a refused spec
            raise Failed(message, infeasible=True, job=run_dir)
        summary_path = os.path.join(run_dir, "summary.json")
        if p.returncode != 0 or not os.path.isfile(summary_path):
            raise Failed(message or f"metachron run exited {p.returncode}", job=run_dir)
        with open(summary_path) as f:
            summary = json.load(f)
        if not summary.get("complete"):
            raise Failed("the run did not complete", job=run_dir)
        return summary, run_dir


class ServiceRunner:
    """Runs each trial's seeds as jobs on a daemon, several daemons in turn, or a pool."""

    def __init__(self, addresses, pool=False):
        from metachron.client import Client

        import threading

        self.clients = [Client(list(addresses))] if pool else [Client(a) for a in addresses]
        self.turn = 0
        self.lock = threading.Lock()

    def run(self, spec, label):
        import grpc

        from metachron.client import summary as job_summary
        from metachron.v1 import simulator_pb2

        with self.lock:  # the daemons in turn
            client = self.clients[self.turn % len(self.clients)]
            self.turn += 1
        try:
            name = client.submit(spec, request_id=None)
        except SpecError as e:
            raise Failed(str(e), infeasible=e.status == "INVALID_ARGUMENT") from None
        except grpc.RpcError as e:
            raise Failed(e.details(), infeasible=e.code() == grpc.StatusCode.INVALID_ARGUMENT) from None
        job = client.wait(name)
        if job.state != simulator_pb2.SUCCEEDED:
            raise Failed(f"{name} {simulator_pb2.JobState.Name(job.state)}: {job.error.message}", job=name)
        return job_summary(job), name

    def close(self):
        for c in self.clients:
            c.close()


def aggregate(values, how, k, direction):
    n = len(values)
    mean = sum(values) / n
    if how == "mean" or n < 2:
        return mean
    se = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1) / n)
    return mean - k * se if direction == "maximize" else mean + k * se


def violations(study, summary):
    """The constraints a summary breaks, as text (empty: feasible)."""
    out = []
    for c in study.constraints:
        try:
            v = summary_value(summary, c["steps"])
        except KeyError:
            raise BadPath("constraints", f"'{c['path']}' is not in the run's summary.json") from None
        if "equals" in c and v != c["equals"]:
            out.append(f"{c['path']} = {v!r}, required {c['equals']!r}")
        if "min" in c and (v is None or v < c["min"]):
            out.append(f"{c['path']} = {v!r} < {c['min']}")
        if "max" in c and (v is None or v > c["max"]):
            out.append(f"{c['path']} = {v!r} > {c['max']}")
    return out


def evaluate(study, runner, number, params):
    """Runs a trial's seeds; returns its record (value, per-seed values, jobs, feasibility)."""
    values, jobs, broken = [], [], []
    for s in range(study.seed_count):
        spec = study.trial_spec(params, s)
        summary, job = runner.run(spec, f"trial-{number:05d}-seed-{spec.solver.seed}")
        jobs.append(job)
        try:
            v = summary_value(summary, study.objective_steps)
        except KeyError:
            raise BadPath("objective.path", f"'{study.objective_path}' is not in the run's summary.json "
                                            f"(its top-level fields: {', '.join(summary)})") from None
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            raise Failed(f"objective.path: '{study.objective_path}' is {v!r} in {job}, not a number", job=job)
        values.append(float(v))
        broken += violations(study, summary)
    return {"value": aggregate(values, study.aggregate, study.k, study.direction), "seed_values": values,
            "jobs": jobs, "violations": broken}


# --- the study loop (Optuna ask/tell) --------------------------------------------------------

def _suggest(trial, p):
    lo_hi = p["range"]
    if p["kind"] == "float":
        return trial.suggest_float(p["path"], float(lo_hi[0]), float(lo_hi[1]))
    if p["kind"] == "log":
        return trial.suggest_float(p["path"], float(lo_hi[0]), float(lo_hi[1]), log=True)
    if p["kind"] == "int":
        return trial.suggest_int(p["path"], int(lo_hi[0]), int(lo_hi[1]))
    return trial.suggest_categorical(p["path"], lo_hi)


def _constraints_func(trial):
    return trial.user_attrs.get("constraint_values", [0.0])


def _storage_holds(url, name):
    import optuna

    try:
        return name in [x.study_name for x in optuna.study.get_all_study_summaries(url, include_best_trial=False)]
    except Exception as e:  # the database cannot be reached, or is not Optuna's
        raise StudyError("--storage", f"cannot read the study storage: {type(e).__name__}: {e}") from None


def _stored_trials(url, name):
    import optuna

    try:
        return len(optuna.load_study(study_name=name, storage=url).get_trials(deepcopy=False))
    except KeyError:
        return 0


def open_study(study, out_dir, resume, storage_url=None):
    """The study in its storage: OUT/study.db (SQLite) by default, or `storage_url` (an SQLAlchemy
    URL, e.g. the pool's postgresql://...: the daemons' database holds the study beside its jobs)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    # TPE's constraints_func is marked experimental in Debian's Optuna; the study relies on it knowingly.
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    if storage_url is None:
        db = os.path.join(out_dir, "study.db")
        if os.path.exists(db) and not resume:
            raise StudyError("--out", f"{out_dir} holds a study already (study.db): --resume it, or give another --out")
        if resume and not os.path.exists(db):
            raise StudyError("--resume", f"{out_dir} holds no study (no study.db) to resume")
        storage_url = f"sqlite:///{db}"
    else:
        held = _storage_holds(storage_url, study.name)
        if held and not resume:
            raise StudyError("--storage", f"the storage holds a study named '{study.name}' already: --resume it, "
                                          "or rename the study")
        if resume and not held:
            raise StudyError("--resume", f"the storage holds no study named '{study.name}' to resume")
    seed = study.sampler_seed
    if resume and seed is not None:
        # A sampler made anew with the study's seed would start its sequence again and ask the
        # start-up trials' parameters once more: a resumed study's sampler is seeded past them.
        seed = int(seed) + _stored_trials(storage_url, study.name)
    if study.sampler == "cmaes":
        sampler = optuna.samplers.CmaEsSampler(seed=seed)
    elif study.sampler == "random":
        sampler = optuna.samplers.RandomSampler(seed=seed)
    else:
        sampler = optuna.samplers.TPESampler(seed=seed, constraints_func=_constraints_func if study.constraints else None)
    storage = optuna.storages.RDBStorage(storage_url)
    s = optuna.create_study(storage=storage, study_name=study.name, direction=study.direction, sampler=sampler,
                            load_if_exists=True)
    _check_definition(s, study, out_dir if storage_url.startswith("sqlite:") else storage_url)
    if not resume:  # stored as waiting trials: a resumed study has them already, run or not
        for params in study.enqueue:
            s.enqueue_trial(params)
    # Trials in flight when the study stopped (Ctrl-C, a crash, a lost daemon): failed, and their
    # parameters asked again first, so none is lost and none counts twice.
    for t in s.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        storage.set_trial_user_attr(t._trial_id, "error", "interrupted; rerun as a new trial")
        storage.set_trial_state_values(t._trial_id, optuna.trial.TrialState.FAIL)
        s.enqueue_trial(t.params)
    return s


def _check_definition(s, study, where):
    """Records the study's definition in its storage, or on --resume refuses one that differs
    from the recorded, naming the fields (a study stored before definitions were recorded takes
    this one)."""
    stored = s.user_attrs.get("definition")
    if stored is None:
        s.set_user_attr("definition", study.definition)
        return
    changed = [k for k in Study.DEFINITION_KEYS if stored.get(k) != study.definition.get(k)]
    if changed:
        raise StudyError("--resume", f"{where} holds study '{study.name}' as it was defined before: "
                                     f"{', '.join(changed)} changed since (a resume may change only budget, "
                                     "parallel and enqueue); restore the study file, or give another --out "
                                     "for the new study")


def _finished(s):
    import optuna

    done = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    ok = [t for t in s.get_trials(deepcopy=False) if t.state in done]
    failed = [t for t in s.get_trials(deepcopy=False) if t.state == optuna.trial.TrialState.FAIL
              and t.user_attrs.get("error") != "interrupted; rerun as a new trial"]
    return len(ok) + len(failed)


def best_trial(s):
    """The best feasible completed trial (None when there is none)."""
    import optuna

    good = [t for t in s.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
            if not t.user_attrs.get("violations")]
    if not good:
        return None
    sign = 1 if s.direction == optuna.study.StudyDirection.MAXIMIZE else -1
    return max(good, key=lambda t: sign * t.value)


def run_study(study, runner, out_dir, resume=False, log=print, storage_url=None):
    import optuna

    os.makedirs(out_dir, exist_ok=True)
    s = open_study(study, out_dir, resume, storage_url)
    start = time.monotonic()
    done_at_start = _finished(s)
    in_flight = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=study.parallel) as pool:
        def launch():
            t = s.ask()
            params = {p["path"]: _suggest(t, p) for p in study.parameters}
            in_flight[pool.submit(evaluate, study, runner, t.number, params)] = t

        while True:
            finished = _finished(s)
            while (finished + len(in_flight) < study.trials and len(in_flight) < study.parallel
                   and time.monotonic() - start < study.wall_s):
                launch()
            if not in_flight:
                break
            ready, _ = concurrent.futures.wait(in_flight, return_when=concurrent.futures.FIRST_COMPLETED)
            for f in ready:
                t = in_flight.pop(f)
                try:
                    r = f.result()
                except BadPath as e:
                    t.set_user_attr("error", f"{e.field}: {e}")
                    s.tell(t, state=optuna.trial.TrialState.FAIL)
                    raise StudyError(e.field, str(e)) from None
                except Failed as e:
                    t.set_user_attr("error", str(e))
                    t.set_user_attr("infeasible", e.infeasible)
                    if e.job:
                        t.set_user_attr("jobs", [e.job])
                    s.tell(t, state=optuna.trial.TrialState.FAIL)
                    log(f"trial {t.number}: {'infeasible' if e.infeasible else 'failed'}: {e}")
                    continue
                except Exception as e:  # a runner error (a daemon gone): recorded, never a value
                    t.set_user_attr("error", f"{type(e).__name__}: {e}")
                    s.tell(t, state=optuna.trial.TrialState.FAIL)
                    log(f"trial {t.number}: failed: {e}")
                    continue
                t.set_user_attr("seed_values", r["seed_values"])
                t.set_user_attr("jobs", r["jobs"])
                t.set_user_attr("violations", r["violations"])
                t.set_user_attr("constraint_values", [1.0] if r["violations"] else [0.0])
                s.tell(t, r["value"])
                n = _finished(s)
                best = best_trial(s)
                rate = (time.monotonic() - start) / max(1, n - done_at_start)
                eta = rate * max(0, study.trials - n)
                broken = f" (infeasible: {'; '.join(r['violations'])})" if r["violations"] else ""
                so_far = f"best {best.value:.6g} (trial {best.number})" if best else "no feasible trial yet"
                log(f"trial {t.number}: {r['value']:.6g}{broken} - {n}/{study.trials} done, {so_far}, "
                    f"ETA {int(eta // 60)}:{int(eta % 60):02d}")
    return s


# --- results a person reads -------------------------------------------------------------------

def write_results(study, s, out_dir):
    """trials.csv, best_spec.json and the plots; returns the files written."""
    import optuna

    written = []
    trials = sorted(s.get_trials(deepcopy=False), key=lambda t: t.number)
    paths = [p["path"] for p in study.parameters]
    csv_path = os.path.join(out_dir, "trials.csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["trial", "state", "value", "feasible"] + paths +
                   [f"seed_{i}_value" for i in range(study.seed_count)] + ["jobs", "error"])
        for t in trials:
            seeds = t.user_attrs.get("seed_values", [])
            w.writerow([t.number, t.state.name, "" if t.value is None else repr(t.value),
                        "" if t.state != optuna.trial.TrialState.COMPLETE else str(not t.user_attrs.get("violations")).lower()]
                       + [t.params.get(p, "") for p in paths]
                       + [repr(seeds[i]) if i < len(seeds) else "" for i in range(study.seed_count)]
                       + [" ".join(t.user_attrs.get("jobs", [])),
                          t.user_attrs.get("error", "") or "; ".join(t.user_attrs.get("violations", []))])
    written.append(csv_path)
    best = best_trial(s)
    if best is not None:
        spec = study.trial_spec(best.params, 0)
        spec.name = f"{study.name}-best"
        path = os.path.join(out_dir, "best_spec.json")
        with open(path, "w") as f:
            f.write(json_format.MessageToJson(spec, preserving_proto_field_name=True) + "\n")
        written.append(path)
    written += _plots(study, trials, out_dir)
    written += _importance(study, s, out_dir)
    return written


def _importance(study, s, out_dir):
    """importance.json and a bar chart: each parameter's share of the objective's variance over the
    completed trials (Optuna's fANOVA, seed 0; python3-sklearn), once two trials have completed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import optuna

    from metachron.plot import save_figure

    done = s.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    if len(done) < 2:
        return []
    shares = optuna.importance.get_param_importances(
        s, evaluator=optuna.importance.FanovaImportanceEvaluator(seed=0))
    out = []
    path = os.path.join(out_dir, "importance.json")
    with open(path, "w") as f:
        json.dump({"evaluator": "fanova", "completed_trials": len(done), "importance": dict(shares)}, f, indent=1)
    out.append(path)
    fig, ax = plt.subplots(figsize=(7, 0.6 * len(shares) + 1.6))
    names = list(shares)[::-1]
    ax.barh(names, [shares[n] for n in names], color="C0")
    ax.set_xlim(0, 1)
    ax.set_xlabel(f"share of the variance of {study.objective_path} (fANOVA)")
    ax.set_title(f"{study.name}: parameter importance over {len(done)} completed trials")
    fig.tight_layout()
    save_figure(fig, out_dir, "importance", out)
    plt.close(fig)
    return out


def _plots(study, trials, out_dir):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import optuna

    from metachron.plot import save_figure

    done = [t for t in trials if t.state == optuna.trial.TrialState.COMPLETE]
    if not done:
        return []
    out = []
    sign = 1 if study.direction == "maximize" else -1
    xs = [t.number for t in done]
    ys = [t.value for t in done]
    feasible = [not t.user_attrs.get("violations") for t in done]
    best, run = [], None
    for y, ok in zip(ys, feasible):
        if ok and (run is None or sign * y > sign * run):
            run = y
        best.append(run)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.scatter([x for x, ok in zip(xs, feasible) if ok], [y for y, ok in zip(ys, feasible) if ok], s=14,
               label="trials")
    if not all(feasible):
        ax.scatter([x for x, ok in zip(xs, feasible) if not ok], [y for y, ok in zip(ys, feasible) if not ok], s=14,
                   marker="x", color="0.5", label="infeasible")
    ax.step(xs, [b if b is not None else math.nan for b in best], where="post", color="C3", label="best so far")
    ax.set_xlabel("trial")
    ax.set_ylabel(study.objective_path)
    ax.set_title(f"{study.name}: optimization history ({study.direction})")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, out_dir, "history", out)
    plt.close(fig)
    n = len(study.parameters)
    fig, axes = plt.subplots(1, n, figsize=(4 * n, 3.6), squeeze=False)
    for ax, p in zip(axes[0], study.parameters):
        vals = [t.params.get(p["path"]) for t in done]
        if p["kind"] == "choice":
            labels = [str(c) for c in p["range"]]
            vals = [labels.index(str(v)) for v in vals]
            ax.set_xticks(range(len(labels)), labels)
        ax.scatter(vals, ys, c=xs, cmap="viridis", s=14)
        if p["kind"] == "log":
            ax.set_xscale("log")
        ax.set_xlabel(p["path"])
        ax.set_ylabel(study.objective_path)
    fig.suptitle(f"{study.name}: the objective against each parameter (colour: trial number)")
    fig.tight_layout()
    save_figure(fig, out_dir, "slices", out)
    plt.close(fig)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(prog="metachron optimize", description=__doc__.split("\n\n")[0])
    ap.add_argument("study", help="the study file (JSON)")
    ap.add_argument("--out", help="output folder (default: STUDY's folder / the study's name)")
    ap.add_argument("--server", help="daemons to run the trials on, A,B,... (default: local runs)")
    ap.add_argument("--pool", action="store_true", help="the --server daemons share one store (a pool)")
    ap.add_argument("--local", type=int, help="run N trials at once locally with the CLI (default: the study's parallel)")
    ap.add_argument("--resume", action="store_true", help="go on with the study in --out (or --storage)")
    ap.add_argument("--wall-s", type=float, help="start no trial after S seconds of this invocation (replaces "
                                                 "budget.wall_s): a study that must stop at a sitting's end, "
                                                 "between trials; --resume goes on")
    ap.add_argument("--storage", help="keep the study in this database (an SQLAlchemy URL such as the pool's "
                                      "postgresql://...) instead of OUT/study.db")
    ap.add_argument("--cli", default=os.environ.get("METACHRON_CLI", "metachron"), help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    try:
        with open(a.study) as f:
            doc = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        print(f"metachron optimize: {a.study}: {e}", file=sys.stderr)
        return 2
    try:
        study = Study(doc, os.path.dirname(os.path.abspath(a.study)), a.cli)
        if a.local is not None:
            if a.server:
                raise StudyError("--local", "give --local N or --server, not both")
            if not 1 <= a.local <= 256:
                raise StudyError("--local", f"{a.local}: 1..256 trials at once")
            study.parallel = a.local
        if a.wall_s is not None:
            if not a.wall_s > 0:
                raise StudyError("--wall-s", f"{a.wall_s:g}: seconds > 0")
            study.wall_s = a.wall_s
        check_summary_paths(study, a.cli)
        out_dir = a.out or os.path.join(os.path.dirname(os.path.abspath(a.study)), study.name)
        runner = (ServiceRunner([x for x in a.server.split(",") if x], pool=a.pool) if a.server
                  else LocalRunner(a.cli, out_dir))
        s = run_study(study, runner, out_dir, resume=a.resume, log=lambda m: print(m, flush=True),
                      storage_url=a.storage)
        if isinstance(runner, ServiceRunner):
            runner.close()
        for p in write_results(study, s, out_dir):
            print(p)
        best = best_trial(s)
        if best is None:
            print("metachron optimize: no feasible trial finished", file=sys.stderr)
            return 1
        print(f"best: trial {best.number}, {study.objective_path} = {best.value:.6g}, "
              + ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in best.params.items()))
        return 0
    except StudyError as e:
        print(f"metachron optimize: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("metachron optimize: interrupted; --resume goes on (the trials in flight are run again)",
              file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
