"""The README's Python API example, run as written, and the examples/ scripts."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import fixray

ROOT = Path(__file__).resolve().parents[1]


def readme_api_example() -> str:
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## Python API\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 1, "the Python API section has one example"
    return blocks[0]


def test_readme_python_api_example_runs_as_written(tmp_path):
    p = subprocess.run([sys.executable, "-c", readme_api_example()], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[0] == "(240, 320, 3) uint8"           # what its comment says
    assert lines[-1] == "radius: must be > 0, not -1 2"
    with Image.open(tmp_path / "demo.png") as im:
        assert im.format == "PNG" and im.size == (320, 240)


def test_profiles_side_by_side_draws_every_profile(tmp_path):
    out = tmp_path / "side.png"
    p = subprocess.run([sys.executable, str(ROOT / "examples" / "profiles_side_by_side.py"),
                        str(out), "--scene", "highlights"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    rows = dict(line.split(": ", 1) for line in p.stdout.splitlines()[:-1])
    assert list(rows) == ["fx64", "fx32-8", "fx32-10", "fx32-12", "fx32-14", "f32"]
    # its figures are the API's: fx64's PSNR is what render(check=True) measures
    fx64 = fixray.render("highlights", device="sim", check=True).accuracy["psnr_db"]
    assert rows["fx64"].startswith(f"PSNR {fx64:.2f} dB")
    with Image.open(out) as im:
        assert im.format == "PNG"
        img = np.asarray(im.convert("RGB"))
    assert img.shape[1] > 3 * img.shape[0]                 # six columns side by side
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 100  # images drawn, not a blank page
