"""The one look of the reproduction's figures: point means with standard-error bars, and how a
figure is written."""
import matplotlib.pyplot as plt


def errorbar(ax, x, stats, y, label=None, y_scale=1.0):
    """Means of observable `y` (point_stats columns <y>_mean, <y>_se) against `x`, ± se; returns
    matplotlib's ErrorbarContainer (its .lines[0] is the line of the means)."""
    return ax.errorbar(x, y_scale * stats[f"{y}_mean"], yerr=y_scale * stats[f"{y}_se"], marker="o", ms=4,
                       capsize=3, lw=1, label=label)


def save(fig, out, name, dpi=130):
    if not fig.get_constrained_layout():  # a figure laid out by constraints (a shared colour bar) keeps it
        fig.tight_layout()
    fig.savefig(out / name, dpi=dpi)
    plt.close(fig)
