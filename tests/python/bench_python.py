#!/usr/bin/env python3
"""Benchmark of the Python binding against floors measured in the same run.

1. part.run_cycles(10000) from Python against the same Part::run_cycles(10000) called straight
   from C++ (mcakit._mcakit._cpp_run_cycles), alternating on one part (two parts would differ by
   where their memory lies): target <= 1.05x.
2. One part["..."] read against a bare pybind11 call taking the same string and returning a
   float (reported; the cost of the lookup cache and the element read).
Exits 1 when the run_cycles target is missed.
"""
import argparse
import os
import pathlib
import sys
import time
import timeit

import mcakit
from mcakit import _mcakit

SOURCE = pathlib.Path(os.environ.get("MCAKIT_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


def run_cycles_ratio(rounds, cycles):
    config = str(SOURCE / "config" / "axis_part.yaml")
    part = mcakit.load(config)
    part.run_cycles(1000)  # warm: caches, first allocations
    _mcakit._cpp_run_cycles(part, 1000)
    py_t, cpp_t = [], []
    for i in range(rounds):  # alternating, so that a slower phase of the machine hits both
        for which in ((0, 1) if i % 2 == 0 else (1, 0)):
            t0 = time.perf_counter()
            if which == 0:
                part.run_cycles(cycles)
            else:
                _mcakit._cpp_run_cycles(part, cycles)
            (py_t if which == 0 else cpp_t).append(time.perf_counter() - t0)
    assert part.cycles("servo") == 2000 + 2 * rounds * cycles
    return min(py_t), min(cpp_t)  # the least disturbed round of each (a shared machine adds only delay)


def read_ratio(n):
    part = mcakit.load(str(SOURCE / "config" / "axis_part.yaml"))
    part.run_cycles(10)
    path = "axis.servo.plant.so.position"
    bare = _mcakit._bare_call
    read = min(timeit.repeat(lambda: part[path], number=n, repeat=5)) / n
    call = min(timeit.repeat(lambda: bare(path), number=n, repeat=5)) / n
    return read, call


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=41)
    ap.add_argument("--cycles", type=int, default=10000)
    ap.add_argument("--reads", type=int, default=200000)
    a, _ = ap.parse_known_args()
    py, cpp = run_cycles_ratio(a.rounds, a.cycles)
    ratio = py / cpp
    print(f"run_cycles({a.cycles}): python {py * 1e3:.3f} ms, C++ {cpp * 1e3:.3f} ms, ratio {ratio:.3f} (target <= 1.05)")
    read, call = read_ratio(a.reads)
    print(f'part["..."]: {read * 1e9:.0f} ns, bare pybind11 call {call * 1e9:.0f} ns, ratio {read / call:.2f}')
    return 0 if ratio <= 1.05 else 1


if __name__ == "__main__":
    sys.exit(main())
