"""baselines.stats against known answers: hand-computed IQMs and improvement probabilities, uniform samples,
the stratification of the bootstrap, performance profiles."""

from __future__ import annotations

import numpy as np
import pytest

from baselines import stats


def test_iqm_of_one_to_eight_is_the_mean_of_the_middle_four():
    assert stats.iqm(np.arange(1, 9)) == pytest.approx(4.5)  # (3 + 4 + 5 + 6) / 4


def test_iqm_pools_the_tasks():
    assert stats.iqm({"a": [1, 2, 3, 4], "b": [5, 6, 7, 8]}) == pytest.approx(4.5)


def test_iqm_of_a_uniform_sample_is_its_midpoint():
    sample = np.random.default_rng(0).uniform(2.0, 4.0, 200_000)
    # IQM of U(a, b) = (a + b) / 2; the sample's standard error is ~ 0.5 (b - a) / sqrt(12 n) ~ 1e-3
    assert stats.iqm(sample) == pytest.approx(3.0, abs=5e-3)


def test_iqm_ignores_outlying_runs():
    assert stats.iqm([1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1e6]) == pytest.approx(1.0)


def test_interval_covers_the_true_iqm_and_shrinks_with_more_scores():
    rng = np.random.default_rng(1)
    small = stats.iqm_interval(rng.uniform(0, 1, 40), n_resamples=1000)
    large = stats.iqm_interval(rng.uniform(0, 1, 4000), n_resamples=1000)
    assert small.low < 0.5 < small.high and large.low < 0.5 < large.high
    assert large.high - large.low < 0.3 * (small.high - small.low)  # width ~ 1/sqrt(n): 10x narrower
    assert small.count == 40


def test_the_bootstrap_is_stratified_by_task():
    # Task a is all 0, task b all 1 (n each): every stratified resample holds n zeros and n ones, so its
    # IQM is 0.5 exactly; an unstratified resample would vary.
    estimate = stats.iqm_interval({"a": np.zeros(10), "b": np.ones(10)}, n_resamples=500)
    assert (estimate.value, estimate.low, estimate.high) == pytest.approx((0.5, 0.5, 0.5))


def test_a_constant_law_has_a_zero_width_interval():
    estimate = stats.iqm_interval(np.full(5, 0.02))
    assert (estimate.value, estimate.low, estimate.high) == (0.02, 0.02, 0.02)


def test_probability_of_improvement_hand_computed():
    # higher is better: pairs of x = [2, 3] against y = [1, 2, 4]: 2>1, 2=2, 2<4, 3>1, 3>2, 3<4 -> (3 + 0.5) / 6
    assert stats.probability_of_improvement([2, 3], [1, 2, 4], lower_is_better=False) == pytest.approx(3.5 / 6)
    # lower is better (errors): the complement, (2 + 0.5) / 6
    assert stats.probability_of_improvement([2, 3], [1, 2, 4]) == pytest.approx(2.5 / 6)


def test_probability_of_improvement_is_one_half_for_identical_distributions():
    x = np.random.default_rng(2).normal(size=50)
    assert stats.probability_of_improvement(x, x) == pytest.approx(0.5)
    estimate = stats.improvement_interval(x, x.copy(), n_resamples=500)
    assert estimate.low < 0.5 < estimate.high


def test_probability_of_improvement_averages_over_tasks():
    # task a: x always better (1), task b: x always worse (0) -> 0.5
    x, y = {"a": [0.1, 0.2], "b": [0.9, 1.0]}, {"a": [0.5, 0.6], "b": [0.3, 0.4]}
    assert stats.probability_of_improvement(x, y) == pytest.approx(0.5)
    assert stats.improvement_interval(x, y, n_resamples=300).low == pytest.approx(0.5)  # no resample can change it


def test_a_clearly_better_method_has_an_interval_near_one():
    rng = np.random.default_rng(3)
    estimate = stats.improvement_interval(rng.normal(0.0, 0.1, 60), rng.normal(1.0, 0.1, 60), n_resamples=500)
    assert estimate.value == pytest.approx(1.0) and estimate.low > 0.99


def test_performance_profile_counts_scores_at_most_tau():
    scores = [0.1, 0.2, 0.3, 0.4]
    assert stats.performance_profile(scores, [0.0, 0.1, 0.25, 0.4, 1.0]).tolist() == [0.0, 0.25, 0.5, 1.0, 1.0]


def test_bad_scores_are_refused():
    with pytest.raises(ValueError, match="finite"):
        stats.iqm([0.1, float("nan")])
    with pytest.raises(ValueError, match="empty"):
        stats.iqm({"a": []})
    with pytest.raises(ValueError, match="same tasks"):
        stats.probability_of_improvement({"a": [1]}, {"b": [1]})
    with pytest.raises(ValueError, match="confidence"):
        stats.iqm_interval([1, 2, 3], confidence=95)


def test_performance_profile_figure(tmp_path):
    pytest.importorskip("matplotlib")
    rng = np.random.default_rng(4)
    path = stats.plot_performance_profiles(
        {"ppo-jax (8 seeds)": {"circle": rng.uniform(0.01, 0.05, (8, 4))}, "lyapunov": rng.uniform(0.02, 0.03, 4)},
        tmp_path / "profiles.png",
    )
    assert path.stat().st_size > 1000


def test_summarize_reports_iqm_and_improvement_over_each_law():
    rng = np.random.default_rng(5)
    scores = {"agent": rng.uniform(0, 1, 20), "law": rng.uniform(0.5, 1.5, 10)}
    out = stats.summarize(scores, ["law"], n_resamples=300)
    assert set(out["agent"]["improvement"]) == {"law"} and out["law"]["improvement"] == {}
    assert out["agent"]["improvement"]["law"].value > 0.5
