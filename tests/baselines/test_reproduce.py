"""`mobile-envs reproduce`: the table's form, an analytic check of one claim, and the full run (slow)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baselines import reproduce
from baselines.cli import main


def test_lyapunov_steady_error_under_model_error_matches_the_simulation():
    """The linearised steady state of the (2,0) Lyapunov law against a 40 s run with ±10 % model error."""
    for error in (0.1, -0.1):
        episode = reproduce.episode("diff_drive", "lyapunov", seconds=40.0, model_error=error)
        last = episode.time >= 30.0
        simulated = np.linalg.norm(episode.position_error[last], axis=1)
        assert simulated.std() < 1e-4  # constant in the robot frame: a circle of fixed radius in the world
        assert simulated.mean() == pytest.approx(reproduce.lyapunov_steady_error(error), rel=0.05)


def test_static_heading_error_is_asin_d_over_r():
    episode = reproduce.episode("diff_drive", "static")
    assert reproduce.steady_heading(episode) == pytest.approx(math.asin(0.15 / 2.0), abs=1e-3)


def test_render_gives_one_row_per_claim():
    claims = [
        reproduce.Claim("(2,0)", "static", "a claim", "1 m", "1.01 m", True),
        reproduce.Claim("(1,1)", "lyapunov", "another", "2 s", "3 s", False, "because"),
    ]
    lines = reproduce.render(claims).splitlines()
    assert lines[0].startswith("| robot | law | claim | report | measured here | verdict | why |")
    assert lines[2] == "| (2,0) | static | a claim | 1 m | 1.01 m | holds |  |"
    assert lines[3] == "| (1,1) | lyapunov | another | 2 s | 3 s | does not hold | because |"


@pytest.mark.slow
def test_full_reproduction_writes_the_table(tmp_path):
    out = tmp_path / "reproduction.md"
    assert main(["reproduce", "--out", str(out)]) == 0
    text = out.read_text()
    assert text.count("\n| (2,0) |") >= 10 and text.count("\n| (1,1) |") >= 8
    assert "K_p dt < 2" in text  # the solver-dependent claims say so


def test_a_motor_lag_makes_the_static_law_coast_past_the_stop_and_come_back():
    """τ = 0: P' stops on the point; τ = 0.05 s: it passes it by less than V^d τ (the coasting distance), more
    with half the gain, and returns onto it."""
    measured = {}
    for tau, gain in ((0.0, 10.0), (0.05, 10.0), (0.05, 5.0)):
        ep = reproduce.episode("diff_drive", "static", gains={"kp": gain}, trajectory="seed-stop",
                               motor_time_constant=tau)  # fmt: skip
        measured[(tau, gain)] = reproduce.stop_overshoot(ep)
    assert measured[(0.0, 10.0)][0] < 1e-6
    past, short, final = measured[(0.05, 10.0)]
    assert 0.5 * 0.05 < past < 1.0 * 0.05 and short < 1e-3 and final < 1e-6  # V^d = 1 m/s
    assert measured[(0.05, 5.0)][0] > past * 1.05


def test_the_lag_rows_give_a_verdict_per_time_constant():
    claims = reproduce.lagged_stop_claims("diff_drive", 10.0)
    assert len(claims) == len(reproduce.LAG_TIME_CONSTANTS) + 1
    assert all(c.holds for c in claims[:-1])  # measured: 0.016 … 0.091 m past the point, more at K_p = 5
    assert not claims[-1].holds and "returns" in claims[-1].why


def test_out_as_a_folder_is_refused_before_measuring(tmp_path, capsys):
    """``reproduce --out DIR``: one line and exit 2 at once, not after the whole reproduction."""
    import time

    from baselines.cli import main

    start = time.perf_counter()
    assert main(["reproduce", "--out", str(tmp_path)]) == 2
    assert time.perf_counter() - start < 5.0
    message = capsys.readouterr().err.strip()
    assert len(message.splitlines()) == 1 and "--out" in message and "folder" in message
