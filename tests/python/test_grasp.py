# The grasp part reaches 'hold' under a sweep of injected positioning errors.
import numpy as np
import pytest

import mcakit

HOLD = 5.0  # grasp.Controller so.state


@pytest.mark.parametrize("error_mm", [2.0, 4.0, 6.0])
def test_grasp_reaches_hold(config, grasp_sets, error_mm):
    part = mcakit.load(config("grasp_part.yaml"), set={**grasp_sets, "hand.gripper.error_u_mm": error_mm})
    trace = part.record("hand.controller.so[state, grasp_error]", "hand.gripper.so[true_error]")
    part.run_for(2.0)
    assert part["hand.controller.so.state"] == HOLD
    assert part["hand.controller.so.grasp_error"] < 1.0
    measured = trace["grasp_error"][trace["grasp_error"] > 0]
    assert measured[0] == pytest.approx(error_mm, abs=1.5)  # the first measurement sees the injected error
    hold = np.flatnonzero(trace["state"] == HOLD)
    assert hold.size and trace.time[hold[0]] < 2.0


def test_the_session_of_the_docs(config, grasp_sets):
    """docs/python.md's session, line by line."""
    part = mcakit.load(config("grasp_part.yaml"), sim_clock=True, set={**grasp_sets, "hand.gripper.error_u_mm": 4.0})
    trace = part.record("hand.controller.so", "hand.gripper.so[opening]")
    part.run_for(1.5)
    assert isinstance(part["hand.controller.so.grasp_error"], float)
    so = part.vector("hand.features0.so")
    assert so.names[:2] == ["contact", "force"] and so.units[1] == "N"
    img = part.blackboard("left_image")
    assert img.shape == (480, 640) and img.dtype == np.uint8
    part.set_parameter("vision.matcher.max_deviation_px", 3.0)
    part.run_cycles(200, loop="hand")
    assert part.cycles("hand") == 300 + 200
    assert len(trace) == 500 and trace.time[-1] == pytest.approx(part.time)
    assert trace["opening"].dtype == np.float64 and "hand.controller.so.grasp_error" in trace.paths
    assert "=== part 'grasp' summary (simulated clock) ===" in part.summary()
