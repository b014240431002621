# Stepping on the simulated clock: run_for, run_cycles, run_until; determinism.
import numpy as np
import pytest

import mcakit


def axis(config):
    return mcakit.load(config("axis_part.yaml"))


def test_run_cycles_counts_cycles_of_the_fastest_loop(config):
    part = axis(config)
    part.run_cycles(250)
    assert part.cycles("servo") == 250
    assert part.time == pytest.approx(0.249)  # the 250th cycle of 1 ms starts at 249 ms
    part.run_cycles(3, loop="plan")
    assert part.cycles("plan") == 3 + 5  # 250 ms of the 50 ms loop had run 5, then 3 more


def test_run_for_runs_all_loops(config):
    part = axis(config)
    part.run_for(1.0)
    assert part.cycles("servo") == 1000
    assert part.cycles("plan") == 20
    assert part.time == pytest.approx(1.0)


def test_two_runs_give_identical_traces(config):
    traces = []
    for _ in range(2):
        part = axis(config)
        t = part.record("axis.servo.plant.so", "axis.trajectory.co[position, velocity]")
        part.run_for(2.0)
        traces.append(t.as_dict())
    assert traces[0].keys() == traces[1].keys()
    for k in traces[0]:
        assert len(traces[0][k]) == 2000
        np.testing.assert_array_equal(traces[0][k], traces[1][k])
    assert np.ptp(traces[0]["axis.servo.plant.so.position"]) > 0.1  # it moved


def test_run_until_stops_when_the_predicate_holds(config):
    part = axis(config)
    reached = part.run_until(lambda p: p["axis.servo.plant.so.position"] > 0.25, timeout=5.0)
    assert reached
    assert part["axis.servo.plant.so.position"] > 0.25
    assert 0.0 < part.time < 5.0
    assert not part.run_until(lambda p: False, timeout=0.05)


def test_unknown_loop_is_named(config):
    with pytest.raises(mcakit.ConfigError) as e:
        axis(config).run_cycles(1, loop="nope")
    assert "nope" in str(e.value) and "servo" in str(e.value)


def test_real_clock_refuses_run_cycles(config):
    part = mcakit.load(config("axis_part.yaml"), sim_clock=False)
    with pytest.raises(RuntimeError, match="simulated clock"):
        part.run_cycles(1)


def test_real_clock_runs_for_wall_time(config):
    with mcakit.load(config("axis_part.yaml"), sim_clock=False) as part:
        part.run_for(0.2)
        assert part.running
        assert part.cycles("servo") > 0
    assert not part.running


def test_other_python_threads_run_while_cpp_runs_cycles(config):
    import threading
    import time
    part = axis(config)
    seen = []  # when the other thread ran
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            seen.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=spin)
    t.start()
    try:
        while not seen:
            time.sleep(0.001)
        t0 = time.perf_counter()
        part.run_for(3000.0)  # 3 million cycles in C++: the GIL is released meanwhile
        t1 = time.perf_counter()
    finally:
        stop.set()
        t.join()
    assert part.cycles("servo") == 3_000_000
    # the other thread ran in the middle half of the call, not only around it
    middle = [x for x in seen if t0 + 0.25 * (t1 - t0) < x < t0 + 0.75 * (t1 - t0)]
    assert middle, (t1 - t0, len(seen))
