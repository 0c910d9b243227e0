"""Shared fixtures of the binding tests: the repository, its committed meshes, and the
`grasp` command line the bindings are checked against."""

import json
import os
import pathlib
import shutil
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
THIRD_PARTY = REPO / "fixtures" / "third_party"

# Six real meshes of varied shape (fixtures/third_party/README.md has their attribution).
MESHES = [
    "ycb_006_mustard_bottle.obj",
    "koala_low_resolution.obj",
    "boat.obj",
    "cube.obj",
    "demosthenes-low-res.obj",
    "scorpion_low_resolution.obj",
]


def grasp_binary():
    """The `grasp` binary: $FLOATGRASP_GRASP_BIN, else the newer of the workspace's release
    and debug builds."""
    env = os.environ.get("FLOATGRASP_GRASP_BIN")
    if env:
        return env if os.path.exists(env) else None
    built = [REPO / "target" / p / "grasp" for p in ("release", "debug")]
    built = [b for b in built if b.exists()]
    return str(max(built, key=lambda b: b.stat().st_mtime)) if built else None


@pytest.fixture(scope="session")
def grasp_cli():
    """Runs `grasp ARGS...` and returns (exit code, stdout, stderr)."""
    exe = grasp_binary()
    if exe is None:
        pytest.skip("the grasp CLI is not built: cargo build -p grasp-cli (CI builds it)")

    def run(*args):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        return p.returncode, p.stdout, p.stderr

    return run


@pytest.fixture()
def mesh_dir(tmp_path):
    """A folder with the six meshes."""
    d = tmp_path / "meshes"
    d.mkdir()
    for m in MESHES:
        shutil.copy(THIRD_PARTY / m, d / m)
    return d


def load_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)
