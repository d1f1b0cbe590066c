"""What each registered env is, in Gymnasium's order, written from the robot's protocol (no per-robot text).

``describe(robot)`` returns the documentation of the env of a robot name: Description,
Action Space (a table), Observation Space (a table), Rewards, Starting State, Episode End,
Arguments, Version History, in the order of Gymnasium's own envs. It reads the robot
(its actions, limits, measured entries, wheel table and integrators) and the task's
defaults, so a robot added to the registry is documented the day it is added. It is
outside the code path: nothing runs it when an env is made.

>>> from mobile_envs.describe import describe
>>> print(describe("tricycle"))  # doctest: +ELLIPSIS
Reference tracking with the tricycle robot...
"""

from __future__ import annotations

from typing import Any

from mobile_envs.registry import ROBOT_ENV_IDS, ROBOT_ENV_NAMES, spec

ALIASES: dict[str, tuple[str, bool]] = {
    f"{env_name}{suffix}": (robot, suffix == "VectorEnv")
    for robot, env_name in ROBOT_ENV_NAMES.items()
    for suffix in ("Env", "VectorEnv")
}
"""The per-robot class names of earlier versions: name → (robot, whether the vector env)."""


def _table(header: tuple[str, ...], rows: list[tuple[Any, ...]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(value) for value in row) + " |" for row in rows]
    return "\n".join("    " + line for line in lines)


def _wheel_rows(table: Any) -> str:
    rows = []
    for i, w in enumerate(table.wheels):
        role = "/".join(flag for flag, on in (("driven", w.driven), ("steered", w.steered)) if on) or "passive"
        rows.append(
            f"    {i}: {w.kind:9s} ℓ={w.ell:.3g} α={w.alpha:+.4f} β={w.beta:+.4f} γ={w.gamma:+.4f} d={w.d:.3g} "
            f"r={w.radius:.3g} {role}"
        )
    return "\n".join(rows)


def describe(robot: str, env_id: str | None = None) -> str:
    """The documentation of the env of ``robot`` (a name of ``mobile_envs.task.ROBOT_NAMES``)."""
    from mobile_envs.task import TrackingTask

    task = TrackingTask(robot)
    model = task.robot
    env_id = env_id or ROBOT_ENV_IDS.get(robot, f"mobile_envs/{robot}")
    high = task.action_high
    actions = _table(
        ("Num", "Action", "Min", "Max", "Unit"),
        [
            (i, name, f"{-h:g}", f"{h:g}", "rad/s")
            for i, (name, h) in enumerate(zip(model.action_names, high, strict=True))
        ],
    )
    bounds = task.observation_space.high
    observations = _table(
        ("Num", "Observation", "Min", "Max", "Unit"),
        [(i, name, f"{-bounds[i]:g}", f"{bounds[i]:g}", unit)
         for i, (name, unit) in enumerate(zip(task.layout.names, task.layout.units, strict=True))],
    )  # fmt: skip
    steering = [name for name in model.angle_names if name.startswith("steering_angle")]
    table = getattr(model, "table", None)
    parts = [
        f"Reference tracking with the {model.name} robot, kinematic model (docs/math.md).",
        "",
        "    ## Description",
        "    The robot must follow a reference trajectory h^d(t) (default: the report's seed circle, R = 2 m at",
        "    ω^d = 0.5 rad/s, started at O_m = (2, 0) with θ = π). The plant integrates the kinematic model with",
        f"    the true parameters (integrator ``{task.integrator_name}`` by default, of {list(model.integrators)});",
        "    ``nominal_params`` (true × (1 + model_error)) is what controllers may read.",
    ]
    if table is not None:
        castors = ", β̇_c = D(β_c) R(θ)ᵀ ξ̇" if getattr(model, "state_castors", ()) else ""
        parts += [
            "",
            "    ## Wheel table",
            "    Per wheel (index: kind, ℓ [m], α [rad], β [rad], γ [rad], d [m], r [m], driven / steered):",
            _wheel_rows(table),
            f"    Type (δ_m, δ_s) = {table.characteristics.robot_type}; kernel basis Σ(β_s) in"
            " ``mobile_envs.wheels.kernel_basis``.",
            "",
            "    ## Posture model",
            f"    ż = (R(θ) Σ(β_s) u_m, β̇_s{castors}); u_m from the actuators' rates by A(β) u_m = b",
            "    (least squares when over-actuated: ``mobile_envs.wheeled``).",
        ]
    parts += [
        "",
        "    ## Action Space",
        f"    ``Box(-u_max, u_max, ({model.n_actions},), float32)``; out-of-range commands saturate as a motor would",
        '    (clipped, and flagged in ``info["saturated"]``, as is a steering stop); NaN or inf raises',
        "    ``ValueError``.",
        actions,
    ]
    if steering:
        parts.append(f"    Steerable wheels stop at ±max_steering_angle ({task.params.max_steering_angle:g} rad).")
    parts += [
        "",
        "    ## Observation Space",
        f"    ``Box(({len(task.layout)},), float32)`` in the robot frame (``mobile_envs.observation``); names in",
        "    ``env.unwrapped.observation_names``.",
        observations,
        "",
        "    ## Rewards",
        "    r = 0.6 exp(−‖h^d − O_m‖ / 0.1 m) + 0.4 (1 + cos e_θ)/2 − 0.05 mean((u/u_max)²), in [−0.05, 1]",
        "    (``mobile_envs.task``), u the command after the limits and the stops.",
        "",
        "    ## Starting State",
        "    The reference's start pose (the seed pose for seed scenarios), or, in ``reset``,",
        '    ``options={"pose": (x, y, θ)' + (', "steering_angle": β' if steering else "") + "}``;"
        " ``initial_error=(m, rad)`` adds a",
        "    uniform random offset at every reset, to either.",
        "",
        "    ## Episode End",
        "    Terminated when ‖h^d − O_m‖ > ``max_position_error`` (2 m); truncated after ``episode_seconds`` (20 s)",
        "    by the env itself. The spec sets no ``max_episode_steps``; wrappers that read it",
        "    (``TimeAwareObservation``) need ``gym.make(id, max_episode_steps=round(episode_seconds / dt))``.",
        "",
        "    ## Arguments",
        "    >>> import gymnasium as gym, mobile_envs",
        f'    >>> env = gym.make("{env_id}", trajectory="seed-circle", dt=0.01, model_error=0.1)',
        f'    >>> envs = gym.make_vec("{env_id}", num_envs=8, vectorization_mode="vector_entry_point")',
        "",
        f"    Keywords: ``mobile_envs.task.TrackingTask``'s and ``{type(task.params).__name__}``'s (robot overrides)"
        + (", and ``wheel_table``" if spec(robot).user_table else "")
        + ";",
        "    the vector env also takes",
        "    ``autoreset_mode`` and ``dtype``; ``mobile_envs.jax_env.make_jax`` the same keywords.",
        "",
        "    ## Version History",
        "    * v0: initial release.",
        "",
    ]
    return "\n".join(parts)
