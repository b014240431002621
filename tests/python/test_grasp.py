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
