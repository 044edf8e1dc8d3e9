"""``pip install .`` (not editable) gives a package that stands alone: the case templates
and the Annex E table are package data, nothing is looked up in the checkout, and the
wheel carries no build output of the checkout (build/lib holds the plug-in)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from scenes import EXAMPLE

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    target = tmp_path_factory.mktemp("site")
    done = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps",
                           "--target", str(target), str(ROOT)],
                          capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    return target


def test_the_installed_package_makes_a_case(installed: Path, tmp_path: Path) -> None:
    assert not list(installed.glob("*.so")), "the wheel carries the checkout's build/lib"
    scene = tmp_path / "scene.toml"
    scene.write_text(f'[material]\nfile = "{EXAMPLE}"\n[silo]\ndiameter = 1.0\nheight = 7.0\n'
                     'hopper_half_angle_deg = 20.0\noutlet_diameter = 0.3\n'
                     '[wall]\nen1991_material = "cement"\n')
    env = {**os.environ, "PYTHONPATH": str(installed)}
    code = ("import foam_bulk, sys; assert foam_bulk.__file__.startswith(sys.argv[1]); "
            "from foam_bulk.cli import main; "
            "sys.exit(main(['make-case', sys.argv[2], '-o', sys.argv[3], '-q']))")
    done = subprocess.run([sys.executable, "-c", code, str(installed), str(scene),
                           str(tmp_path / "case")], cwd=tmp_path, env=env,
                          capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    for rel in ("system/controlDict", "0/U", "constant/transportProperties", "Allrun"):
        assert (tmp_path / "case" / rel).is_file(), rel
