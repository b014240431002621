#!/usr/bin/env python3
"""The grasp part under a sweep of injected finger positioning errors, plotted with matplotlib.

Runs config/grasp_part.yaml on the simulated clock once per error (hand.gripper.error_u_mm),
records the grasp controller and the tactile features of both fingers, and writes:
  grasp_error.png       measured grasp error over time, one line per run
  tactile_features.png  force and contact centre (cog_x) per finger over time, per run
  heatmaps.png          the tactile pads at the end of each run (the `pads` blackboard)

  PYTHONPATH=build/python python3 examples/python/plot_grasp.py --out out/plots
"""
import argparse
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import mcakit  # noqa: E402

SOURCE = pathlib.Path(__file__).resolve().parents[2]
HOLD = 5  # grasp.Controller so.state


def run(error_mm, out, seconds):
    """One run: the traces of the controller and the features, the pads image at the end."""
    part = mcakit.load(str(SOURCE / "config" / "grasp_part.yaml"), set={
        "hand.gripper.error_u_mm": error_mm,
        "vision.overlay.output_dir": str(out / "overlays"),
        "hand.heatmap.output_dir": str(out / "heatmaps"),
    })
    ctl = part.record("hand.controller.so[state, grasp_error]", "hand.features0.so[force, cog_x]",
                      "hand.features1.so[force, cog_x]")
    part.run_for(seconds)
    return {"error_mm": error_mm, "trace": ctl, "pads": part.blackboard("pads"),
            "state": part["hand.controller.so.state"], "final_error": part["hand.controller.so.grasp_error"]}


def plot(runs, out):
    files = []
    fig, ax = plt.subplots(figsize=(7, 4))
    for r in runs:
        t = r["trace"]
        measured = t["grasp_error"] > 0
        ax.step(t.time[measured], t["grasp_error"][measured], where="post", label=f"injected {r['error_mm']:g} mm")
    ax.axhline(1.0, color="grey", linestyle=":", label="tolerance")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("measured grasp error (mm)")
    ax.set_title("grasp error over time")
    ax.legend()
    files.append(out / "grasp_error.png")
    fig.savefig(files[-1], dpi=100, bbox_inches="tight")
    plt.close(fig)

    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for r in runs:
        t = r["trace"]
        for finger, style in ((0, "-"), (1, "--")):
            axes[0].plot(t.time, t[f"hand.features{finger}.so.force"], style, label=f"{r['error_mm']:g} mm, finger {finger}")
            axes[1].plot(t.time, t[f"hand.features{finger}.so.cog_x"], style)
    axes[0].set_ylabel("force (N)")
    axes[1].set_ylabel("contact centre cog_x (cells)")
    axes[1].set_xlabel("time (s)")
    axes[0].legend(fontsize="small", ncol=2)
    files.append(out / "tactile_features.png")
    fig.savefig(files[-1], dpi=100, bbox_inches="tight")
    plt.close(fig)

    fig, axes = plt.subplots(1, len(runs), figsize=(3.5 * len(runs), 2.5), squeeze=False)
    for ax, r in zip(axes[0], runs):
        ax.imshow(r["pads"], cmap="inferno")
        ax.set_title(f"{r['error_mm']:g} mm: final pads")
        ax.axis("off")
    files.append(out / "heatmaps.png")
    fig.savefig(files[-1], dpi=100, bbox_inches="tight")
    plt.close(fig)
    return files


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="out/plots", help="folder for the PNGs (created)")
    ap.add_argument("--errors", default="2,4,6", help="injected errors in mm, comma separated")
    ap.add_argument("--seconds", type=float, default=2.0, help="virtual time per run")
    a = ap.parse_args(argv)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = [run(float(e), out, a.seconds) for e in a.errors.split(",")]
    for r in runs:
        print(f"injected {r['error_mm']:g} mm: state {r['state']:g} ({'hold' if r['state'] == HOLD else 'no hold'}), "
              f"final error {r['final_error']:.3f} mm")
    for f in plot(runs, out):
        print(f"wrote {f}")
    return runs


if __name__ == "__main__":
    main()
    sys.exit(0)
