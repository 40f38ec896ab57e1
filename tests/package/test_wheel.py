"""The package installs on its own: a wheel built from the repository, installed into a fresh
virtual environment without the repository on the path, imports every module, and declares the
runtime dependencies those modules need (numpy, scipy, numba, OpenCV, matplotlib)."""
from __future__ import annotations

import email
import os
import pathlib
import shutil
import subprocess
import sys
import sysconfig
import venv
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
RUNTIME = {"numpy", "scipy", "numba", "opencv-python-headless", "matplotlib"}

IMPORT_ALL = """
import importlib, pathlib, pkgutil, sys
import worldmodel
where = pathlib.Path(worldmodel.__file__).resolve()
assert str(where).startswith(sys.prefix), where
names = [m.name for m in pkgutil.walk_packages(worldmodel.__path__, "worldmodel.")]
for name in names:
    importlib.import_module(name)
print(len(names), where)
"""


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> pathlib.Path:
    out = tmp_path_factory.mktemp("wheel")
    # built from a copy of what the wheel is made of, so that setuptools' build/ directory
    # is not written into the repository; no build isolation: this environment's
    # setuptools (no network)
    source = tmp_path_factory.mktemp("source")
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, source / name)
    shutil.copytree(ROOT / "src", source / "src",
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps",
                    "--no-build-isolation", "--wheel-dir", str(out), str(source)],
                   check=True, cwd=out)
    (found,) = out.glob("worldmodel-*.whl")
    return found


def test_wheel_declares_the_runtime_dependencies(wheel):
    with zipfile.ZipFile(wheel) as z:
        meta = next(n for n in z.namelist() if n.endswith(".dist-info/METADATA"))
        msg = email.message_from_bytes(z.read(meta))
        files = z.namelist()
    required = {r.split(";")[0].split(">")[0].split("=")[0].split("<")[0].strip().lower()
                for r in msg.get_all("Requires-Dist", []) if "extra ==" not in r}
    assert RUNTIME <= required, RUNTIME - required
    # the whole tree, sources only (no tests, no book)
    assert "worldmodel/localization/constraint_kernels.py" in files
    assert "worldmodel/py.typed" in files
    assert not any(n.startswith(("tests/", "book/")) for n in files)


def test_wheel_installs_into_a_fresh_environment_and_imports_every_module(wheel, tmp_path):
    env = tmp_path / "env"
    venv.EnvBuilder(with_pip=False).create(env)
    python = env / "bin" / "python"
    # the fresh environment sees this one's third-party packages (numpy, numba, cv2, ...)
    # through a plain path entry -- not this one's .pth files, so not the editable install
    site = pathlib.Path(subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True, capture_output=True, text=True).stdout.strip())
    theirs = sysconfig.get_paths()["purelib"]
    (site / "_third_party.pth").write_text(theirs + "\n")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install",
                    "--quiet", "--no-deps", "--no-index", str(wheel)], check=True)
    clean = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    got = subprocess.run([str(python), "-I", "-c", IMPORT_ALL], cwd=tmp_path, env=clean,
                         capture_output=True, text=True)
    assert got.returncode == 0, got.stderr[-3000:]
    n, where = got.stdout.split()
    assert int(n) >= 40 and str(env) in where
