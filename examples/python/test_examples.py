# The Python examples, run as a user would: the plot sweep writes its PNGs and every run holds;
# and a headless test of one's own written against mcakit.
import pathlib
import sys

import pytest

import mcakit

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import plot_grasp  # noqa: E402

PNG = b"\x89PNG\r\n\x1a\n"


def test_plot_grasp_writes_pngs(tmp_path):
    runs = plot_grasp.main(["--out", str(tmp_path), "--errors", "3,6"])
    for name in ("grasp_error.png", "tactile_features.png", "heatmaps.png"):
        data = (tmp_path / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 5000, name
    assert [r["state"] for r in runs] == [plot_grasp.HOLD] * 2
    assert all(r["final_error"] < 1.0 for r in runs)


def test_axis_reaches_each_waypoint():
    """A test of one's own: the axis part follows its waypoints on the simulated clock."""
    part = mcakit.load(str(plot_grasp.SOURCE / "config" / "axis_part.yaml"))
    trace = part.record("axis.servo.plant.so.position")
    part.run_for(2.9)  # waypoints 0.0 m, then 0.5 m from 1.5 s on (dwell 1.5 s each)
    assert abs(trace["position"][trace.time < 1.5]).max() < 1e-6
    assert part["axis.servo.plant.so.position"] == pytest.approx(0.5, abs=0.01)
    assert trace["position"].max() < 0.55  # no large overshoot
