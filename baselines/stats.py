"""Honest statistics over seeds and episodes (Agarwal et al., NeurIPS 2021), with scipy only.

Scores here are per-episode tracking errors (RMS position error [m]: lower is better); a
learner contributes seeds × episodes scores per task (a scenario of the benchmark), a
deterministic law episodes only. What is computed:

* **IQM** — the interquartile mean, the mean of the middle 50 % of all scores
  (``scipy.stats.trim_mean(x, 0.25)``): robust to outlying runs, less noisy than the median.
* **Stratified bootstrap interval** — ``scipy.stats.bootstrap`` with one sample per task: each
  resample draws, within every task independently, as many scores as it has (with
  replacement), so every task keeps its weight; the statistic (the IQM of the pooled resample)
  gets a percentile interval (95 % by default; ``method="BCa"`` on request).
* **Probability of improvement** P(X better than Y) — per task the Mann–Whitney probability
  P(X < Y) + ½ P(X = Y) over all score pairs (``lower_is_better``; P(X > Y) + ½ P(X = Y)
  otherwise), averaged over the tasks; 0.5 for identical distributions. Its interval is the
  same stratified bootstrap, X's and Y's scores resampled independently within each task.
* **Performance profile** — the fraction of scores ≤ τ for each threshold τ [m] (for an error,
  the share of runs at least that good), drawn with linear axes by ``plot_performance_profiles``.

A learner is reported by these over all its seeds; the agent shipped for a robot is its median
seed (``baselines.jax_rl.train.median_seed``), never the best.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

Array = np.ndarray
Scores = Array | Sequence[float] | Mapping[str, Any]  # one array, or {task: array} (strata)
TRIM = 0.25  # the IQM trims 25 % at each end
CONFIDENCE = 0.95
RESAMPLES = 2000


@dataclasses.dataclass(frozen=True)
class Estimate:
    """A point estimate with its bootstrap interval and the number of scores behind it."""

    value: float
    low: float
    high: float
    count: int

    def __str__(self) -> str:
        return f"{self.value:.4g} [{self.low:.4g}, {self.high:.4g}] (n={self.count})"


def _strata(scores: Scores, name: str = "scores") -> list[Array]:
    """The scores as a list of 1-D float arrays, one per task; ValueError for an empty or non-finite one."""
    items = list(scores.values()) if isinstance(scores, Mapping) else [scores]
    strata = []
    for item in items:
        values = np.asarray(item, dtype=np.float64).ravel()
        if values.size == 0:
            raise ValueError(f"{name} must hold at least one score per task, got an empty task")
        if not np.all(np.isfinite(values)):
            raise ValueError(f"{name} must be finite, got {values[~np.isfinite(values)][:3].tolist()}")
        strata.append(values)
    if not strata:
        raise ValueError(f"{name} must hold at least one task")
    return strata


def iqm(scores: Scores) -> float:
    """The interquartile mean of all scores (every task pooled): ``trim_mean(x, 0.25)``."""
    trim_mean = _scipy_stats("trim_mean")

    return float(trim_mean(np.concatenate(_strata(scores)), TRIM))


def _check_confidence(confidence: float) -> None:
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}")


def iqm_interval(
    scores: Scores,
    confidence: float = CONFIDENCE,
    n_resamples: int = RESAMPLES,
    seed: int = 0,
    method: str = "percentile",
) -> Estimate:
    """The IQM with a stratified bootstrap interval (module docstring); ``scores`` one array or {task: array}.

    A task with one score only contributes it to every resample (it cannot vary)."""
    bootstrap, trim_mean = _scipy_stats("bootstrap", "trim_mean")

    _check_confidence(confidence)
    strata = _strata(scores)
    pooled = np.concatenate(strata)
    value = float(trim_mean(pooled, TRIM))
    if pooled.size < 2 or np.ptp(pooled) == 0.0:
        return Estimate(value, value, value, int(pooled.size))

    fixed = [s for s in strata if s.size < 2]  # scipy needs >= 2 observations per sample:
    varied = [s for s in strata if s.size >= 2]  # single scores are constants of every resample
    if not varied:
        return Estimate(value, value, value, int(pooled.size))

    def statistic(*samples: Array, axis: int = -1) -> Array:
        shape = samples[0].shape[:-1]
        constant = [np.broadcast_to(s, (*shape, s.size)) for s in fixed]
        return trim_mean(np.concatenate([*samples, *constant], axis=-1), TRIM, axis=-1)

    result = bootstrap(
        tuple(varied), statistic, n_resamples=n_resamples, confidence_level=confidence, method=method,
        vectorized=True, random_state=np.random.default_rng(seed), batch=max(1, 2_000_000 // pooled.size),
    )  # fmt: skip
    low, high = result.confidence_interval
    return Estimate(value, float(low), float(high), int(pooled.size))


def _improvement(x: Array, y: Array, lower_is_better: bool) -> Array:
    """P(X better than Y) + ½ P(X = Y) over all pairs, along the last axis of x (…, n) and y (…, m)."""
    a, b = x[..., :, None], y[..., None, :]
    better = (a < b) if lower_is_better else (a > b)
    return better.mean(axis=(-2, -1)) + 0.5 * (a == b).mean(axis=(-2, -1))


def probability_of_improvement(x: Scores, y: Scores, lower_is_better: bool = True) -> float:
    """P(X better than Y): the Mann–Whitney probability per task, averaged over tasks (module docstring).

    ``x`` and ``y`` are one array each or {task: array} with the same tasks."""
    xs, ys = _paired_strata(x, y)
    return float(np.mean([_improvement(a, b, lower_is_better) for a, b in zip(xs, ys, strict=True)]))


def _paired_strata(x: Scores, y: Scores) -> tuple[list[Array], list[Array]]:
    if isinstance(x, Mapping) != isinstance(y, Mapping):
        raise ValueError("x and y must both be arrays or both be {task: array} mappings")
    if isinstance(x, Mapping) and set(x) != set(y):
        raise ValueError(f"x and y must have the same tasks, got {sorted(x)} and {sorted(y)}")
    if isinstance(x, Mapping):
        keys = sorted(x)
        return _strata({k: x[k] for k in keys}, "x"), _strata({k: y[k] for k in keys}, "y")
    return _strata(x, "x"), _strata(y, "y")


def improvement_interval(
    x: Scores,
    y: Scores,
    lower_is_better: bool = True,
    confidence: float = CONFIDENCE,
    n_resamples: int = RESAMPLES,
    seed: int = 0,
) -> Estimate:
    """``probability_of_improvement`` with a stratified bootstrap interval (X and Y resampled within each task).

    A task's sample of one score (e.g. a deterministic law's one episode of that task) is a constant of every
    resample, as in ``iqm_interval``; if no sample has two scores the interval is the point."""
    bootstrap = _scipy_stats("bootstrap")

    _check_confidence(confidence)
    xs, ys = _paired_strata(x, y)
    value = probability_of_improvement(x, y, lower_is_better)
    samples = [*xs, *ys]
    varied = [i for i, s in enumerate(samples) if s.size >= 2]  # scipy needs >= 2 observations per sample
    if not varied:
        return Estimate(value, value, value, int(sum(a.size for a in xs)))
    k = len(xs)

    def statistic(*drawn: Array, axis: int = -1) -> Array:
        shape = drawn[0].shape[:-1]
        full = [np.broadcast_to(s, (*shape, s.size)) for s in samples]
        for i, d in zip(varied, drawn, strict=True):
            full[i] = d
        return np.mean([_improvement(full[i], full[k + i], lower_is_better) for i in range(k)], axis=0)

    largest = max(a.size * b.size for a, b in zip(xs, ys, strict=True))
    result = bootstrap(
        tuple(samples[i] for i in varied), statistic, n_resamples=n_resamples, confidence_level=confidence,
        method="percentile", vectorized=True, random_state=np.random.default_rng(seed),
        batch=max(1, 4_000_000 // (largest * k)),
    )  # fmt: skip
    low, high = result.confidence_interval
    return Estimate(value, float(low), float(high), int(sum(a.size for a in xs)))


def performance_profile(scores: Scores, thresholds: Sequence[float] | Array) -> Array:
    """For each threshold τ, the fraction of all scores ≤ τ (a score being an error: the share at least that good)."""
    pooled = np.sort(np.concatenate(_strata(scores)))
    taus = np.asarray(thresholds, dtype=np.float64)
    return np.searchsorted(pooled, taus, side="right") / pooled.size


def plot_performance_profiles(
    profiles: Mapping[str, Scores],
    path: str | Path,
    thresholds: Sequence[float] | Array | None = None,
    xlabel: str = "RMS position error τ [m]",
    title: str = "Performance profiles",
) -> Path:
    """Write a figure of ``performance_profile`` of each entry of ``profiles`` ({label: scores}).

    Linear axes; y is the fraction of runs (seeds × episodes, or episodes for a law) with score ≤ τ;
    the legend sits to the right of the axes, off the data. ``thresholds`` default: 200 points from 0
    to the largest score."""
    from gymnasium.error import DependencyNotInstalled

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise DependencyNotInstalled('the figure needs matplotlib: pip install "mobile-envs[plot]"') from None
    if not profiles:
        raise ValueError("profiles must hold at least one entry")
    largest = max(float(np.max(np.concatenate(_strata(s, label)))) for label, s in profiles.items())
    taus = np.linspace(0.0, largest * 1.02 or 1.0, 200) if thresholds is None else np.asarray(thresholds, float)
    figure, axes = plt.subplots(figsize=(7.5, 4.0))
    for label, scores in profiles.items():
        count = sum(s.size for s in _strata(scores, label))
        axes.step(taus, performance_profile(scores, taus), where="post", label=f"{label} (n={count})")
    axes.set_xlabel(xlabel)
    axes.set_ylabel("fraction of runs with score ≤ τ")
    axes.set_ylim(0.0, 1.02)
    axes.set_xlim(taus[0], taus[-1])
    axes.grid(alpha=0.3)
    axes.set_title(title)
    axes.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, frameon=False)
    figure.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(figure)
    return path


def summarize(
    scores: Mapping[str, Scores], baseline_names: Sequence[str] = (), seed: int = 0, n_resamples: int = RESAMPLES
) -> dict[str, Any]:
    """{method: {"iqm": Estimate, "improvement": {other: Estimate}}}: each method's IQM and interval, and
    its probability of improvement over each name in ``baseline_names`` (the laws) other than itself."""
    out: dict[str, Any] = {}
    for name, values in scores.items():
        out[name] = {"iqm": iqm_interval(values, seed=seed, n_resamples=n_resamples), "improvement": {}}
        for other in baseline_names:
            if other != name:
                estimate = improvement_interval(values, scores[other], seed=seed, n_resamples=n_resamples)
                out[name]["improvement"][other] = estimate
    return out


def _scipy_stats(*names: str) -> Any:
    """``scipy.stats``' functions ``names`` (one, or a tuple), or DependencyNotInstalled with the pip command."""
    try:
        import scipy.stats
    except ImportError as error:
        from gymnasium.error import DependencyNotInstalled

        raise DependencyNotInstalled('the statistics need scipy: pip install "mobile-envs[rl]"') from error
    found = tuple(getattr(scipy.stats, name) for name in names)
    return found[0] if len(found) == 1 else found
