"""`cmake --install` puts a package that imports from anywhere, with the prefix's interpreter path."""

import os
import subprocess
import sys


def test_the_installed_package_imports(tmp_path):
    build = os.environ["ERGBD_BUILD_DIR"]
    subprocess.run(["cmake", "--install", build, "--prefix", tmp_path, "--component", "python"], check=True,
                   capture_output=True)
    site = [p for p in tmp_path.rglob("ergbd") if (p / "__init__.py").exists()]
    assert len(site) == 1 and site[0].parent.name in ("dist-packages", "site-packages")
    assert site[0].parent.parent.name == f"python{sys.version_info.major}.{sys.version_info.minor}"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"} | {"PYTHONPATH": str(site[0].parent)}
    done = subprocess.run([sys.executable, "-c", "import ergbd; print(ergbd.__file__, len(ergbd.Sequence('M3L45')))"],
                          cwd=tmp_path, env=env, capture_output=True, text=True, check=True)
    assert done.stdout.startswith(str(site[0])) and done.stdout.split()[-1] == "49"
