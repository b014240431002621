# Shared fixtures of the mcakit Python tests: the source tree, a part's output folders in a
# temporary directory (the configs write overlays and heat maps).
import os
import pathlib

import pytest

SOURCE = pathlib.Path(os.environ.get("MCAKIT_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture
def source():
    return SOURCE


@pytest.fixture
def config(source):
    return lambda name: str(source / "config" / name)


@pytest.fixture
def grasp_sets(tmp_path):
    """--set values that send the grasp part's image outputs into the test's folder."""
    return {"vision.overlay.output_dir": str(tmp_path / "ov"), "hand.heatmap.output_dir": str(tmp_path / "hm")}
