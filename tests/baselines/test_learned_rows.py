"""The benchmark's rows over training seeds (ppo-jax, sac-jax): the seed-set policy, the statistics, the shipping
tool."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import mobile_envs  # noqa: F401
from baselines import benchmark, stats
from baselines.jax_policy import (
    JaxPolicy,
    SeedSetPolicy,
    load_jax_policy,
    load_seed_set,
    observation_kwargs,
    read_policy,
    save_policy,
    shipped_seed_paths,
)
from baselines.scenarios import QUICK_SUITE, SEED
from mobile_envs.metrics import episode_metrics
from mobile_envs.rollout import rollout

ROOT = Path(__file__).resolve().parents[2]
ROBOT = "diff_drive"  # the robot with shipped ppo-jax seeds (baselines/pretrained/ppo-jax_diff_drive/)
SHIPPED = shipped_seed_paths("ppo-jax", ROBOT)
needs_seeds = pytest.mark.skipif(len(SHIPPED) < 2, reason="no ppo-jax seeds shipped for diff_drive")


def _env(num_envs=None):
    options = observation_kwargs(SHIPPED[0])
    if num_envs is None:
        return gym.make("mobile_envs/DiffDrive-v0", **options)
    return gym.make_vec("mobile_envs/DiffDrive-v0", num_envs=num_envs, vectorization_mode="vector_entry_point",
                        **options)  # fmt: skip


@needs_seeds
def test_the_seed_set_acts_as_each_seed_bit_for_bit():
    """Seed k's rows of the batch get exactly what seed k's own JaxPolicy.predict gives on those rows (the stacked
    matmuls against each seed's own 2-D ones), for one row per seed up to the benchmark's sizes."""
    env = _env(1)
    seed_set = load_seed_set("ppo-jax", env)
    assert seed_set.stacked is not None  # the shipped seeds share one architecture: the batched path runs
    assert seed_set.seeds == sorted(int(p.stem.split("_")[1]) for p in SHIPPED)
    assert seed_set.row_blocks == len(SHIPPED) and seed_set.median_seed in seed_set.seeds
    own_policies = [load_jax_policy(path, env) for path in SHIPPED]
    observation, _ = env.reset(seed=SEED)
    rng = np.random.default_rng(0)
    for rows in (1, 2, 5, 25, 200):
        batch = observation + rng.normal(0.0, 0.5, (rows * len(SHIPPED), observation.size))  # varied inputs
        actions, state = seed_set.predict(batch, state="s")
        assert state == "s" and actions.shape == (rows * len(SHIPPED), 2) and actions.dtype == np.float32
        for k, own in enumerate(own_policies):
            expected, _ = own.predict(batch[k * rows : (k + 1) * rows])
            assert np.array_equal(actions[k * rows : (k + 1) * rows], expected), (rows, SHIPPED[k].name)
        assert not np.array_equal(actions[:rows], actions[rows : 2 * rows])  # the seeds do differ
    with pytest.raises(ValueError, match="multiple of"):
        seed_set.predict(batch[:-1])


def test_a_seed_set_of_sac_policies_squashes_like_each_seed():
    rng = np.random.default_rng(1)
    meta = {"algo": "sac", "robot": ROBOT, "action_scale": [60.0, 60.0], "activation": "relu", "squash": True}
    policies = [JaxPolicy({"w0": rng.normal(size=(12, 8)), "b0": rng.normal(size=8), "w1": rng.normal(size=(8, 4)),
                           "b1": rng.normal(size=4)}, meta) for _ in range(3)]  # fmt: skip
    seed_set = SeedSetPolicy(policies, [3, 4, 5], median_seed=4)
    batch = rng.normal(size=(6, 12))
    actions, _ = seed_set.predict(batch)
    assert seed_set.stacked is not None
    for k, policy in enumerate(policies):
        assert np.array_equal(actions[2 * k : 2 * k + 2], policy.predict(batch[2 * k : 2 * k + 2])[0])
    other = JaxPolicy(
        {
            "w0": rng.normal(size=(12, 5)),
            "b0": rng.normal(size=5),
            "w1": rng.normal(size=(5, 4)),
            "b1": rng.normal(size=4),
        },
        meta,
    )  # another hidden width: the loop over the seeds
    mixed = SeedSetPolicy([*policies[:2], other], [3, 4, 5])
    assert mixed.stacked is None
    assert np.array_equal(mixed.predict(batch)[0][4:], other.predict(batch[4:])[0])
    with pytest.raises(ValueError, match="median_seed"):
        SeedSetPolicy(policies, [3, 4, 5], median_seed=9)


def _learned_row(scenario, values, controller="ppo-jax"):
    """A benchmark row over seeds: ``values`` (seeds, episodes) of the RMS position error, seed-major."""
    values = np.asarray(values, dtype=np.float64)
    seeds, count = values.shape
    per_episode = [{"rms_position_error": float(v), "rms_heading_error": 0.1, "training_seed": k}
                   for k in range(seeds) for v in values[k]]  # fmt: skip
    row = {"robot": ROBOT, "scenario": scenario, "controller": controller, "episodes": count,
           "rms_position_error": float(values.mean()), "rms_heading_error": 0.1,
           "per_episode": per_episode}  # fmt: skip
    return {**row, **benchmark.learned_statistics(per_episode, list(range(seeds)), count)}


def _law_row(scenario, values, controller="lyapunov"):
    per_episode = [{"rms_position_error": float(v), "rms_heading_error": 0.2} for v in values]
    return {"robot": ROBOT, "scenario": scenario, "controller": controller, "episodes": len(values),
            "rms_position_error": float(np.mean(values)), "rms_heading_error": 0.2,
            "per_episode": per_episode}  # fmt: skip


def test_a_learned_cell_is_the_iqm_and_interval_of_stats():
    """Eight seeds, one episode: the IQM of 1 … 8 is the mean of the middle four, 4.5; the cell shows it with the
    interval ``stats.iqm_interval`` gives (the episodes the strata), and it is ranked by it."""
    values = np.arange(1.0, 9.0)[:, None] / 100.0  # [m]
    row = _learned_row("seed-circle", values)
    assert row["rms_position_error_iqm"] == pytest.approx(0.045, abs=1e-15)
    expected = stats.iqm_interval({"episode 0": values[:, 0]})
    assert (row["rms_position_error_low"], row["rms_position_error_high"]) == (expected.low, expected.high)
    assert 0.01 < expected.low < 0.045 < expected.high < 0.08
    assert row["per_seed"]["rms_position_error"]["7"] == 0.08
    table = benchmark.render_leaderboard([row, _law_row("seed-circle", [0.046])])
    text = f"{0.045:.4f} [{expected.low:.4f}, {expected.high:.4f}]"
    assert f"| ppo-jax | **{text}** |" in table  # IQM 0.0450 < the law's 0.0460: the bold best
    assert "| lyapunov | 0.0460 |" in table
    assert "8 seeds" in table and "IQM" in table


def test_the_probability_of_improvement_on_a_known_case():
    """Four seeds, two episodes. Episode 0 (law 0.2): two seeds at 0.1 beat it, two at 0.3 do not: 1/2. Episode 1
    (law 0.5): 0.4, 0.4 better, 0.5 a tie (½), 0.6 worse: 2.5/4. P = (0.5 + 0.625) / 2 = 0.5625."""
    learned = _learned_row("random", [[0.1, 0.4], [0.3, 0.4], [0.1, 0.6], [0.3, 0.5]])
    law = _law_row("random", [0.2, 0.5])
    worse = _law_row("random", [0.9, 0.9], controller="static")  # not the best law: not compared
    (item,) = benchmark.improvements([learned, law, worse])
    assert item["best_law"] == "lyapunov" and item["probability"] == pytest.approx(0.5625, abs=1e-15)
    assert 0.0 <= item["low"] <= 0.5625 <= item["high"] <= 1.0 and item["high"] > item["low"]
    assert stats.probability_of_improvement({0: [0.1, 0.3, 0.1, 0.3], 1: [0.4, 0.4, 0.6, 0.5]},
                                            {0: [0.2], 1: [0.5]}) == pytest.approx(0.5625)  # fmt: skip
    table = benchmark.render_leaderboard([law, worse, learned])
    assert f"| random | lyapunov 0.3500 | 0.56 [{item['low']:.2f}, {item['high']:.2f}] |" in table
    flagged = {**law, "wrong_way": True}  # a wrong-way row is never the best law
    assert benchmark.improvements([learned, flagged, worse])[0]["best_law"] == "static"


def test_without_shipped_seeds_the_learned_rows_say_why():
    reason = benchmark.why_not_row("tricycle", "sac-jax")
    if benchmark.drives("tricycle", "sac-jax"):
        pytest.skip("sac-jax seeds are shipped for the tricycle")
    assert "no shipped sac-jax seeds" in reason and "tools/ship_jax_run.py" in reason
    assert benchmark.row_width("tricycle", "static") == 1
    assert benchmark.CONTROLLERS.index("ppo-jax") == benchmark.CONTROLLERS.index("ppo") + 1


@needs_seeds
def test_a_run_with_the_learned_row_writes_its_statistics_figure_and_tables(tmp_path):
    """A small benchmark with ppo-jax through the command's code: every seed on the same episodes; a seed's
    episode is the one its own policy gives alone in its own env; the tables, the JSON and the figure."""
    from matplotlib.image import imread

    suite = tuple(s for s in QUICK_SUITE if s.name in ("seed-circle", "seed-circle+10%", "random"))
    seconds = 1.0
    result = benchmark.run_benchmark(episodes=2, suite=suite, controllers=["static", "lyapunov", "ppo-jax"],
                                     robots=(ROBOT,), episode_seconds=seconds)  # fmt: skip
    assert not result["failures"]
    paths = benchmark.write_outputs(result, tmp_path, figures=True)
    assert tmp_path / "figures" / "performance_profile.png" in paths
    rows = json.loads((tmp_path / "metrics.json").read_text())["rows"]
    mine = {r["scenario"]: r for r in rows if r["controller"] == "ppo-jax"}
    seeds = [int(p.stem.split("_")[1]) for p in SHIPPED]
    assert mine["random"]["training_seeds"] == seeds and len(mine["random"]["per_episode"]) == 2 * len(seeds)
    assert [m["training_seed"] for m in mine["random"]["per_episode"]] == [s for s in seeds for _ in range(2)]
    # seed k on episode j: its own policy alone in a single env, the same seed SEED + j
    k = len(seeds) // 2
    item = next(s for s in suite if s.name == "random")
    env = gym.make("mobile_envs/DiffDrive-v0", **item.kwargs_for(ROBOT, seconds), **observation_kwargs(SHIPPED[k]))
    alone = rollout(env, load_jax_policy(SHIPPED[k], env), episodes=2, seed=SEED)
    for j in range(2):
        expected = episode_metrics(alone[j])["rms_position_error"]
        assert mine["random"]["per_episode"][2 * k + j]["rms_position_error"] == pytest.approx(expected, rel=1e-9)
    values = np.array([m["rms_position_error"] for m in mine["random"]["per_episode"]]).reshape(len(seeds), 2)
    assert mine["random"]["rms_position_error_iqm"] == pytest.approx(stats.iqm(values.ravel()), rel=1e-12)
    assert mine["random"]["rms_position_error"] == pytest.approx(values.mean(), rel=1e-12)
    header = (tmp_path / "metrics.csv").read_text().splitlines()[0].split(",")
    assert {"rms_position_error", "rms_position_error_iqm", "rms_position_error_low", "rms_position_error_high",
            "seeds"} <= set(header) and "per_seed" not in header  # fmt: skip
    board = (tmp_path / "leaderboard.md").read_text()
    low, high = mine["random"]["rms_position_error_low"], mine["random"]["rms_position_error_high"]
    assert f"{mine['random']['rms_position_error_iqm']:.4f} [{low:.4f}, {high:.4f}]" in board
    assert "probability of improvement over the best law" in board
    found = json.loads((tmp_path / "metrics.json").read_text())["improvement"]
    assert {f["scenario"] for f in found} == {s.name for s in suite}
    image = imread(tmp_path / "figures" / "performance_profile.png")
    from baselines.figures import profile_figure_size

    assert image.shape[:2] == (round(100 * profile_figure_size(1)[1]), 1000)
    pixels = image[::2, ::2, :3].reshape(-1, 3)
    assert pixels.std() > 0.05 and (pixels.min(axis=1) < 0.5).mean() > 0.005


@needs_seeds
def test_grouped_scenarios_give_each_seed_the_episodes_it_gives_alone():
    """The seed-major blocks in a group of scenarios (model error and plant as rows) against each scenario alone."""
    from baselines.scenarios import scenario

    items = [scenario(name) for name in ("seed-circle", "seed-circle+10%", "plant-10%")]
    labels = ("static", "ppo-jax")
    (group,) = benchmark.scenario_groups(ROBOT, items, 2, labels, 0.5)
    grouped = benchmark._run_group((ROBOT, 2, group, labels, 0.5))[0]
    alone = [row for item in items for row in benchmark._run_scenario((ROBOT, 2, item, labels, 0.5))[0]]

    def _per_episode(rows):  # NaN (an undefined metric) as "nan", so that == compares it too
        return {(r["scenario"], r["controller"]): [{k: "nan" if v != v else v for k, v in m.items()}
                for m in r["per_episode"]] for r in rows}  # fmt: skip

    assert _per_episode(grouped) == _per_episode(alone)
    assert len(grouped) == 6 and all(
        len(r["per_episode"]) == len(SHIPPED) for r in grouped if r["controller"] != "static"
    )


# -- the shipping tool ---------------------------------------------------------------------------
def _ship_module():
    spec = importlib.util.spec_from_file_location("ship_jax_run", ROOT / "tools" / "ship_jax_run.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _fake_run(folder: Path, seeds=(0, 1, 2), errors=(0.03, 0.01, 0.02), summary=True) -> Path:
    rng = np.random.default_rng(0)
    meta = {"algo": "ppo", "env_id": "mobile_envs/DiffDrive-v0", "robot": ROBOT, "action_scale": [60.0, 60.0],
            "observation_options": {"previous_action": False, "reference_preview": False}}  # fmt: skip
    for seed in seeds:
        arrays = {"w0": rng.normal(size=(12, 4)), "b0": rng.normal(size=4), "w1": rng.normal(size=(4, 2)),
                  "b1": rng.normal(size=2), "log_std": np.zeros(2)}  # fmt: skip
        save_policy(folder / "policies" / f"seed_{seed}.npz", arrays, {**meta, "seed": seed})
    (folder / "run.json").write_text(json.dumps({"algo": "ppo", "env_id": meta["env_id"], "timesteps": 4096}))
    if summary:
        rows = [{"seed": s, "rms_position_error": e} for s, e in zip(seeds, errors, strict=True)]
        median = sorted(rows, key=lambda r: r["rms_position_error"])[(len(rows) - 1) // 2]
        (folder / "summary.json").write_text(json.dumps({"algo": "ppo", "env_id": meta["env_id"], "seeds": list(seeds),
            "timesteps_per_seed": 4096, "seed_circle": rows, "median_seed": median}))  # fmt: skip
    return folder


def test_the_shipping_tool_copies_every_seed_and_the_median(tmp_path):
    ship = _ship_module()
    run = _fake_run(tmp_path / "run")
    dest = tmp_path / "pretrained"
    (dest / "ppo-jax_diff_drive").mkdir(parents=True)
    (dest / "ppo-jax_diff_drive" / "seed_9.npz").write_bytes(b"an older run's seed")
    assert ship.main([str(run), "--dest", str(dest)]) == 0
    folder = dest / "ppo-jax_diff_drive"
    assert sorted(p.name for p in folder.glob("*.npz")) == ["seed_0.npz", "seed_1.npz", "seed_2.npz"]
    for seed in (0, 1, 2):
        assert (folder / f"seed_{seed}.npz").read_bytes() == (run / "policies" / f"seed_{seed}.npz").read_bytes()
    # the median of 0.03, 0.01, 0.02 is seed 2 (0.02), not the best (seed 1)
    assert (dest / "ppo-jax_diff_drive.npz").read_bytes() == (run / "policies" / "seed_2.npz").read_bytes()
    record = json.loads((folder / "record.json").read_text())
    assert record["median_seed"] == 2 and record["seeds"] == [0, 1, 2] and record["timesteps_per_seed"] == 4096
    assert record["seed_circle_rms_position_error_m"] == {"0": 0.03, "1": 0.01, "2": 0.02}
    assert "--algo ppo --seeds 3" in record["command"]
    assert read_policy(dest / "ppo-jax_diff_drive.npz")[1]["seed"] == 2


def test_the_shipping_tool_refuses_an_unfinished_run(tmp_path, capsys):
    ship = _ship_module()
    run = _fake_run(tmp_path / "run", summary=False)
    assert ship.main([str(run), "--dest", str(tmp_path / "pretrained")]) == 1
    assert "not a finished run" in capsys.readouterr().err
    assert not (tmp_path / "pretrained").exists()
    with pytest.raises(ValueError, match=r"summary\.json"):
        ship.ship(run, tmp_path / "pretrained")


def test_a_robustness_point_of_a_learned_row_keeps_its_iqm_and_the_target_compares_with_laws_only():
    from baselines import robustness

    learned = _learned_row("random", [[0.01, 0.02], [0.03, 0.04], [0.02, 0.02]])
    for m in learned["per_episode"]:
        m.update(terminated=0.0, reverse_fraction=0.0, wrong_way=False)
    law = [{"rms_position_error": v, "rms_heading_error": 0.1, "terminated": 0.0, "reverse_fraction": 0.0,
            "wrong_way": False} for v in (0.05, 0.06)]  # fmt: skip
    rows = [robustness.point_row(robustness.Block(ROBOT, "plant_scale", 0.0, "ppo-jax"), learned["per_episode"],
                                 learned),
            robustness.point_row(robustness.Block(ROBOT, "plant_scale", 0.0, "lyapunov"), law, None),
            robustness.point_row(robustness.Block(ROBOT, "plant_scale", 0.0, "ppo"), law, None)]  # fmt: skip
    mine = rows[0]
    assert mine["rms_position_error_iqm"] == learned["rms_position_error_iqm"] and mine["seeds"] == 3
    assert [m["training_seed"] for m in mine["per_episode"]] == [0, 0, 1, 1, 2, 2]
    assert mine["cvar_rms_position_error"] == pytest.approx(np.mean([0.04, 0.03, 0.02]))  # worst half of six
    table = robustness.render_tables(rows)
    cell = f"{mine['rms_position_error_iqm']:.4f} [{mine['rms_position_error_low']:.4f}, " \
           f"{mine['rms_position_error_high']:.4f}]"  # fmt: skip
    assert cell in table and "IQM over seeds × episodes" in table
    (check,) = robustness.target_check(rows)
    assert check["best_controller"] == "lyapunov"  # ppo-jax's lower CVaR is not a law's


def test_the_readme_table_shows_the_learned_rows_with_their_intervals():
    spec = importlib.util.spec_from_file_location("readme_table", ROOT / "tools" / "readme_table.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    learned = _learned_row("seed-circle", [[0.01], [0.02], [0.03], [0.04]])
    law = {**_law_row("seed-circle", [0.005], controller="mpc"), "terminated": 0.0}
    ppo = {**_law_row("seed-circle", [0.03], controller="ppo"), "terminated": 0.0}
    metrics = {
        "rows": [law, ppo, {**learned, "terminated": 0.0}],
        "improvement": benchmark.improvements([law, learned]),
    }
    table = tool.headline_table(metrics)
    assert "mpc 0.0050 / 0.0300" in table  # the rows over seeds are never the "best law"
    cell = f"{learned['rms_position_error_iqm']:.4f} [{learned['rms_position_error_low']:.4f}, " \
           f"{learned['rms_position_error_high']:.4f}]; 0.00 vs mpc"  # fmt: skip
    assert f"| ppo-jax (4) | {cell} |" in table
    assert tool.learned_table({"rows": [law, ppo]}) == ""  # no rows over seeds: the README's table is unchanged


@needs_seeds
def test_the_shipped_median_seed_evaluates_to_its_training_record():
    """``evaluate`` with ``ppo-jax`` loads the shipped median seed with its observation options; its 20 s nominal
    seed-circle error is the one the training run measured for that seed (record.json, 6 digits)."""
    from baselines.evaluate import evaluate
    from baselines.jax_policy import shipped_record

    record = shipped_record("ppo-jax", ROBOT)
    _, metrics = evaluate("mobile_envs/DiffDrive-v0", "ppo-jax", episodes=1, seed=0, trajectory="seed-circle")
    expected = record["seed_circle_rms_position_error_m"][str(record["median_seed"])]
    assert metrics[0]["rms_position_error"] == pytest.approx(expected, abs=1e-6)
    with pytest.raises(ValueError, match="no gains"):
        evaluate("mobile_envs/DiffDrive-v0", "ppo-jax", episodes=1, gains="tuned", episode_seconds=0.1)
