"""Timeline -> PNG (matplotlib, no display needed)."""
from . import outfile
from .timeline import PANELS, Timeline

COLORS = {"armed": "#d62728", "ground_contact": "#8c564b", "maybe_landed": "#ff7f0e", "landed": "#2ca02c",
          "freefall": "#9467bd", "in_ground_effect": "#17becf", "disarm_request": "#e377c2"}


def png(tl: Timeline, path: str, title: str, dpi: int = 72) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [("armed", tl.armed)] + list(tl.states.items())
    cond_rows = list(tl.conditions.items())
    fig, axes = plt.subplots(2 + len(PANELS), 1, figsize=(11, 9.5), sharex=True,
                             gridspec_kw=dict(height_ratios=[len(rows) * 0.45, len(cond_rows) * 0.35]
                                              + [1] * len(PANELS)))
    ax = axes[0]
    for i, (name, spans) in enumerate(rows):
        y = len(rows) - 1 - i
        ax.broken_barh([(a, b - a) for a, b in spans], (y - 0.35, 0.7), color=COLORS.get(name, "#1f77b4"))
    for t in tl.disarms:
        ax.axvline(t, color="black", linestyle="--", linewidth=1)
        ax.annotate("disarm frame", (t, len(rows) - 0.4), xytext=(4, 0), textcoords="offset points", fontsize=8)
    ax.set_yticks(range(len(rows)))
    ax.set_yticklabels([n for n, _ in reversed(rows)], fontsize=8)
    # a title made from a file name: "$...$" is no mathtext, a control character its escape
    from .display import shown
    ax.set_title(shown(title), fontsize=10, parse_math=False)
    ax = axes[1]
    for i, (name, spans) in enumerate(cond_rows):
        y = len(cond_rows) - 1 - i
        ax.broken_barh([(a, b - a) for a, b in spans], (y - 0.3, 0.6), color="#7f7f7f")
    ax.set_yticks(range(len(cond_rows)))
    ax.set_yticklabels([n for n, _ in reversed(cond_rows)], fontsize=7)
    for ax, (label, lines) in zip(axes[2:], PANELS):
        for frame, sig, name in lines:
            xs, ys = tl.series.get((frame, sig), ([], []))
            if xs:
                ax.plot(xs, ys, linewidth=1, label=name)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=7)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time (s from the first frame)", fontsize=8)
    axes[-1].set_xlim(0, max(tl.end, 1e-3))
    fig.tight_layout()
    with outfile.replaced(path, binary=True) as out:  # a PNG whole or not at all, as every output
        fig.savefig(out, format="png", dpi=dpi, metadata={"Software": None})
    plt.close(fig)
