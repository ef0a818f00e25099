"""The paper's per-task figures (Fig. 4-18): reward curves, success-rate boxes, cumulative advice."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from qdp.analysis import METHOD_LABELS, mean_ci, moving_average, seed_matrix, success_rates  # noqa: E402


def _save(fig, path: Path) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    fig.savefig(tmp, dpi=120, bbox_inches="tight")
    plt.close(fig)
    tmp.replace(path)


def _expert_lines(ax, experts: dict | None) -> None:
    if not experts:
        return
    for name, style in (("expert", "-"), ("subexpert", "--")):
        if name in experts:
            label = "expert" if name == "expert" else "sub-optimal expert"
            ax.axhline(experts[name]["eval_mean"], color="grey", ls=style, lw=1, label=label)


def plot_reward(table: pd.DataFrame, task: str, path: Path, experts: dict | None = None, x: str = "episode",
                window: int = 10) -> None:
    """Moving-average raw training return vs episode (or env steps), mean and 95% band over seeds."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for method, part in table.groupby("method", sort=False):
        smoothed = part.sort_values("episode").copy()
        smoothed["smoothed"] = smoothed.groupby("seed")["return_raw"].transform(
            lambda s: moving_average(s.to_numpy(), window))
        if x == "episode":
            matrix = seed_matrix(smoothed, "smoothed")
        else:  # align seeds on a common step grid
            grid = pd.Index(sorted(smoothed["step"].unique()), name="step")
            matrix = pd.concat({s: g.set_index("step")["smoothed"].reindex(grid).ffill()
                                for s, g in smoothed.groupby("seed")}, axis=1)
        mean, lo, hi = mean_ci(matrix.to_numpy())
        line, = ax.plot(matrix.index, mean, label=METHOD_LABELS.get(method, method))
        ax.fill_between(matrix.index, lo, hi, color=line.get_color(), alpha=0.2)
    _expert_lines(ax, experts)
    ax.set_xlabel("training episode" if x == "episode" else "env steps")
    ax.set_ylabel(f"return ({window}-episode moving average)")
    ax.set_title(f"{task}: reward (mean, 95% CI over seeds)")
    ax.legend(fontsize=8)
    _save(fig, path)


def plot_success(table: pd.DataFrame, task: str, path: Path) -> None:
    """Box plot of per-seed success rates (fraction of training episodes above the threshold)."""
    rates = success_rates(table)
    methods = list(dict.fromkeys(table["method"]))
    fig, ax = plt.subplots(figsize=(5, 4))
    data = [rates.loc[rates["method"] == m, "success_rate"].to_numpy() for m in methods]
    ax.boxplot(data, tick_labels=[METHOD_LABELS.get(m, m) for m in methods])
    for i, values in enumerate(data, start=1):
        ax.scatter([i] * len(values), values, s=12, color="k", zorder=3)
    ax.set_ylabel("success rate over training episodes")
    ax.set_title(f"{task}: success rate per seed")
    _save(fig, path)


def plot_suggestions(table: pd.DataFrame, task: str, path: Path) -> None:
    """Cumulative advice vs training episode, mean and 95% band over seeds."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for method, part in table.groupby("method", sort=False):
        matrix = seed_matrix(part, "advice_cumulative").ffill()
        mean, lo, hi = mean_ci(matrix.to_numpy())
        line, = ax.plot(matrix.index, mean, label=METHOD_LABELS.get(method, method))
        ax.fill_between(matrix.index, lo, hi, color=line.get_color(), alpha=0.2)
    ax.set_xlabel("training episode")
    ax.set_ylabel("cumulative advice (steps advised)")
    ax.set_title(f"{task}: suggestions")
    ax.legend(fontsize=8)
    _save(fig, path)
