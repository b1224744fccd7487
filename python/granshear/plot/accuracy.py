"""The accuracy-cost front: deviation from the exact reference against wall time."""

from __future__ import annotations

from ..checks import path_option


def accuracy_front(cost, *, ax=None, path=None):
    """Largest |relative deviation| of T11, T22, -T21 against wall time per run, log-log, one
    line per strategy, each point labelled with its knob. Returns the Figure."""
    path_option("path", path, none="not saved")
    from matplotlib.figure import Figure

    if ax is None:
        fig = Figure(figsize=(6.4, 4.6))
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    t = cost.table
    ref = t[t["strategy"] == cost.reference].iloc[-1]
    if cost.reference == "event":
        ax.axvline(ref["wall_time"], color="C2", linestyle="--",
                   label="event-driven (exact): its wall time")
    # The reference's own statistical error: deviations below it are not resolved.
    noise = max(ref[f"{q}_err"] / abs(ref[q]) for q in ("T11", "T22", "-T21"))
    ax.axhline(noise, color="0.4", linestyle=":", label="standard error of the reference")
    for strategy, marker in (("overlap", "o"), ("overlap+contact_time", "^"), ("soft", "s")):
        part = t[t["strategy"] == strategy]
        if part.empty:
            continue
        dev = part["max_dev"].abs().clip(lower=1e-4)
        ax.plot(part["wall_time"], dev, marker=marker, label=strategy)
        for _, r in part.iterrows():
            if r["value"] is not None and r["value"] == r["value"]:
                label = (f"{100 * r['value']:g}%" if strategy.startswith("overlap")
                         else f"{r['value']:g} t_f")
                ax.annotate(label, (r["wall_time"], max(abs(r["max_dev"]), 1e-4)),
                            textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time per run (s)")
    ax.set_ylabel(f"max |relative deviation| from {cost.reference}")
    s = cost.scene
    ax.set_title(f"accuracy against cost: nu = {s.nu}, e = {s.e}, L/d = {s.L:.2f}")
    ax.legend(loc="lower center", fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    if path is not None:
        fig.savefig(path, dpi=110, bbox_inches="tight")
    return fig
