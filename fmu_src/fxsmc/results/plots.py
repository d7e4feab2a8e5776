"""Figures of closed-loop traces (matplotlib, drawn off-screen to PNG)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def trace_figure(path, trace, title=""):
    """e1 and e2, S, u, d against d_hat: what the paper's figures 1-2 show."""
    t = trace["time"]
    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    ax[0].plot(t, trace["e1"], label="e1 = q - q_r [rad]")
    ax[0].plot(t, trace["e2"], label="e2 = q' - q_r' [rad/s]")
    ax[1].plot(t, trace["S"], color="C2", label="S")
    ax[2].plot(t, trace["u"], color="C3", label="u [N m]")
    ax[3].plot(t, trace["d"], color="k", label="d [N m]")
    ax[3].plot(t, trace["d_hat"], "--", color="C1", label="d_hat")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right")
    ax[-1].set_xlabel("time [s]")
    if title:
        ax[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def comparison_figure(path, runs, signals, title="", xlim=None):
    """runs: {label: trace}; one panel per signal, every run on each panel."""
    fig, ax = plt.subplots(len(signals), 1, figsize=(8, 2.3 * len(signals) + 0.6), sharex=True,
                           squeeze=False)
    ax = ax[:, 0]
    for a, (sig, label) in zip(ax, signals):
        for name, tr in runs.items():
            a.plot(tr["time"], tr[sig], label=name)
        a.set_ylabel(label)
        a.grid(True, alpha=0.3)
    ax[0].legend(loc="upper right")
    ax[-1].set_xlabel("time [s]")
    if xlim:
        ax[-1].set_xlim(*xlim)
    if title:
        ax[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
