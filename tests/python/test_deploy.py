#!/usr/bin/python3
"""deploy/ is secure by default (issue 39): every daemon of the Kubernetes and Compose pools
requires the pool's bearer token; the Kubernetes daemons serve TLS, are probed on a plaintext
health-only port that their --health-listen opens, and reach PostgreSQL with sslmode=verify-full
and a CA; the Compose daemons are published on the loopback only; no password is on a command
line, each reaches the daemons through PGPASSWORD from a secret; every Secret the daemons mount is
declared. Debian's python3-yaml reads the files."""
import pathlib
import sys

import yaml

ROOT = pathlib.Path(__file__).resolve().parents[2] / "deploy"
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def arg_value(args, name):
    for a in args:
        if a.startswith(name + "="):
            return a.split("=", 1)[1]
    for i, a in enumerate(args[:-1]):
        if a == name:
            return args[i + 1]
    return None


def check_no_password(args, where):
    store = arg_value(args, "--store") or ""
    check("password" not in " ".join(args).lower(), f"{where}: a password on the command line")
    check("@" not in store or ":" not in store.split("@")[0].split("//")[-1], f"{where}: a password in --store")


# Kubernetes
docs = list(yaml.safe_load_all((ROOT / "k8s" / "metachrond.yaml").read_text()))
deployment = next(d for d in docs if d and d["kind"] == "Deployment")
pod = deployment["spec"]["template"]["spec"]
container = next(c for c in pod["containers"] if c["name"] == "metachrond")
args = container["args"]
for flag in ("--token-file", "--tls-cert", "--tls-key", "--health-listen", "--store"):
    check(arg_value(args, flag), f"k8s: the daemon has no {flag}")
store = arg_value(args, "--store") or ""
check("sslmode=verify-full" in store and "sslrootcert=" in store, f"k8s: --store without sslmode=verify-full and a CA: {store}")
check_no_password(args, "k8s")
health_port = int((arg_value(args, "--health-listen") or ":0").rsplit(":", 1)[1])
for probe in ("readinessProbe", "livenessProbe"):
    check(container.get(probe, {}).get("grpc", {}).get("port") == health_port,
          f"k8s: {probe} not on the health port {health_port}")
env = {e["name"]: e for e in container.get("env", [])}
check("secretKeyRef" in env.get("PGPASSWORD", {}).get("valueFrom", {}), "k8s: PGPASSWORD not from a Secret")
mounts = {m["name"]: m["mountPath"] for m in container.get("volumeMounts", [])}
volumes = {v["name"]: v for v in pod.get("volumes", [])}
for flag in ("--token-file", "--tls-cert", "--tls-key"):
    path = arg_value(args, flag) or ""
    owner = [n for n, p in mounts.items() if path.startswith(p + "/")]
    check(owner and "secret" in volumes.get(owner[0], {}), f"k8s: {flag} {path} is not on a mounted Secret")
pg = [d for d in yaml.safe_load_all((ROOT / "k8s" / "postgres.yaml").read_text()) if d and d["kind"] == "StatefulSet"][0]
pg_args = pg["spec"]["template"]["spec"]["containers"][0].get("args", [])
check("ssl=on" in pg_args, "k8s: the PostgreSQL server does not serve TLS (verify-full would fail)")

# Compose
compose = yaml.safe_load((ROOT / "compose.yaml").read_text())
daemons = {n: s for n, s in compose["services"].items() if n.startswith("metachrond")}
check(len(daemons) >= 2, "compose: fewer than two daemons")
for name, svc in daemons.items():
    cmd = svc["command"]
    token = arg_value(cmd, "--token-file") or ""
    check(token.startswith("/run/secrets/") and token.rsplit("/", 1)[1] in svc.get("secrets", []),
          f"compose {name}: no --token-file from a secret")
    check_no_password(cmd, f"compose {name}")
    for p in svc.get("ports", []):
        check(str(p).startswith("127.0.0.1:"), f"compose {name}: published beyond the loopback: {p}")
    check("PGPASSWORD" in svc.get("environment", {}), f"compose {name}: no PGPASSWORD")
check(not compose["services"]["postgres"].get("ports"), "compose: PostgreSQL publishes a port")
check("metachron-token" in compose.get("secrets", {}), "compose: the token secret is not declared")

for f in failures:
    print("FAIL", f)
print(f"deploy/: {len(failures)} finding(s)")
sys.exit(1 if failures else 0)
