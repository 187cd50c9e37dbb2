"""`pip install ./clients/python` into a fresh virtual environment (Debian's python3-venv, its
system packages visible, no network), then examples/first_notebook.ipynb runs top to bottom on
that environment's kernel against a local daemon (nbconvert's ExecutePreprocessor), every cell
without an error, its figures drawn, the client imported from the installed package."""
import json
import os
import shutil
import subprocess
import tempfile
import time
import unittest

import nbformat
from nbconvert.preprocessors import ExecutePreprocessor

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
NOTEBOOK = os.path.join(REPO, "examples", "first_notebook.ipynb")


def pip_install(root):
    """A venv under root with the client installed from a copy of clients/python (the install
    writes build files beside its sources); returns its interpreter."""
    src = os.path.join(root, "clients-python")
    shutil.copytree(os.path.join(REPO, "clients", "python"), src,
                    ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    venv = os.path.join(root, "venv")
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", venv], check=True)
    python = os.path.join(venv, "bin", "python")
    env = dict(os.environ, METACHRON_PROTO_DIR=os.path.join(REPO, "proto"))
    env.pop("PYTHONPATH", None)
    done = subprocess.run([python, "-m", "pip", "install", "--no-build-isolation", "--no-index", "--quiet", src],
                          env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise AssertionError("pip install ./clients/python failed:\n" + done.stdout + done.stderr)
    return python, venv


class NotebookTest(unittest.TestCase):
    def test_the_notebook_runs_top_to_bottom(self):
        root = tempfile.mkdtemp(prefix="metachron-nb-")
        python, venv = pip_install(root)
        os.environ.pop("PYTHONPATH", None)  # the kernel must find the installed package, not a build's
        port_file = os.path.join(root, "port")
        daemon = subprocess.Popen([os.environ["METACHROND"], "--listen", "127.0.0.1:0", "--port-file", port_file,
                                   "--data-dir", os.path.join(root, "data")], stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)
        try:
            for _ in range(200):
                if os.path.exists(port_file) and open(port_file).read().strip():
                    break
                time.sleep(0.05)
            os.environ["METACHRON_SERVER"] = "127.0.0.1:" + open(port_file).read().strip()
            os.environ["MPLBACKEND"] = "Agg"
            # The kernel is the venv's interpreter, whatever python3 comes first on PATH: a
            # kernelspec of our own, found through JUPYTER_PATH.
            spec_dir = os.path.join(root, "jupyter", "kernels", "metachron-python3")
            os.makedirs(spec_dir)
            with open(os.path.join(spec_dir, "kernel.json"), "w") as f:
                json.dump({"argv": [python, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
                           "display_name": "metachron", "language": "python"}, f)
            os.environ["JUPYTER_PATH"] = os.path.join(root, "jupyter")
            nb = nbformat.read(NOTEBOOK, as_version=4)
            ExecutePreprocessor(timeout=600, kernel_name="metachron-python3").preprocess(nb, {"metadata": {"path": root}})
            outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
            text = "".join(o.get("text", "") for o in outputs if o.get("output_type") == "stream")
            self.assertIn("valid", text)
            self.assertIn("| client: " + os.path.join(venv, "lib"), text)
            self.assertIn("mm per cycle (mean +- SE, 3 seeds)", text)
            self.assertFalse([o for o in outputs if o.get("output_type") == "error"])
        finally:
            daemon.terminate()
            daemon.wait(timeout=30)
            shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    unittest.main(verbosity=2)
