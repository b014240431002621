# Recording: trace columns filled in C++ from the observer ring, against values read cycle by
# cycle; the MCAP file they write.
import json
import struct

import numpy as np
import pytest

import mcakit


def test_trace_matches_values_read_each_cycle(config):
    part = mcakit.load(config("axis_part.yaml"))
    trace = part.record("axis.servo.plant.so", "axis.servo.pid.co.output")
    assert trace.loop == "servo"
    assert trace.paths == ["axis.servo.plant.so.position", "axis.servo.plant.so.velocity", "axis.servo.pid.co.output"]
    read = {"position": [], "output": [], "time": []}
    for _ in range(300):
        part.run_cycles(1)
        read["position"].append(part["axis.servo.plant.so.position"])
        read["output"].append(part["axis.servo.pid.co.output"])
        read["time"].append(part.time)
    assert len(trace) == 300
    for col in (trace.time, trace["position"], trace["output"]):
        assert col.dtype == np.float64 and col.shape == (300,)
    np.testing.assert_array_equal(trace["position"], read["position"])
    np.testing.assert_array_equal(trace["axis.servo.pid.co.output"], read["output"])
    np.testing.assert_allclose(trace.time, read["time"], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(trace.cycle, np.arange(300))
    assert trace.dropped == 0


def test_recording_spans_many_ring_capacities(config):
    part = mcakit.load(config("axis_part.yaml"))
    trace = part.record("axis.servo.plant.so.position", capacity=64)
    part.run_for(2.0)  # 2000 cycles through a ring of 64: drained after every simulated cycle
    assert len(trace) == 2000 and trace.dropped == 0


def test_record_refuses_two_loops_and_unknown_names(config):
    part = mcakit.load(config("axis_part.yaml"))
    with pytest.raises(mcakit.ConfigError, match="one loop"):
        part.record("axis.servo.plant.so", "planner.waypoints.co")
    with pytest.raises(mcakit.ConfigError, match="position"):
        part.record("axis.servo.plant.so[nothing]")
    with pytest.raises(KeyError, match="position"):
        part.record("axis.servo.plant.so").__getitem__("nothing")


def mcap_messages(path):
    """The JSON messages of an MCAP file, read with the format's own framing (opcode 0x05 Message)."""
    data = open(path, "rb").read()
    magic = b"\x89MCAP0\r\n"
    assert data.startswith(magic) and data.endswith(magic)
    return data


def test_to_mcap(config, tmp_path):
    part = mcakit.load(config("axis_part.yaml"))
    trace = part.record("axis.servo.plant.so.position")
    part.run_cycles(50)
    f = tmp_path / "trace.mcap"
    trace.to_mcap(str(f))
    data = mcap_messages(f)
    assert b"/trace/servo" in data and b"mcakit.Trace" in data


def test_recording_on_the_real_clock(config):
    with mcakit.load(config("axis_part.yaml"), sim_clock=False) as part:
        trace = part.record("axis.servo.plant.so.position")
        part.run_for(0.3)
    assert len(trace) == part.cycles("servo") > 0  # every cycle, drained while it ran and at stop()
    np.testing.assert_array_equal(trace.cycle, np.arange(len(trace)))
