"""Pictures of the strategy study: learning curves for example goals (thesis figure 6.5) and the
average steps per strategy with their standard deviation (figure 6.6). matplotlib, Agg backend,
so it runs headless."""
from __future__ import annotations

from typing import Dict, Sequence

from .posterior import TOP_K
from .strategies import StrategyResult, Trace

COLOURS = {"ND": "#d62728", "OD": "#ff7f0e", "D&S": "#2ca02c", "NS": "#1f77b4", "PaS": "#9467bd"}


def strategy_figure(results: Dict[str, StrategyResult], examples: Sequence[Sequence[Trace]],
                    path: str, note: str = "") -> str:
    """Writes the PNG; `examples` holds, per example goal, one Trace per base strategy."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from matplotlib.ticker import FixedLocator, MaxNLocator, NullFormatter, NullLocator

    ncols = max(1, len(examples))
    fig = plt.figure(figsize=(4.0 * ncols, 8.6))
    grid = fig.add_gridspec(2, ncols, height_ratios=[1.0, 1.05], hspace=0.42, wspace=0.28,
                            top=0.93)
    for i, traces in enumerate(examples):
        ax = fig.add_subplot(grid[0, i])
        top = 1
        for j, t in enumerate(traces):
            colour = COLOURS.get(t.strategy, "k")
            base = t.curve(select=False)
            sel = t.curve(select=True)
            top = max(top, max(base), max(sel))
            # A small sideways shift per strategy keeps identical curves visible.
            dx = (j - (len(traces) - 1) / 2.0) * 0.06
            ax.plot([k + dx for k in range(len(base))], base, "-o", color=colour, ms=3.5, lw=1.6,
                    label=t.strategy)
            ax.plot([k + dx for k in range(len(sel))], sel, "--", color=colour, lw=1.1,
                    alpha=0.8, label=t.strategy + "+select")
        ax.axhline(TOP_K + 0.5, color="0.6", lw=0.8, ls=":")
        ax.text(0.98, TOP_K + 0.6, "top four", ha="right", va="bottom", fontsize=7, color="0.4",
                transform=ax.get_yaxis_transform())
        ax.set_yscale("log")
        ax.set_ylim(top * 1.3, 0.8)          # rank 1 at the top, as "better" is up
        ticks = [v for v in (1, 2, 4, 10, 20, 50, 100, 200) if v <= top * 1.3]
        ax.yaxis.set_major_locator(FixedLocator(ticks))
        ax.yaxis.set_major_formatter(matplotlib.ticker.FixedFormatter([str(v) for v in ticks]))
        ax.yaxis.set_minor_locator(NullLocator())
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlabel("number of actions")
        if i == 0:
            ax.set_ylabel("rank of the goal")
        ax.set_title(f"{'abcdefgh'[i]}) goal {traces[0].goal.short()}", fontsize=10)
        ax.grid(True, which="both", alpha=0.25)
        if i == 0:
            handles, labels = ax.get_legend_handles_labels()
            fig.legend(handles, labels, loc="upper center", ncol=10, fontsize=8,
                       bbox_to_anchor=(0.5, 0.995), frameon=False)

    ax = fig.add_subplot(grid[1, :])
    names = list(results)
    means = [results[n].mean for n in names]
    stds = [results[n].std for n in names]
    colours = [COLOURS.get(n.split("+")[0], "k") for n in names]
    hatches = ["//" if n.endswith("+select") else "" for n in names]
    bars = ax.bar(range(len(names)), means, yerr=stds, capsize=4, color=colours,
                  edgecolor="black", linewidth=0.6, alpha=0.85)
    for b, h in zip(bars, hatches):
        b.set_hatch(h)
    for x, (m, s) in enumerate(zip(means, stds)):
        ax.text(x, m + s + 0.08, f"{m:.2f}", ha="center", va="bottom", fontsize=9)
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels(names, rotation=0, fontsize=9)
    ax.set_ylabel("steps until the goal is inferred")
    ax.set_ylim(0, max(m + s for m, s in zip(means, stds)) * 1.25)
    ax.set_title("average over the arrangement distribution of table 6.2 "
                 "(error bars: standard deviation)", fontsize=10)
    ax.grid(True, axis="y", alpha=0.3)
    if note:
        fig.text(0.5, 0.01, note, ha="center", fontsize=8, color="0.3")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path
