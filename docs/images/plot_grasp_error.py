#!/usr/bin/python3
"""Plots the grasp error over time from a grasp part's --trace CSV (tools/make-docs.sh runs it).

The trace must probe hand.controller.so.grasp_error, hand.controller.so.state and
hand.gripper.so.true_error. The error the controller measured (tactile-visual matching) is drawn
against the simulation's ground truth, and the controller's state below it.
usage: plot_grasp_error.py TRACE.csv OUT.svg
"""
import csv
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

# The order of grasp.Controller's SO `state` (its element description says the same).
STATES = ["wait-plan", "approach", "contact", "verify", "correct", "hold", "fail", "sensor_lost"]


def column(rows, name):
    """Values of one column; -1 (nothing measured yet) becomes None, a gap in the plot."""
    values = [float(r[name]) for r in rows]
    return [None if v < 0 else v for v in values]


def main(trace, out):
    with open(trace, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{trace}: no rows")
    t = [float(r["time_s"]) for r in rows]
    measured = column(rows, "hand.controller.so.grasp_error")
    true = column(rows, "hand.gripper.so.true_error")
    state = [int(float(r["hand.controller.so.state"])) for r in rows]

    plt.rcParams.update({"svg.fonttype": "none", "svg.hashsalt": "mcakit", "font.size": 9})
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 4),
                                      gridspec_kw={"height_ratios": [3, 2]})
    top.step(t, true, where="post", label="true contact error (simulation's ground truth)", color="#999999")
    top.step(t, measured, where="post", label="grasp error the controller measured", color="#c0392b")
    top.set_ylabel("error (mm)")
    top.legend(loc="upper right", frameon=False)
    top.grid(alpha=0.3)
    used = sorted(set(state))
    bottom.step(t, state, where="post", color="#2e6da4")
    bottom.set_yticks(used)
    bottom.set_yticklabels([STATES[s] if 0 <= s < len(STATES) else str(s) for s in used])
    bottom.set_xlabel("time (s, simulated clock)")
    bottom.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, metadata={"Date": None})


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
