"""Plots of the 6-dof runs (paper Figs. 11a-c and 12a-c) from the CSVs `ntrfc-6dof run --csv` writes.

Run by Debian's own interpreter:
  /usr/bin/python3 -I tools/plot_6dof.py OUT_DIR
  /usr/bin/python3 -I tools/plot_6dof.py --laws NAME OUT_DIR   `tools/ntrfc laws6`: OUT_DIR/NAME_{paper,shaped}.csv
      and .json side by side (Fig. 11c for each FMA law) and, per axis, the transient from its own contact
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


def axis_metrics(c, summary):
    """Per force axis: its own contact (the tool reaching its board: |d| >= gap - 0.05 mm), the
    time from it until f stays within +-5% of v/K_F, the overshoot, and the wiggle of the last 4 s
    (+-(max - min)/2 of the mean, %)."""
    t = c["t_s"]
    gaps = summary["corner_gap_m"]  # the run's own (ntrfc-6dof run --json)
    out = []
    for i, (a, _) in enumerate(AXES):
        target = summary["F_theory_N"][i]
        f = c["f" + a]
        d = [abs(v) for v in c["d" + a]]
        i0 = next((k for k, v in enumerate(d) if v >= gaps[i] - 5e-5), None)
        tail = [v for tt, v in zip(t, f) if tt > t[-1] - 4]
        mean = sum(tail) / len(tail)
        m = {"axis": a, "contact_s": float("nan"), "settle_s": float("nan"), "overshoot_pct": float("nan"),
             "wiggle_pct": 100 * (max(tail) - min(tail)) / 2 / abs(mean) if mean else float("nan"), "mean_N": mean,
             "target_N": target}
        if i0 is not None and target:
            r = [v / target for v in f]
            last = max([k for k in range(i0, len(r)) if abs(r[k] - 1) > 0.05], default=i0)
            m.update(contact_s=t[i0], settle_s=t[last] - t[i0], overshoot_pct=100 * max(0.0, max(r[i0:]) - 1))
        out.append(m)
    return out


def laws_figure(name, out):
    import json
    runs = []
    for law in ("paper", "shaped"):
        c = read(os.path.join(out, f"{name}_{law}.csv"))
        with open(os.path.join(out, f"{name}_{law}.json")) as fh:
            summary = json.load(fh)
        runs.append((law, c, summary))
    fig, axes = plt.subplots(1, 2, figsize=(14, 5), sharey=True)
    print(f"{name}: per axis from its own contact (+-5% band of v/K_F; wiggle over the last 4 s)")
    print(f"  {'law':7} {'axis':4} {'contact s':>9} {'settle s':>9} {'PO %':>7} {'wiggle +-%':>10} {'mean lbf':>9} {'v/K_F lbf':>9}")
    for ax, (law, c, summary) in zip(axes, runs):
        for a, colour in AXES:
            ax.plot(c["t_s"], [v / LBF for v in c["f" + a]], color=colour, label=a, lw=1)
        for i, (a, colour) in enumerate(AXES):
            ax.axhline(summary["F_theory_N"][i] / LBF, color=colour, ls=":", lw=0.8)
        ax.set_title(f"{name}, the {law} law: contact force F_M (dotted: v/K_F)")
        ax.set_xlabel("time (s)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
        for m in axis_metrics(c, summary):
            print(f"  {law:7} {m['axis']:4} {m['contact_s']:9.2f} {m['settle_s']:9.2f} {m['overshoot_pct']:7.1f} {m['wiggle_pct']:10.1f}"
                  f" {m['mean_N'] / LBF:9.2f} {m['target_N'] / LBF:9.2f}")
        print(f"  {law:7} max joint rate {summary['max_joint_rate_rad_s']:.3f} rad/s, largest tick-to-tick change"
              f" {summary['max_rate_step_rad_s']:.3f} rad/s")
    axes[0].set_ylabel("lbf")
    print("wrote", save(fig, out, f"{name}_laws.png"))
    return 0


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
    if len(sys.argv) == 4 and sys.argv[1] == "--laws":
        sys.exit(laws_figure(sys.argv[2], sys.argv[3]))
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
