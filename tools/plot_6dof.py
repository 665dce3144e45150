"""Plots of the 6-dof runs (paper Figs. 11a-c and 12a-c) from the CSVs `ntrfc-6dof run --csv` writes.

Run by Debian's own interpreter:
  /usr/bin/python3 -I tools/plot_6dof.py OUT_DIR
reads OUT_DIR/6dof_*.csv and writes one PNG per run next to it: (a) commanded rates, (b) peg
displacements, (c) contact forces, in the paper's English units; the peg-in-hole runs add the
insertion depth and the moments, the singularity run the joint angles and sigma_min.
"""
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_1p import read, save  # noqa: E402

IN = 0.0254
LBF = 4.4482216152605
AXES = (("x", "tab:blue"), ("y", "tab:red"), ("z", "tab:green"))


def contact_figure(c, title):
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    t = c["t_s"]
    for a, colour in AXES:
        ax[0].plot(t, [v / IN for v in c["v" + a]], color=colour, label=a)
        ax[1].plot(t, [v / IN for v in c["d" + a]], color=colour, label=a)
        ax[2].plot(t, [v / LBF for v in c["f" + a]], color=colour, label=a)
    ax[0].set_ylabel("commanded rate (in/s)")
    ax[1].set_ylabel("peg displacement (in)")
    ax[2].set_ylabel("contact force F_M (lbf)")
    ax[2].set_xlabel("time (s)")
    ax[0].set_title(title)
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(loc="best")
    return fig


def hole_figure(c, title):
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    t = c["t_s"]
    ax[0].plot(t, [1e3 * v for v in c["depth_m"]], color="k")
    ax[0].set_ylabel("insertion depth (mm)")
    for a, colour in AXES:
        ax[1].plot(t, c["f" + a], color=colour, label="f" + a)
        ax[2].plot(t, c["m" + a], color=colour, label="m" + a)
    ax[1].set_ylabel("force F_M (N)")
    ax[2].set_ylabel("moment M_M (N m)")
    ax[2].set_xlabel("time (s)")
    ax[0].set_title(title)
    for a in ax:
        a.grid(True, alpha=0.3)
    ax[1].legend(loc="best")
    ax[2].legend(loc="best")
    return fig


def singularity_figure(c, title):
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    t = c["t_s"]
    for j in range(1, 7):
        ax[0].plot(t, [57.29578 * v for v in c["theta_A%d" % j]], label="q%d" % j)
    ax[0].set_ylabel("joint angle (deg)")
    ax[0].legend(loc="best", ncol=3)
    dt = t[1] - t[0] if len(t) > 1 else 1e-3
    for j in range(1, 7):
        q = c["theta_C%d" % j]
        ax[1].plot(t[1:], [(q[k] - q[k - 1]) / dt for k in range(1, len(q))], label="q%d" % j)
    ax[1].set_ylabel("commanded joint rate (rad/s)")
    ax[2].semilogy(t, [max(v, 1e-9) for v in c["sigma_min"]], color="k")
    ax[2].set_ylabel("sigma_min of J_M")
    ax[2].set_xlabel("time (s)")
    ax[0].set_title(title)
    for a in ax:
        a.grid(True, alpha=0.3)
    return fig


def main(out):
    written = []
    for path in sorted(glob.glob(os.path.join(out, "6dof_*.csv"))):
        name = os.path.splitext(os.path.basename(path))[0]
        c = read(path)
        if not c:
            continue
        if "peg_hole" in name:
            fig = hole_figure(c, name + (" (FMA off)" if "nofma" in name else " (FMA on)"))
        elif "singularity" in name:
            fig = singularity_figure(c, name)
        else:
            fig = contact_figure(c, name)
        written.append(save(fig, out, name + ".png"))
    for w in written:
        print("wrote", w)
    return 0 if written else 1


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
