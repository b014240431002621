# Loading: files and YAML text, overrides, and config errors with their locations.
import os

import pytest

import mcakit

AXIS_YAML = """
part: tiny
loops:
  fast: {period: 1ms}
groups:
  axis:
    loop: fast
    modules:
      pid:   {type: control.Pid, params: {kp: 900, ki: 200, kd: 60, output_limit: 60}}
      plant: {type: sim.Axis1D, params: {mass: 1.0, damping: 2.0}}
    edges:
      - plant.so -> pid.si
      - pid.co.output -> plant.ci.force
"""


def test_load_file(config):
    part = mcakit.load(config("axis_part.yaml"))
    assert part.name == "axis"
    assert sorted(part.loops) == ["plan", "servo"]
    assert part.sim_clock and not part.running


def test_load_yaml_text_with_set():
    part = mcakit.load(AXIS_YAML, set={"axis.plant.mass": 2.5})
    assert part.name == "tiny"
    part.set_value("axis.pid.ci.setpoint", 0.3)
    part.run_for(3.0)
    assert abs(part["axis.plant.so.position"] - 0.3) < 0.01


def test_unknown_key_in_text_names_line_and_column():
    bad = AXIS_YAML.replace("      pid:   {type: control.Pid,", "      pid:   {typo: 1, type: control.Pid,")
    with pytest.raises(mcakit.ConfigError) as e:
        mcakit.load(bad)
    msg = str(e.value)
    assert msg.startswith("<yaml>:9:"), msg  # the line of 'pid:' in the text (1-based, after the leading newline)
    assert "typo" in msg


def test_error_in_file_names_the_file(tmp_path):
    f = tmp_path / "broken.yaml"
    f.write_text(AXIS_YAML.replace("sim.Axis1D", "sim.NoSuchType"))
    with pytest.raises(mcakit.ConfigError) as e:
        mcakit.load(str(f))
    msg = str(e.value)
    assert msg.startswith(f"{f}:10:"), msg
    assert "sim.NoSuchType" in msg and "sim.Axis1D" in msg  # the known types are listed


def test_yaml_syntax_error_location():
    with pytest.raises(mcakit.ConfigError) as e:
        mcakit.load("loops:\n  fast: {period: 1ms\n")
    assert str(e.value).startswith("<yaml>:"), str(e.value)


def test_bad_set_names_the_override():
    with pytest.raises(mcakit.ConfigError) as e:
        mcakit.load(AXIS_YAML, set={"axis.plant.mass": -1.0})
    msg = str(e.value)
    assert "--set axis.plant.mass=-1.0" in msg, msg
    with pytest.raises(mcakit.ConfigError) as e:
        mcakit.load(AXIS_YAML, set=["axis.plant.nothing=1"])
    assert "nothing" in str(e.value) and "mass" in str(e.value)


def test_relative_include_is_taken_against_the_file(tmp_path, monkeypatch):
    sub = tmp_path / "sub"
    sub.mkdir()
    (sub / "loops.yaml").write_text("loops:\n  fast: {period: 2ms}\n")
    main = sub / "main.yaml"
    main.write_text("include: loops.yaml\n" + AXIS_YAML.replace("loops:\n  fast: {period: 1ms}\n", ""))
    monkeypatch.chdir(tmp_path)  # not the file's folder: the include is found beside the file
    part = mcakit.load("sub/main.yaml")
    part.run_cycles(10)
    assert part.time == pytest.approx(0.018)  # 10 cycles of 2 ms, the last at 18 ms


def test_include_in_text_is_taken_against_the_current_directory(tmp_path, monkeypatch):
    (tmp_path / "loops.yaml").write_text("loops:\n  fast: {period: 2ms}\n")
    monkeypatch.chdir(tmp_path)
    part = mcakit.load("include: loops.yaml\n" + AXIS_YAML.replace("loops:\n  fast: {period: 1ms}\n", ""))
    assert part.loops == ["fast"]


def test_missing_plugin_is_a_config_error(tmp_path):
    with pytest.raises(mcakit.ConfigError) as e:
        mcakit.load(AXIS_YAML, plugins=[str(tmp_path / "libnothing.so")])
    assert "libnothing.so" in str(e.value)


def test_missing_file():
    with pytest.raises(mcakit.ConfigError) as e:
        mcakit.load("no/such/part.yaml")
    assert "no/such/part.yaml" in str(e.value)
