# Ctrl-C in the interpreter stops a run cleanly, on the simulated and the real clock.
import os
import signal
import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent("""
    import sys, mcakit
    part = mcakit.load(sys.argv[1], sim_clock=sys.argv[2] == "sim")
    try:
        print("ready", flush=True)  # inside: a SIGINT right after it is taken here too
        part.run_for(1e6)
    except KeyboardInterrupt:
        running = part.running
        part.stop()
        print(f"interrupted cycles={part.cycles('servo')} was_running={running} running={part.running}", flush=True)
        sys.exit(0)
    print("not interrupted", flush=True)
    sys.exit(1)
""")


@pytest.mark.parametrize("clock", ["sim", "real"])
def test_sigint_stops_the_run(config, clock):
    p = subprocess.Popen([sys.executable, "-c", SCRIPT, config("axis_part.yaml"), clock],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=os.environ)
    try:
        assert p.stdout.readline().strip() == "ready"  # waits for the child's line
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 0, err
    assert "interrupted" in out and "running=False" in out, out
    cycles = int(out.split("cycles=")[1].split()[0])
    assert cycles >= 0
