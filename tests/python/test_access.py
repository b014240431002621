# Reading and writing: elements, vectors, blackboards, parameters, summary.
import numpy as np
import pytest

import mcakit


@pytest.fixture
def axis(config):
    return mcakit.load(config("axis_part.yaml"))


def test_element_is_a_float(axis):
    axis.run_for(0.5)
    v = axis["axis.servo.plant.so.position"]
    assert isinstance(v, float)
    assert v == axis.vector("axis.servo.plant.so")["position"]
    with pytest.raises(mcakit.ConfigError, match="velocity"):  # unknown element: the known ones are listed
        axis["axis.servo.plant.so.nothing"]


def test_vector_has_values_names_units(axis):
    axis.run_for(0.5)
    v = axis.vector("axis.servo.plant.so")
    assert v.values.dtype == np.float64 and v.values.shape == (2,)
    assert v.names == ["position", "velocity"]
    assert v.units == ["m", "m/s"]
    sel = axis.vector("axis.trajectory.co[velocity]")
    assert sel.names == ["velocity"] and sel.values.shape == (1,)


def test_set_value_reaches_the_module(axis):
    axis.run_for(0.1)
    axis.set_value("axis.servo.plant.ci.force", 0.0)  # overwritten by the pid next cycle, but accepted
    with pytest.raises(mcakit.ParameterError, match="exactly one element"):
        axis.set_value("axis.servo.plant.ci", 1.0)


def test_static_parameter_refused_after_start(axis):
    axis.set_parameter("axis.servo.plant.substeps", 20)  # before start: any parameter
    axis.run_for(0.01)
    with pytest.raises(mcakit.ParameterError) as e:
        axis.set_parameter("axis.servo.plant.substeps", 30)
    assert "substeps" in str(e.value) and "static" in str(e.value)
    axis.set_parameter("axis.servo.plant.mass", 2.0)  # runtime: accepted while running


def test_runtime_parameter_at_the_next_cycle(axis):
    axis.run_for(0.5)
    axis.set_parameter("axis.servo.pid.kp", 0.0)
    axis.set_parameter("axis.servo.pid.ki", 0.0)
    axis.set_parameter("axis.servo.pid.kd", 0.0)
    axis.run_cycles(2)
    assert axis["axis.servo.pid.co.output"] == 0.0


def test_parameter_bounds_and_unknown_names(axis):
    with pytest.raises(mcakit.ParameterError) as e:
        axis.set_parameter("axis.servo.plant.mass", -1.0)
    assert "mass" in str(e.value) and "1e-06" in str(e.value)  # its range [1e-6, 1e6]
    with pytest.raises(mcakit.ParameterError, match="substeps"):
        axis.set_parameter("axis.servo.plant.substeps", 2.5)  # an int
    with pytest.raises(mcakit.ParameterError, match="damping"):  # the known ones are listed
        axis.set_parameter("axis.servo.plant.nothing", 1.0)
    with pytest.raises(TypeError):
        axis.set_parameter("axis.servo.plant.mass", [1.0])


def test_summary_names_loops_and_modules(axis):
    axis.run_for(0.2)
    s = axis.summary()
    assert "servo" in s and "axis.servo.pid" in s


def test_grasp_blackboards(config, grasp_sets):
    part = mcakit.load(config("grasp_part.yaml"), set=grasp_sets)
    assert part.blackboard("left_image") is None  # nothing written before the first cycle
    part.run_for(0.5)
    img = part.blackboard("left_image")
    assert img.dtype == np.uint8 and img.shape == (480, 640)
    assert img.std() > 5  # the rendered scene, not an empty image
    pads = part.blackboard("pads")
    assert pads.dtype == np.uint8 and pads.ndim == 2 and pads.shape[1] > pads.shape[0] > 0
    plan = part.blackboard("plan")
    assert isinstance(plan, dict) and plan
    with pytest.raises(KeyError, match="left_image"):
        part.blackboard("nothing")
