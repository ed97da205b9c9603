"""`cmake --install` puts the package where PYTHONPATH=<prefix>/lib/python3.X/site-packages
finds it, and the installed module finds the installed plugins."""

import os
import pathlib
import subprocess
import sys

from conftest import BUILD, PAPER


def test_installed_package_imports_and_runs(tmp_path):
    prefix = tmp_path / "prefix"
    cmake = os.environ.get("GAINSCHED_CMAKE", "cmake")
    done = subprocess.run([cmake, "--install", str(BUILD), "--prefix", str(prefix)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    version = f"python{sys.version_info.major}.{sys.version_info.minor}"
    site = prefix / "lib" / version / "site-packages"
    assert (site / "gainsched" / "__init__.py").exists()
    script = (
        "import gainsched; "
        f"e = gainsched.Experiment({str(PAPER / 'static_pid.yaml')!r}); "
        "print(gainsched.__file__); print(round(e.simulate(noise=False)['total_cost'], 6))"
    )
    environment = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LD_LIBRARY_PATH")}
    environment["PYTHONPATH"] = str(site)
    ran = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env=environment, cwd=tmp_path)
    assert ran.returncode == 0, ran.stderr
    module_file, total = ran.stdout.split()
    assert pathlib.Path(module_file).is_relative_to(site)
    assert total == "1.863992"
