# Python modules: a mock plant written in Python, driven by the C++ pid of the axis part.
import math

import pytest

import mcakit


class PyAxis(mcakit.Module):
    """A 1-D mass with damping, like sim.Axis1D, in Python: force in, position and velocity out."""
    type_name = "test.PyAxis"
    ci = [("force", "N")]
    so = [("position", "m"), ("velocity", "m/s")]
    params = {"mass": mcakit.Param(1.0, unit="kg", min=0.01), "damping": 2.0,
              "stuck": mcakit.Param(False, runtime=True)}

    def configure(self):
        self.x = 0.0
        self.v = 0.0
        self.calls = 0

    def control(self):
        self.calls += 1
        if self.param("stuck"):
            self.v = 0.0
        else:
            a = (self.ci["force"] - self.param("damping") * self.v) / self.param("mass")
            self.v += a * self.dt
            self.x += self.v * self.dt

    def sense(self):
        self.so["position"] = self.x
        self.so[1] = self.v


class Faulty(mcakit.Module):
    type_name = "test.Faulty"
    so = ["x"]

    def sense(self):
        if self.cycle == 3:
            raise ValueError("sensor fault on purpose")
        self.so["x"] = self.cycle


AXIS = """
part: pyaxis
loops:
  servo: {period: 1ms}
groups:
  axis:
    loop: servo
    modules:
      pid:   {type: control.Pid, params: {kp: 900, ki: 200, kd: 60, output_limit: 60}}
      plant: {type: test.PyAxis, params: {mass: 1.5}}
    edges:
      - plant.so -> pid.si
      - pid.co.output -> plant.ci.force
"""


def test_python_plant_follows_the_pid():
    part = mcakit.load(AXIS)
    part.set_value("axis.pid.ci.setpoint", 0.4)
    trace = part.record("axis.plant.so.position")
    part.run_for(3.0)
    assert abs(part["axis.plant.so.position"] - 0.4) < 0.01
    assert trace["position"].max() > 0.3 and len(trace) == 3000
    assert part.vector("axis.plant.so").units == ["m", "m/s"]


def test_python_module_parameters():
    part = mcakit.load(AXIS)
    part.set_value("axis.pid.ci.setpoint", 0.4)
    with pytest.raises(mcakit.ParameterError, match="mass"):
        part.set_parameter("axis.plant.mass", 0.0)  # below its min
    part.run_for(0.5)
    part.set_parameter("axis.plant.stuck", True)  # runtime: at the next cycle edge
    part.run_cycles(2)
    x = part["axis.plant.so.position"]
    part.run_for(0.2)
    assert part["axis.plant.so.position"] == x
    assert part["axis.plant.so.velocity"] == 0.0
    with pytest.raises(mcakit.ParameterError, match="static"):
        part.set_parameter("axis.plant.mass", 2.0)


def test_same_runs_are_identical_with_a_python_module():
    runs = []
    for _ in range(2):
        part = mcakit.load(AXIS)
        part.set_value("axis.pid.ci.setpoint", 0.4)
        t = part.record("axis.plant.so.position")
        part.run_for(0.5)
        runs.append(t["position"].tolist())
    assert runs[0] == runs[1]


def test_real_clock_is_refused_for_python_modules():
    part = mcakit.load(AXIS, sim_clock=False)
    with pytest.raises(RuntimeError, match="simulated clock"):
        part.start()
    assert not part.running


def test_a_python_exception_is_a_module_fault():
    part = mcakit.load("""
loops: {fast: {period: 10ms}}
groups:
  g:
    loop: fast
    modules: {f: {type: test.Faulty}}
""")
    part.run_cycles(6)
    assert part["g.f.so.x"] == 5.0  # the part kept running
    s = part.summary()
    row = next(line for line in s.splitlines() if line.startswith("g.f "))
    assert row.split()[-1] == "1", s  # the faults column
    assert "Python sense(): ValueError: sensor fault on purpose" in s, s


class MovingTarget(mcakit.Module):
    """A target that moves (a sine), with a scripted fault: in place of the axis part's waypoints."""
    type_name = "test.MovingTarget"
    co = [("target", "m")]
    params = {"amplitude": mcakit.Param(0.3, unit="m", runtime=True), "period": 2.0, "fault_at": -1.0}

    def control(self):
        if 0 <= self.param("fault_at") <= self.now < self.param("fault_at") + 0.2:
            raise RuntimeError("target sensor lost")
        self.co["target"] = self.param("amplitude") * math.sin(2 * math.pi * self.now / self.param("period"))


def axis_with_moving_target(config, **params):
    text = open(config("axis_part.yaml")).read()
    waypoints = 'waypoints: {type: control.Waypoints, params: {targets: "0.0, 0.5, -0.3, 0.2", dwell: 1.5}}'
    assert waypoints in text
    text = text.replace(waypoints, "waypoints: {type: test.MovingTarget}")
    return mcakit.load(text, set={f"planner.waypoints.{k}": v for k, v in params.items()})


def test_python_sensor_drives_the_axis_part(config):
    part = axis_with_moving_target(config)
    servo = part.record("axis.servo.plant.so.position", "axis.trajectory.ci.target")
    part.run_for(4.0)
    target = servo["target"]
    assert target.max() == pytest.approx(0.3, abs=0.01) and target.min() == pytest.approx(-0.3, abs=0.01)
    late = servo.time > 1.0  # the axis follows the moving target through the mailbox, a little behind
    pos = servo["position"][late]
    assert pos.max() == pytest.approx(0.3, abs=0.05) and pos.min() == pytest.approx(-0.3, abs=0.05)
    assert abs(pos - target[late]).max() < 0.2  # behind by less than about 0.2 s of the 2 s period


def test_scripted_sensor_fault(config):
    part = axis_with_moving_target(config, fault_at=1.0)
    plan = part.record("planner.waypoints.co.target")
    part.run_for(2.0)
    during = (plan.time >= 1.0) & (plan.time < 1.2)
    assert during.sum() == 4  # 50 ms cycles in the fault window: the module faulted in each
    assert len(set(plan["target"][during])) == 1  # the last good value stays
    row = next(line for line in part.summary().splitlines() if line.startswith("planner.waypoints "))
    assert row.split()[-1] == "4"
    assert plan["target"][-1] != plan["target"][during][0]  # it recovered
