"""Plots of the 1P reproduction (paper Figs. 5a, 5b, 6a, 6b, 6c) from the CSVs ntrfc-1p writes.

Run by Debian's own interpreter:
  /usr/bin/python3 -I tools/plot_1p.py OUT_DIR [--only fig5|fig6]   the paper's figures
  /usr/bin/python3 -I tools/plot_1p.py --tune CSV PNG                one sweep of `ntrfc-1p tune`
  /usr/bin/python3 -I tools/plot_1p.py --envsweep CSV TRACES OUT_DIR `ntrfc-1p envsweep`: the force
      traces per k_E on one figure, the metrics against k_E on another
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    cols = {k: [] for k in rows[0]} if rows else {}
    for r in rows:
        for k, v in r.items():
            try:
                cols[k].append(float(v) if v not in ("", "null") else float("nan"))
            except ValueError:  # a word column (the law)
                cols[k].append(v)
    return cols


def save(fig, out, name):
    path = os.path.join(out, name)
    fig.tight_layout()
    fig.savefig(path + ".tmp.png", dpi=120)
    os.replace(path + ".tmp.png", path)
    plt.close(fig)
    return path


def fig5(out):
    envs = [("fig5_soft.csv", "k_E = 1000 N/m, c_E = 1 N s/m", "tab:blue", -0.0225),
            ("fig5_stiff.csv", "k_E = 10000 N/m, c_E = 10 N s/m", "tab:red", -0.0041)]
    written = []
    fig, ax = plt.subplots(figsize=(8, 5))
    for name, label, color, paper_opt in envs:
        d = read(os.path.join(out, name))
        k = [-x for x in d["k_F"]]
        ax.plot(k, d["ts_s"], color=color, label=f"{label}: firmware closed loop")
        ax.plot(k, d["linear_ts_s"], color=color, ls="--", lw=1, label=f"{label}: Eq. 6 step from rest")
        ax.axvline(-paper_opt, color=color, ls=":", lw=1, label=f"paper optimum k_F = {paper_opt}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("-k_F (m/(N s))")
    ax.set_ylabel("±2% settling time T_S of f_M (s)")
    ax.set_title("Fig. 5a: contact-force settling time vs FMA gain (1P device)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    written.append(save(fig, out, "fig5a_ts_vs_kF.png"))

    fig, ax = plt.subplots(figsize=(8, 5))
    for name, label, color, paper_opt in envs:
        d = read(os.path.join(out, name))
        k = [-x for x in d["k_F"]]
        ax.plot(k, d["overshoot_pct"], color=color, label=f"{label}: % overshoot")
        ax.plot(k, d["wiggle_pct"], color=color, ls="--", label=f"{label}: % wiggle")
        ax.axvline(-paper_opt, color=color, ls=":", lw=1, label=f"paper optimum k_F = {paper_opt}")
    ax.set_xscale("log")
    ax.set_xlabel("-k_F (m/(N s))")
    ax.set_ylabel("percent of the final force (%)")
    ax.set_ylim(0, 150)
    ax.set_title("Fig. 5b: overshoot and wiggle of f_M vs FMA gain (firmware closed loop)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    written.append(save(fig, out, "fig5b_po_pw_vs_kF.png"))
    return written


def fig6(out):
    written = []
    d = read(os.path.join(out, "fig6_soft.csv"))
    t = d["t_s"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(t, d["xdot_C_mps"], label="commanded rate ẋ_C")
    ax.plot(t, d["xdot_F_mps"], label="FMA rate ẋ_F = k_F f_M")
    ax.plot(t, d["xdot_M_mps"], label="resolved rate ẋ_M = ẋ_C − ẋ_F")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("rate (m/s)")
    ax.set_title("Fig. 6a: NTRFC rates (k_F = -0.0225, k_E = 1000 N/m)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    written.append(save(fig, out, "fig6a_rates.png"))

    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(t, d["L_A_m"], label="actual length L_A")
    ax.plot(t, d["L_C_m"], ls="--", label="commanded length L_C")
    ax.axhline(0.10, color="gray", ls=":", label="environment L_0 = 0.10 m")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("length (m)")
    ax.set_title("Fig. 6b: actuator length L_A")
    ax.grid(True, alpha=0.3)
    ax.legend()
    written.append(save(fig, out, "fig6b_length.png"))

    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(t, d["f_M_N"], label="contact force f_M, k_E = 1000 N/m, k_F = -0.0225")
    ax.axhline(0.1 / -0.0225, color="tab:blue", ls=":", label="Eq. 8: ẋ_C/k_F = -4.44 N")
    s = read(os.path.join(out, "fig6_stiff.csv"))
    ax.plot(s["t_s"], s["f_M_N"], color="tab:red", alpha=0.8, label="contact force f_M, k_E = 10000 N/m, k_F = -0.0041")
    ax.axhline(0.1 / -0.0041, color="tab:red", ls=":", label="Eq. 8: ẋ_C/k_F = -24.4 N")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("force (N)")
    ax.set_title("Fig. 6c: contact force f_M (on the device; negative pushes back)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    written.append(save(fig, out, "fig6c_force.png"))

    f = read(os.path.join(out, "free_motion.csv"))
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(f["t_s"], [1000 * x for x in f["L_A_linear_m"]], label="Eq. 3, continuous")
    ax.plot(f["t_s"], [1000 * x for x in f["L_A_firmware_m"]], ls="--", label="firmware PD at 1 kHz")
    ax.axhline(10 * 1.06, color="gray", ls=":", label="6% overshoot spec")
    ax.axvline(0.25, color="gray", ls="-.", label="0.25 s settling spec")
    ax.set_xlim(0, 1)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("L_A (mm)")
    ax.set_title("Free motion: L_A for a 10 mm step of L_C, kP = 500, kD = 75")
    ax.grid(True, alpha=0.3)
    ax.legend()
    written.append(save(fig, out, "free_motion_step.png"))
    return written


def tune_plot(csv_path, png_path):
    d = read(csv_path)
    k = [-x for x in d["k_F"]]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    a1.plot(k, d["ts_s"], label="T_S, firmware closed loop")
    a1.plot(k, d["linear_ts_s"], ls="--", label="T_S, Eq. 6 step from rest")
    a1.set_yscale("log")
    a1.set_ylabel("±2% settling time (s)")
    a1.set_title(f"k_F sweep: {os.path.basename(csv_path)}")
    a1.grid(True, which="both", alpha=0.3)
    a1.legend()
    a2.plot(k, d["overshoot_pct"], label="% overshoot")
    a2.plot(k, d["wiggle_pct"], ls="--", label="% wiggle")
    a2.set_xscale("log")
    a2.set_xlabel("-k_F (m/(N s))")
    a2.set_ylabel("percent of the final force (%)")
    a2.grid(True, which="both", alpha=0.3)
    a2.legend()
    fig.tight_layout()
    fig.savefig(png_path + ".tmp.png", dpi=120)
    os.replace(png_path + ".tmp.png", png_path)
    print(f"wrote {png_path}")


def envsweep_plots(csv_path, traces_path, out):
    d, t = read(csv_path), read(traces_path)
    laws = [("paper", "the paper law"), ("shaped", "the shaped law")]
    rows = {law: [i for i, x in enumerate(d["law"]) if x == law] for law, _ in laws}
    fig, axes = plt.subplots(1, 2, figsize=(14, 5), sharey=True)
    for ax, (law, title) in zip(axes, laws):
        for i in rows[law]:
            k, tc = d["k_E"][i], d["t_contact_s"][i]
            col = t[f"f_M_{law}_kE_{k:g}"]
            ax.plot([x - tc for x in t["t_s"]], [-f for f in col], label=f"k_E = {k:g} N/m", lw=1)
        ax.set_xlim(-0.05, 2.5)
        ax.set_xlabel("time after contact (s)")
        ax.set_title(f"1P, {title} (k_F = -0.0225 m/(N s)), walls from soft to rigid")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("contact force -f_M (N)")
    axes[0].set_ylim(-1, 20)
    p1 = save(fig, out, "envsweep_force.png")
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(8, 10), sharex=True)
    for law, title in laws:
        r = rows[law]
        k = [d["k_E"][i] for i in r]
        pick = lambda name: [d[name][i] for i in r]  # noqa: E731
        m = "o" if law == "paper" else "s"
        a1.plot(k, pick("ts_s"), marker=m, label=f"T_S, {title}")
        a2.plot(k, pick("overshoot_pct"), marker=m, label=f"% overshoot, {title}")
        a2.plot(k, pick("wiggle_pct"), marker=m, ls="--", label=f"% wiggle, {title}")
        a3.plot(k, pick("peak_force_N"), marker=m, label=f"peak |f_M|, {title}")
    r = rows["shaped"]
    a2.plot([d["k_E"][i] for i in r], [d["wiggle_bound_pct"][i] for i in r], ls=":", c="k", label="wiggle bound of the first contact sample")
    a3.plot([d["k_E"][i] for i in r], [d["impact_reference_N"][i] for i in r], ls=":", c="k", label="one-sample reference k_E v T + |f_ss|")
    a1.axhline(1.0, ls=":", c="k", lw=0.8)
    a1.set_ylabel("T_S after contact (s)")
    a2.set_yscale("symlog", linthresh=1)
    a2.set_ylabel("% of f_ss")
    a3.set_ylabel("force (N)")
    a3.set_xscale("log")
    a3.set_xlabel("k_E (N/m), c_E = k_E/1000")
    for a in (a1, a2, a3):
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=7)
    p2 = save(fig, out, "envsweep_metrics.png")
    return [p1, p2]


def main():
    args = sys.argv[1:]
    if len(args) == 4 and args[0] == "--envsweep":
        for p in envsweep_plots(args[1], args[2], args[3]):
            print(f"wrote {p}")
        return 0
    if len(args) == 3 and args[0] == "--tune":
        tune_plot(args[1], args[2])
        return 0
    only = None
    if len(args) == 3 and args[1] == "--only" and args[2] in ("fig5", "fig6"):
        only = args[2]
    elif len(args) != 1:
        print("usage: plot_1p.py OUT_DIR [--only fig5|fig6] | plot_1p.py --tune CSV PNG", file=sys.stderr)
        return 2
    out = args[0]
    written = (fig5(out) if only != "fig6" else []) + (fig6(out) if only != "fig5" else [])
    for p in written:
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
