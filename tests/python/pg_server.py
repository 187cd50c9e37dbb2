"""A throwaway PostgreSQL server for the Python tests (Debian's postgresql-15: initdb, pg_ctl; as
root the cluster belongs to the postgres user)."""
import glob
import os
import shutil
import socket
import subprocess


def pg_bin():
    for b in sorted(glob.glob("/usr/lib/postgresql/*/bin"), reverse=True):
        if os.path.exists(os.path.join(b, "initdb")) and os.path.exists(os.path.join(b, "pg_ctl")):
            return b
    return None


class Postgres:
    """initdb + pg_ctl on a temporary directory and a free loopback port, trust authentication."""

    def __init__(self, root, bin_dir):
        self.dir = os.path.join(root, "pg")
        os.mkdir(self.dir)
        self.bin = bin_dir
        self.prefix = []
        if os.geteuid() == 0:  # PostgreSQL refuses to run as root
            shutil.chown(self.dir, "postgres")
            os.chmod(root, 0o755)
            self.prefix = ["runuser", "-u", "postgres", "--"]
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            self.port = s.getsockname()[1]
        data = os.path.join(self.dir, "data")
        self._run("initdb", "-D", data, "-A", "trust", "-U", "postgres", "--no-sync", "-E", "UTF8")
        self._run("pg_ctl", "-D", data, "-w", "-t", "60", "-l", os.path.join(self.dir, "server.log"), "-o",
                  f"-p {self.port} -k {self.dir} -c listen_addresses=127.0.0.1 -c fsync=off", "start")
        self.url = f"postgresql://postgres@127.0.0.1:{self.port}/postgres"

    def _run(self, tool, *args):
        subprocess.run([*self.prefix, os.path.join(self.bin, tool), *args], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def stop(self):
        self._run("pg_ctl", "-D", os.path.join(self.dir, "data"), "-w", "-m", "immediate", "stop")
