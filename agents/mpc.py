"""Nonlinear model predictive control on CasADi, on every type of wheeled robot, over the robot's own model.

Not an elementwise law: MPC solves an optimisation problem at run time, so it
does not run over ``xp`` (no JAX, no numpy broadcasting). ``predict`` solves one problem per
batch row, one after the other; ``act`` raises. CasADi is an optional dependency (the
``mpc`` extra), imported when the first MPC is made.

The problem, in the robot frame of the observation (O_m at the origin heading along x; the
preview gives the reference ahead, ``agents.preview``): N stages of Δ seconds, the inputs u_k
held over each stage, starting from ξ_0 = (0, 0, 0) and the measured angles (steering, castors),

    min_u  Σ_{k=1..N} q_p ‖p_k − p^d(kΔ)‖² + q_θ ‖e(θ_k) − e(θ^d(kΔ) − θ)‖²
         + Σ_{k=0..N−1} r_V [(V_k − V^d_k)² + ᵐẏ_k²] + r_ω Σ_j (w_jk − w^d_k)² (+ the fight term below)
    s.t.   input bounds, |β_s| ≤ β_max at the end of every stage, V_k ≥ min(0, V^d_k)

with e(a) = (cos a, sin a) (so the heading term is 2 q_θ (1 − cos(θ_k − θ^d_k)): no wrapping),
p^d and θ^d the preview at kΔ (interpolated between its samples), V^d_k, ω^d_k the stage's
reference speed and turn rate (``MPC.stage_references``), ᵐẏ the lateral speed (robots that move
sideways), and w the turn input: w = ω, w^d = ω^d for a robot without steering actuators, else
each steering rate β̇_j with w^d = 0. The input terms keep the Gauss-Newton Hessian positive
definite and the plan near the reference's pace; V_k ≥ min(0, V^d_k) keeps the robot from
backing up unless the reference does. The steering stops hold between the stages too (β is
linear in time over a stage). Two forms of the inputs, from the table's structure
(``decision_mode``; docs/math.md, "MPC on every type"):

- ``"actions"`` (no simulated castor: (3,0), (2,0), (1,1), (1,2)): u_k = the robot's m actions
  (driven wheels' φ̇, steered wheels' β̇ [rad/s]) within the action bounds, and the model the
  robot's compiled model (``mobile_envs.compile`` through ``CasadiNamespace``) with the NOMINAL
  lengths: its closed-form step where its default integrator is one (the exact arc of (3,0),
  (2,0); the tricycle's exact β, θ and Simpson's x, y), else RK4 on its compiled ż
  (``substeps`` per stage; the (1,2)), and V, ω, ᵐẏ from its compiled velocities. An
  over-actuated table ((1,2): two driven wheels for δ_m = 1) has rates that buy no motion (the
  plant's least-squares fit ignores them); the term Σ_i (r_i (φ̇_i − E_i ᵐξ̇))² fixes that free
  direction at the rates of the rigid motion they make (``CONSISTENCY_WEIGHT``).
- ``"twist"`` (a simulated castor: the (2,1)): u_k = (η_k, β̇_s,k), the mobility inputs and the
  steering rates; ż = (R(θ) Σ(β_s) η, β̇_s) by RK4 (Σ's columns ``mobile_envs.wheels.kernel_columns``
  at the nominal lengths); each driven wheel's rate E_i ᵐξ̇ ≤ φ̇_max, each driven castor's
  steering-axis speed ≤ r φ̇_max and, over the first stage, its swing rate D(β_c) ᵐξ̇ at its
  measured angle ≤ the steering-rate bound as constraints; the applied actions are the generic IKM
  (``agents.table.drive_commands``) of the stage's twist at the measured angles. The driven
  castors' angles (time constant d / v, and a nearly singular rates-to-motion map where they
  lie across the motion) are not predicted: over the robot's actions they made every solve fail.

Defaults (``default_stages``): N = 20 stages of Δ = 0.05 s, and 10 of 0.1 s (the same 1 s) for the
``"actions"`` form over RK4 (the (1,2)), whose single-shooting Jacobian costs grow as N².

Solver (chosen by measured speed and robustness, ``mobile-envs mpc-timing``): single shooting
(only the inputs are variables), CasADi's ``sqpmethod`` with a Gauss-Newton Hessian 2 JᵀJ
of the least-squares residuals (J by CasADi's SX machine, JᵀJ formed numerically) and the QP
solver qpOASES. The exact Hessian of the cost is indefinite far from the optimum, where
sqpmethod then stalls. CasADi's own QP solver qrqp stalls on the tricycle's start (seconds per
solve, the episode lost); qpOASES solves it. Ipopt (``solver="ipopt"``, the same problem and
Hessian) reaches the same plans 4–6× slower.

The plan is recomputed every ``solve_every`` control periods, by default once per stage
(Δ / dt = 5 periods): the first input is then held for exactly the Δ over which the model
holds it, and on the seed circle this tracks better than re-solving every period with a
model whose first stage is five times longer than the hold (RMS position error 1.7 mm
against 3.2 mm (2,0), 6.9 mm against 12.5 mm (1,1)), at a fifth of the cost.

Warm start: the last solve's final iterate and multipliers (the plan, or where a solve that
failed stopped, so that a hard start is worked on over several periods), shifted by the
stages that have passed. Between solves, and whenever a
solve fails or stops at ``max_iterations`` (or returns a non-finite plan), the controller
applies the previous plan shifted by its age, u_j with j = ⌊age · dt / Δ⌋ (the last stage
once the plan has run out). Before any plan exists (at the start of an episode whose first
solves fail) it applies the first input of the failed solve's last iterate, which satisfies
the bounds and the (linear) steering stops as every SQP iterate from a feasible guess does, or,
if the solver raised, the feed-forward guess (the reference's (V^d, ω^d) through the IKM; for the
tricycle φ̇3 = V^d / (r cos β), β̇ = 0). Each period's
solver status is in ``diagnostics`` (one ``SolveReport`` per row), the history since the last
``predict`` with ``state=None`` in ``solver_log()``, and ``failures()`` counts the fallbacks; the
benchmark reports them as the metric ``solver_failures``. No action is ever NaN: the observation is saturated like the
analytic laws' (``agents.base``), the applied plan is always a finite one, clipped to the
action bounds.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import sys
import time
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from gymnasium.error import DependencyNotInstalled

from agents.base import OBSERVATION_LIMIT, Array, Controller
from agents.gains import GainRange, search_space
from agents.preview import CURRENT_SAMPLE, bracket, check_lookahead
from agents.table import drive_commands, measured_angles
from mobile_envs import registry
from mobile_envs.backend import scalar
from mobile_envs.integrators import rk4_step
from mobile_envs.params import replace_unchecked
from mobile_envs.step_kernel import flatten, unflatten
from mobile_envs.validation import check_choice, check_positive, check_range
from mobile_envs.wheels import kernel_columns, least_squares, twist_from_inputs

# Status codes of ``solver_log()["status"]``.
SOLVED, FAILED, HELD = 0, 1, 2
SOLVERS = ("sqp", "ipopt")
# The robots' default integrators that are closed forms over a stage (mobile_envs.robots): the model's own step.
CLOSED_FORMS = ("exact", "simpson")
CONSISTENCY_WEIGHT = 1.0
"""√ of the weight [s/m] on the rim-speed mismatch r_i (φ̇_i − E_i ᵐξ̇) of an over-actuated robot's driven wheels:
rates that make its wheels fight buy no motion, so the term only fixes the plan's free direction (module docstring)."""
ETA_BOUND = 1e3
"""|η| bound [m/s, rad/s per unit column] of the ``"twist"`` form's mobility inputs: only keeps the QP bounded
(the wheel rates' limits are its constraints)."""
COARSE_STAGES = (10, 0.1)
"""(N, Δ [s]) of the robots whose problem is over their actions through RK4 on ż (``default_stages``)."""
RK4_SUBSTEPS = 1
"""RK4 sub-steps per stage of the robots without a closed-form step (docs/math.md, "MPC on every type")."""
DEFAULT_WEIGHTS = {"position_weight": 100.0, "heading_weight": 1.0, "speed_weight": 0.01, "turn_weight": 1e-4}
# What ``mobile-envs tune --controller mpc`` searches: the cost's weights, two decades either side of the defaults
# (position 1–1e4 1/m², heading 0.01–100, speed 1e-4–1 s²/m², turn 1e-6–1e-2 s²/rad²).
MPC_SEARCH_SPACE = search_space(
    GainRange("position_weight", 1.0, 1e4, "1/m^2"),
    GainRange("heading_weight", 0.01, 100.0),
    GainRange("speed_weight", 1e-4, 1.0, "s^2/m^2"),
    GainRange("turn_weight", 1e-6, 1e-2, "s^2/rad^2"),
)


def import_casadi() -> Any:
    """The ``casadi`` module, or ``DependencyNotInstalled`` with the pip command."""
    try:
        import casadi
    except ImportError as error:
        raise DependencyNotInstalled(
            'the mpc controller needs CasADi, which is not installed: run `pip install "mobile-envs[mpc]"` '
            "(or `pip install casadi`)"
        ) from error
    return casadi


@dataclass(frozen=True)
class SolveReport:
    """One row's control period: what the solver did and what was applied."""

    status: str  # the solver's return_status ("Solve_Succeeded", "Maximum_Iterations_Exceeded", …) or "held"
    success: bool  # a new plan was accepted
    iterations: int  # SQP iterations (0 when held)
    solve_time: float  # wall time of the solver call [s] (0 when held)
    fallback: bool  # the shifted previous plan (or the feed-forward guess) was applied after a failure


HELD_REPORT = SolveReport("held", False, 0, 0.0, False)
"""The report of a period without a solve (the plan held): one object, never modified."""


@dataclass
class _RowMemory:
    """A row's solver, plan and warm start between periods (new at every episode start)."""

    solver: Any = None  # this row's nlpsol (``build_solver``), made at its first solve
    plan: Array | None = None  # u_0 … u_{N−1}, flattened (width N,): actions [rad/s] or (η, β̇) (``"twist"``)
    age: int = 0  # control periods since ``plan`` was computed
    warm: tuple[Array, Array, Array] | None = None  # (u, λ_x, λ_g) of the last solve's final iterate
    warm_age: int = 0  # control periods since ``warm`` was computed
    since_solve: int = 0  # control periods since the last solve attempt
    started: bool = False  # a solve has been attempted in this episode

    def copy(self) -> _RowMemory:
        """A new memory with the same fields (the solver, plan and warm start shared: the next solve replaces
        them)."""
        new = _RowMemory.__new__(_RowMemory)
        new.__dict__.update(self.__dict__)
        return new


class CasadiNamespace:
    """The array namespace of ``mobile_envs.backend`` on CasADi symbols (SX or MX): the robot's compiled model
    (``mobile_envs.compile``'s code calls ``xp.sin``, ``xp.where``, …) evaluated symbolically.

    sin, cos, sqrt, exp, floor, abs (fabs), arctan2 (atan2), minimum / maximum (fmin / fmax), clip (their
    composition) and where (``if_else``, which CasADi evaluates on both branches, as the kernel's ``where``
    assumes: a branch must be finite where it is not selected).
    """

    def __init__(self, casadi: Any) -> None:
        self.pi = math.pi
        self.sin, self.cos, self.floor = casadi.sin, casadi.cos, casadi.floor
        self.sqrt, self.exp, self.arctan = casadi.sqrt, casadi.exp, casadi.atan
        self.arctan2, self.abs, self.minimum, self.maximum = casadi.atan2, casadi.fabs, casadi.fmin, casadi.fmax
        self.where = casadi.if_else
        self.clip = lambda value, low, high: casadi.fmin(casadi.fmax(value, low), high)


def build_solver(plant: Any, horizon: int, step: float, weights: tuple[float, float, float, float],
                 max_iterations: int, tolerance: float, solver: str = "sqp", substeps: int = 1) -> Any:  # fmt: skip
    """A new CasADi ``nlpsol`` of the problem in the module docstring (~10 ms; the symbolic problem is cached).

    Each row of each episode gets its own: qpOASES keeps its active set from one call to the
    next (a hot start), so a shared solver would make a row's plan depend on what the solver
    solved before, for other rows or episodes. With one solver per row and episode, a row's
    actions depend on its own observations only (the batch equals single envs, the benchmark
    does not depend on ``--jobs``).
    """
    ca = import_casadi()
    name, plugin, problem, options, _ = _problem(plant, horizon, step, weights, max_iterations, tolerance, solver,
                                                 substeps)  # fmt: skip
    with _quiet_stdout():  # qpOASES prints its licence banner when the QP solver is made
        return ca.nlpsol(name, plugin, problem, options)


def applies(robot: Any) -> bool:
    """Whether MPC drives ``robot``: every table with a driven wheel (the problem is the robot's own model), but a
    table with simulated castors (the ``"twist"`` form) only if its steered wheels are its steerable ones."""
    table = robot.table
    if not table.driven:
        return False
    return decision_mode(robot) == "actions" or set(table.steered) == set(table.steerable)


def default_stages(plant: Any) -> tuple[int, float]:
    """(N, Δ [s]): 20 stages of 0.05 s, or ``COARSE_STAGES`` (10 of 0.1 s, the same 1 s) where the problem is over
    the robot's actions and its model has no closed form (RK4 on ż in the problem: the single-shooting Jacobian's
    cost grows as N², and 20 stages take 10–20× DiffDrive-v0's solve; docs/math.md, "MPC on every type")."""
    if decision_mode(plant) == "actions" and plant.integrators[0] not in CLOSED_FORMS:
        return COARSE_STAGES
    return 20, 0.05


def default_substeps(plant: Any, step: float) -> int:
    """RK4 sub-steps per prediction stage: ``RK4_SUBSTEPS`` (1; not used by a closed-form step). The one-stage
    prediction error on the seed circle does not fall with more (docs/math.md, "MPC on every type")."""
    return RK4_SUBSTEPS


def over_actuated(plant: Any) -> bool:
    """Whether the robot has more actuators than δ_m + δ_s (its wheel rates can fight: (2,1), (1,2) canonical)."""
    characteristics = plant.table.characteristics
    return plant.n_actions > characteristics.delta_m + characteristics.delta_s


def prediction_step(plant: Any, xp: Any, state: Any, u: tuple, params: Any, step: float, substeps: int) -> Any:
    """The state Δ = ``step`` seconds on with the inputs ``u`` held, by the robot's own model (on ``xp``).

    The robot's closed-form step (``closed_form_step``: the exact arc, Simpson) where its default integrator is one;
    else ``substeps`` classical RK4 steps of Δ / n on the robot's compiled ż (``TableRobot.derivative``). No wrapping:
    the cost reads θ through its cosine and sine, the stops the steering angles themselves.
    """
    if plant.integrators[0] in CLOSED_FORMS:
        return plant.closed_form_step(xp, state, u, params, step)

    def derivative(xp: Any, state: Any, action: Any, params: Any) -> Any:
        return plant.derivative(xp, state, action, params)

    h = step / substeps
    for _ in range(substeps):
        state = rk4_step(xp, derivative, state, u, params, h)
    return state


@functools.lru_cache(maxsize=32)
def _problem(plant: Any, horizon: int, step: float, weights: tuple[float, float, float, float],
             max_iterations: int, tolerance: float, solver: str, substeps: int) -> tuple:  # fmt: skip
    """(name, plugin, problem, options) for ``nlpsol``: the symbolic problem (building takes ~0.1 s, so cached).

    ``plant``: the robot (its compiled ``velocities``, ``twist_of`` and step or ż are the model). Parameters
    p = [p^d_k, sin/cos of θ^d_k, V^d_k, ω^d_k for k = 1..N (6N) | the length fields the model reads
    (``model_fields``) | the state's angles at the start (β_s, β_c)]; variables x = (u_0, …, u_{N−1}), the robot's
    m actions per stage; constraints g = (β_s at the end of stages 1..N) for the steering stops.
    """
    ca = import_casadi()
    xp = CasadiNamespace(ca)
    if decision_mode(plant) == "twist":
        residual, constraints, variables, p, path = _twist_residuals(ca, xp, plant, horizon, step, weights, substeps)
        return _nlp(ca, plant, residual, constraints, variables, p, path, max_iterations, tolerance, solver)
    position, heading, speed_weight, turn_weight = (math.sqrt(w) for w in weights)
    fields = model_fields(plant)
    m, n_angles = plant.n_actions, len(plant.angle_names)
    table = plant.table
    n_driven, n_steerable = len(table.driven), len(table.steerable)
    steered = n_driven < m  # the robot has steering actuators: its turn term is their rates β̇ (reference 0)
    fight = over_actuated(plant)
    inputs = ca.SX.sym("u", m, horizon)
    p = ca.SX.sym("p", 6 * horizon + len(fields) + n_angles)
    lengths = {name: p[6 * horizon + k] for k, name in enumerate(fields)}
    angles0 = [p[6 * horizon + len(fields) + k] for k in range(n_angles)]
    params = replace_unchecked(plant.make_params({}), lengths)
    state = plant.State(0.0, 0.0, 0.0, *angles0)
    if fight:  # the rolling rows E_i of the driven wheels at the nominal lengths (agents.table.TableGeometry)
        from agents.table import TableGeometry
        from mobile_envs.wheeled import dot
        from mobile_envs.wheels import wheel_rate_row

        nominal = TableGeometry(plant).nominal(params)
        rims = [float(table.wheels[i].radius) for i in table.driven]  # [m] at scale 1: rim speeds, not rad/s

    residuals, stops, path = [], [], []
    for k in range(horizon):
        u = tuple(inputs[j, k] for j in range(m))
        speeds = plant.velocities(xp, state, u, params)  # (V, ω[, ᵐẏ])
        residuals.append(speed_weight * (speeds[0] - p[6 * k + 4]))
        stops.append(speeds[0])  # V_k ≥ min(0, V^d_k): never backwards unless the reference is
        if steered:
            residuals += [turn_weight * (rate - p[6 * k + 5]) for rate in u[n_driven:]]  # p: 0
        else:
            residuals.append(turn_weight * (speeds[1] - p[6 * k + 5]))
        if plant.lateral:
            residuals.append(speed_weight * speeds[2])
        if fight:  # the wheels' rates minus the rates of the rigid motion they make: r (φ̇_i − E_i ᵐξ̇)
            twist = plant.twist_of(xp, state, u, params)
            angles = plant.wheel_angles(state)
            for j, (i, rim) in enumerate(zip(table.driven, rims, strict=True)):
                rate = dot(wheel_rate_row(xp, nominal.table.wheels[i], angles[i], nominal.scale), twist)
                residuals.append((CONSISTENCY_WEIGHT * rim) * (u[j] - rate))
        state = prediction_step(plant, xp, state, u, params, step, substeps)
        x_ref, y_ref, sin_ref, cos_ref = (p[6 * k + i] for i in range(4))
        residuals += [position * (state.x - x_ref), position * (state.y - y_ref),
                      heading * (ca.cos(state.theta) - cos_ref), heading * (ca.sin(state.theta) - sin_ref)]  # fmt: skip
        stops += [state[3 + j] for j in range(n_steerable)]
        path += [state.x, state.y, state.theta]
    return _nlp(ca, plant, ca.vertcat(*residuals), stops, ca.vec(inputs), p, path, max_iterations, tolerance, solver)


def _nlp(ca: Any, plant: Any, residual: Any, stops: list, variables: Any, p: Any, path: list, max_iterations: int,
         tolerance: float, solver: str) -> tuple[str, str, dict, dict, Any]:  # fmt: skip
    """The least-squares NLP min ‖residual‖² s.t. g = ``stops``, with its Gauss-Newton Hessian, solver options and
    the predicted postures (x_k, y_k, θ_k after each stage, a Function of (x, p))."""
    problem = {"x": variables, "p": p, "f": ca.sumsqr(residual), "g": ca.vertcat(*stops)}
    postures = ca.Function("postures", [variables, p], [ca.reshape(ca.vertcat(*path), 3, len(path) // 3)])
    # The Gauss-Newton Hessian 2 λ_f JᵀJ: J evaluated by CasADi's SX machine, the product JᵀJ formed numerically (an
    # MX matrix product): expanding JᵀJ symbolically costs 3–6× more to evaluate (DiffDrive 0.80 against 0.28 ms,
    # DoubleSteer 11.5 against 1.8 ms per evaluation on this machine).
    jacobian_of = ca.Function("residual_jacobian", [variables, p], [ca.jacobian(residual, variables)])
    variables_mx, p_mx = ca.MX.sym("x", variables.shape[0]), ca.MX.sym("p", p.shape[0])
    cost_multiplier, multipliers = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", len(stops))
    jacobian = jacobian_of(variables_mx, p_mx)
    hessian = cost_multiplier * 2.0 * ca.mtimes(jacobian.T, jacobian)
    names = (["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x" if solver == "ipopt" else "hess_gamma_x_x"])
    gauss_newton = ca.Function("nlp_hess_l", [variables_mx, p_mx, cost_multiplier, multipliers],
                               [ca.triu(hessian) if solver == "ipopt" else hessian], *names)  # fmt: skip
    if solver == "ipopt":  # the same problem and Hessian, for the timing comparison (baselines/mpc_timing.py)
        options = {
            "hess_lag": gauss_newton,
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.max_iter": max_iterations,
            "ipopt.tol": tolerance,
            "ipopt.warm_start_init_point": "yes",
        }
        return f"mpc_{plant.name}_ipopt", "ipopt", problem, options, postures
    options = {
        "hess_lag": gauss_newton,
        "qpsol": "qpoases",
        "qpsol_options": {"printLevel": "none", "error_on_fail": False},
        "max_iter": max_iterations,
        "max_iter_ls": 30,
        "tol_pr": tolerance,
        "tol_du": tolerance,
        "print_header": False,
        "print_iteration": False,
        "print_status": False,
        "print_time": False,
        "error_on_fail": False,
    }
    return f"mpc_{plant.name}", "sqpmethod", problem, options, postures


def decision_mode(plant: Any) -> str:
    """``"actions"`` (the robot's m actuator rates per stage, through its compiled model) or ``"twist"`` (the
    mobility inputs η and the steering rates β̇_s per stage, the actions by the IKM) for a robot that simulates
    castors: the driven castors' angles relax on τ = d / v and make its rates-to-motion map stiff and nearly
    singular (docs/math.md, "MPC on every type")."""
    return "twist" if plant.state_castors else "actions"


def _twist_residuals(ca: Any, xp: Any, plant: Any, horizon: int, step: float, weights: tuple, substeps: int) -> tuple:
    """(residual, constraints, variables, p) of the ``"twist"`` problem (docs/math.md, "MPC on every type").

    Per stage the inputs v_k = (η_k, β̇_s,k) held over Δ; the state (x, y, θ, β_s) follows
    ż = (R(θ) Σ(β_s) η, β̇_s) (Σ's columns from ``mobile_envs.wheels.kernel_columns`` at the nominal lengths), by
    ``substeps`` RK4 steps. p = [the 6N references | the length fields | β_s at the start | φ̇_max | β̇_max | the
    measured castor angles β_c]. Constraints per stage: each driven wheel's rate E_i(β̄) ᵐξ̇ / φ̇_max at the stage's
    middle β̄ (in [−1, 1]) or, for a driven castor, the squared speed of its steering axis over (r φ̇_max)² (≤ 1; a
    castor trailing that point rolls at |v_P| / r, the most any of its angles gives), V_k, the steering angles at its
    end (the stops); then, once, each castor's swing rate over the first stage at its measured angle,
    D(β_c) ᵐξ̇_0 / β̇_max in [−1, 1] (β̇_max the steering-rate bound: a castor swings no faster than a steered wheel
    may turn, which keeps the IKM's mid-period castor angle a good guess; unbounded, the castors of the (2,1)
    swing ~1 rad in the seed start's first period and the plant's least-squares fit backs O_m up at 0.38 m/s).
    """
    from agents.table import TableGeometry
    from mobile_envs.wheeled import dot
    from mobile_envs.wheels import castor_rate_row, kernel_columns, twist_from_inputs, wheel_rate_row

    position, heading, speed_weight, turn_weight = (math.sqrt(w) for w in weights)
    table = plant.table
    delta_m, n_s = table.characteristics.delta_m, len(table.steerable)
    width = delta_m + n_s
    fields = tuple(plant.scaled_fields)
    inputs = ca.SX.sym("v", width, horizon)
    castors = plant.state_castors
    p = ca.SX.sym("p", 6 * horizon + len(fields) + n_s + 2 + len(castors))
    lengths = {name: p[6 * horizon + k] for k, name in enumerate(fields)}
    beta0 = [p[6 * horizon + len(fields) + j] for j in range(n_s)]
    limit = p[6 * horizon + len(fields) + n_s]
    swing_limit = p[6 * horizon + len(fields) + n_s + 1]  # β̇_c,max: the steering-rate bound [rad/s]
    castor_angles = [p[6 * horizon + len(fields) + n_s + 2 + j] for j in range(len(castors))]
    params = replace_unchecked(plant.make_params({}), lengths)
    nominal = TableGeometry(plant).nominal(params)
    wheels, scale = nominal.table.wheels, nominal.scale

    def twist_at(betas: list, eta: Any) -> list:
        angles: list[Any] = [wheel.beta for wheel in table.wheels]
        for i, beta in zip(table.steerable, betas, strict=True):
            angles[i] = beta
        return twist_from_inputs(kernel_columns(xp, nominal.table, angles, scale), eta), angles

    def derivative(state: list, eta: Any, rates: Any) -> list:
        (forward, lateral, yaw_rate), _ = twist_at(state[3:], eta)
        cos, sin = ca.cos(state[2]), ca.sin(state[2])
        return [cos * forward - sin * lateral, sin * forward + cos * lateral, yaw_rate, *rates]

    state = [0.0, 0.0, 0.0, *beta0]
    residuals, constraints, path = [], [], []
    h = step / substeps
    for k in range(horizon):
        eta = [inputs[j, k] for j in range(delta_m)]
        rates = [inputs[delta_m + j, k] for j in range(n_s)]
        (forward, lateral, yaw_rate), _ = twist_at(state[3:], eta)
        residuals.append(speed_weight * (forward - p[6 * k + 4]))
        speed = forward
        if n_s:
            residuals += [turn_weight * (rate - p[6 * k + 5]) for rate in rates]  # p: 0
        else:
            residuals.append(turn_weight * (yaw_rate - p[6 * k + 5]))
        if plant.lateral:
            residuals.append(speed_weight * lateral)
        middle = [beta + (0.5 * step) * rate for beta, rate in zip(state[3:], rates, strict=True)]
        twist, angles = twist_at(middle, eta)
        for i in table.driven:
            wheel = wheels[i]
            if i in table.castors:  # the steering axis P = ℓ (cos α, sin α): v_P = (ᵐẋ − θ̇ P_y, ᵐẏ + θ̇ P_x)
                px, py = scale * wheel.ell * math.cos(wheel.alpha), scale * wheel.ell * math.sin(wheel.alpha)
                vx, vy = twist[0] - twist[2] * py, twist[1] + twist[2] * px
                rim = scale * wheel.radius * limit
                constraints.append((vx * vx + vy * vy) / (rim * rim))
            else:
                row = wheel_rate_row(xp, wheel, angles[i], scale)
                constraints.append((row[0] * twist[0] + row[1] * twist[1] + row[2] * twist[2]) / limit)
        for _ in range(substeps):  # RK4 (no castor state: nothing stiff)
            k1 = derivative(state, eta, rates)
            k2 = derivative([z + 0.5 * h * d for z, d in zip(state, k1, strict=True)], eta, rates)
            k3 = derivative([z + 0.5 * h * d for z, d in zip(state, k2, strict=True)], eta, rates)
            k4 = derivative([z + h * d for z, d in zip(state, k3, strict=True)], eta, rates)
            state = [z + (h / 6.0) * (a + 2.0 * (b + c) + d) for z, a, b, c, d in zip(state, k1, k2, k3, k4,
                                                                                        strict=True)]  # fmt: skip
        x_ref, y_ref, sin_ref, cos_ref = (p[6 * k + i] for i in range(4))
        residuals += [position * (state[0] - x_ref), position * (state[1] - y_ref),
                      heading * (ca.cos(state[2]) - cos_ref), heading * (ca.sin(state[2]) - sin_ref)]  # fmt: skip
        constraints.append(speed)  # V_k ≥ min(0, V^d_k)
        constraints += state[3:]  # the steering angles at the stage's end: the stops
        path += state[:3]
        if k == 0:  # the castors' swing rates β̇_c = D(β_c) ᵐξ̇ over the first stage, at their measured angles
            first_twist = twist
    swings = [dot(castor_rate_row(xp, wheels[i], angle, scale), first_twist) / swing_limit
              for i, angle in zip(castors, castor_angles, strict=True)]  # fmt: skip
    constraints += swings  # after the stages' blocks: in [−1, 1]
    return ca.vertcat(*residuals), constraints, ca.vec(inputs), p, path


def constraint_layout(plant: Any) -> tuple[list[str], int]:
    """The kinds of one stage's constraints in order (``"stop"``, ``"rate"``, ``"castor"``) and their count."""
    table = plant.table
    if decision_mode(plant) == "actions":
        kinds = ["speed"] + ["stop"] * len(table.steerable)
    else:
        kinds = ["castor" if i in table.castors else "rate" for i in table.driven] + ["speed"]
        kinds += ["stop"] * len(table.steerable)
    return kinds, len(kinds)


@functools.lru_cache(maxsize=32)
def model_fields(plant: Any) -> tuple[str, ...]:
    """The robot's length fields (``scaled_fields``) its step and velocities depend on (the (2,0): r, L; the
    (1,1): r, L, not the rear half-axle a; the table robots: ``scale``), found symbolically from one step of ż and
    of the closed form; the problem's parameters."""
    ca = import_casadi()
    xp = CasadiNamespace(ca)
    symbols = {name: ca.SX.sym(name) for name in plant.scaled_fields}
    params = replace_unchecked(plant.make_params({}), symbols)
    state = plant.State(0.0, 0.0, 0.0, *(ca.SX.sym(name) for name in plant.angle_names))
    u = tuple(ca.SX.sym(f"u{j}") for j in range(plant.n_actions))
    after = prediction_step(plant, xp, state, u, params, 0.05, 1)
    model = ca.vertcat(*plant.velocities(xp, state, u, params), *after)
    if over_actuated(plant):
        model = ca.vertcat(model, *plant.twist_of(xp, state, u, params))
    return tuple(name for name, symbol in symbols.items() if ca.depends_on(model, symbol))


@contextlib.contextmanager
def _quiet_stdout() -> Any:
    """Send what C code writes to file descriptor 1 to /dev/null meanwhile (Python's output is flushed first)."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        _flush_c_stdout()  # C's stdout is block-buffered when it is not a terminal: empty it into /dev/null
        os.dup2(saved, 1)
        os.close(saved)


def _flush_c_stdout() -> None:
    """fflush(NULL) of the C library, where there is one to load (a no-op elsewhere)."""
    try:
        import ctypes

        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError, TypeError):
        pass


class MPC(Controller):
    """Nonlinear MPC on CasADi (module docstring), every type of robot; not elementwise-xp (a solver).

    Args:
        robot, nominal_params, dt, action_low, action_high, layout: see ``Controller``; the
            layout must hold the reference preview (env keyword ``reference_preview``).
        horizon: N ≥ 1 stages (default ``default_stages``: 20, or 10 for the ``"actions"`` form over RK4).
        step: Δ > 0 [s], the prediction step (default 0.05 s, or 0.1 s with N = 10); N Δ must lie within the
            preview (1 s with ``reference_preview=True``).
        position_weight: q_p ≥ 0 [1/m²] (default 100); heading_weight: q_θ ≥ 0 [1] (default 1);
        speed_weight: r_V ≥ 0 [s²/m²] on (V_k − V^d_k)² and ᵐẏ_k² (default 0.01); turn_weight: r_ω ≥ 0
            [s²/rad²] on (ω_k − ω^d_k)² (no steering actuator) or each β̇_k² (default 1e-4).
        max_iterations: SQP iterations per solve ≥ 1 (default 30); beyond, the solve counts
            as failed.
        tolerance: > 0, sqpmethod's primal and dual tolerances (default 1e-6).
        solve_every: solve every this many control periods ≥ 1, holding the plan in between
            (default round(Δ / dt), 5 at the defaults: one solve per stage, so the first input is
            held for exactly the Δ over which the model holds it; see the module docstring).
        solver: ``"sqp"`` (default: sqpmethod + qpOASES, Gauss-Newton) or ``"ipopt"`` (the same
            problem and Hessian; slower, kept for the comparison in ``baselines/mpc_timing.py``).
        substeps: RK4 sub-steps ≥ 1 per stage where the model is RK4 (default ``RK4_SUBSTEPS`` = 1; a
            closed-form step takes none).

    Attributes set here: ``mode`` (``decision_mode``), ``width`` (inputs per stage), ``closed_form``.

    >>> import gymnasium as gym, mobile_envs
    >>> env = gym.make("mobile_envs/DiffDrive-v0", reference_preview=True)
    >>> controller = MPC.from_env(env, horizon=20, step=0.05)
    """

    name = "mpc"
    SOLVED: ClassVar[int] = SOLVED
    FAILED: ClassVar[int] = FAILED
    HELD: ClassVar[int] = HELD

    def configure(
        self,
        *,
        horizon: int | None = None,
        step: float | None = None,
        position_weight: float = DEFAULT_WEIGHTS["position_weight"],
        heading_weight: float = DEFAULT_WEIGHTS["heading_weight"],
        speed_weight: float = DEFAULT_WEIGHTS["speed_weight"],
        turn_weight: float = DEFAULT_WEIGHTS["turn_weight"],
        max_iterations: int = 30,
        tolerance: float = 1e-6,
        solve_every: int | None = None,
        solver: str = "sqp",
        substeps: int | None = None,
    ) -> None:
        """The problem's settings (see the class docstring), validated; builds the solver."""
        import_casadi()  # before any check, so a missing CasADi is reported as such
        default_horizon, default_step = default_stages(self.robot_model)
        self.horizon = _check_count("horizon", default_horizon if horizon is None else horizon)
        self.step = check_positive("step", default_step if step is None else step, "s")
        check_lookahead("horizon * step", self.horizon * self.step, self.layout, self.name)
        weights = {"position_weight": (position_weight, "1/m^2"), "heading_weight": (heading_weight, ""),
                   "speed_weight": (speed_weight, "s^2/m^2"), "turn_weight": (turn_weight, "s^2/rad^2")}  # fmt: skip
        self.weights = tuple(check_range(name, value, 0.0, math.inf, unit) for name, (value, unit) in weights.items())
        self.position_weight, self.heading_weight, self.speed_weight, self.turn_weight = self.weights
        if self.weights[0] == 0.0 and self.weights[1] == 0.0:
            raise ValueError("position_weight and heading_weight must not both be 0: nothing would be tracked")
        self.max_iterations = _check_count("max_iterations", max_iterations)
        self.tolerance = check_positive("tolerance", tolerance)
        # Default: one solve per prediction stage, so the first input is held for exactly the Δ the model holds it.
        default = max(1, round(self.step / self.dt))
        self.solve_every = _check_count("solve_every", default if solve_every is None else solve_every)
        self.solver_name = check_choice("solver", solver, SOLVERS)
        if not self.table.driven:
            raise ValueError(f"the mpc law needs a driven wheel; {self.table.title} has none")
        self.closed_form = self.robot_model.integrators[0] in CLOSED_FORMS
        self.substeps = _check_count("substeps", default_substeps(self.robot_model, self.step)
                                     if substeps is None else substeps)  # fmt: skip
        if self.closed_form:
            self.substeps = 1  # the closed form is exact (the arc) or O(Δ⁵) (Simpson) over a stage: no sub-steps
        self.steered = len(self.table.driven) < self.n_actions
        self.mode = decision_mode(self.robot_model)
        characteristics = self.table.characteristics
        n_s = len(self.table.steerable)
        if self.mode == "twist":
            self.width = characteristics.delta_m + n_s  # v = (η, β̇_s) per stage
            if set(self.table.steered) != set(self.table.steerable):
                raise ValueError(f"the mpc law's twist form needs every steerable wheel steered and nothing else "
                                 f"steered; {self.table.title} is not so")  # fmt: skip
            steering_high = self.action_high[len(self.table.driven) :]
            self._low = np.concatenate([np.full(characteristics.delta_m, -ETA_BOUND), -steering_high])
            self._high = np.concatenate([np.full(characteristics.delta_m, ETA_BOUND), steering_high])
        else:
            self.width = self.n_actions
            self._low, self._high = self.action_low, self.action_high
        self._g_kinds, self._g_width = constraint_layout(self.robot_model)
        self._g_extra = len(self.robot_model.state_castors) if self.mode == "twist" else 0  # the castor swings
        self._settings = (self.robot_model, self.horizon, self.step, self.weights, self.max_iterations,
                          self.tolerance, self.solver_name, self.substeps)  # fmt: skip
        build_solver(*self._settings)  # builds the symbolic problem now, so a bad setting fails here
        # The preview entries each stage's reference is interpolated from: indices (N, 4) and λ (N, 1).
        brackets = [bracket(self.layout, (k + 1) * self.step) for k in range(self.horizon)]
        self._before = np.array([[self.layout.index(n) for n in names] for names, _, _ in brackets])
        self._after = np.array([[self.layout.index(n) for n in names] for _, names, _ in brackets])
        self._weight = np.array([[w] for _, _, w in brackets])
        self._current = np.array([self.layout.index(n) for n in CURRENT_SAMPLE])
        self._input_bounds = (np.tile(self._low, self.horizon), np.tile(self._high, self.horizon))
        self._angle_index = [self.layout.index(name) for name in self.robot_model.angle_names]
        # Diagnostics of the calls to predict since the last one with state=None (the law's state is predict's):
        self.diagnostics: list[SolveReport] = []
        self._log: list[list[SolveReport]] = []  # per period, each row's report
        self._log_arrays: dict[str, Array] | None = None  # solver_log()'s arrays of them, made on demand

    # -- what the base class's functional interface would do ----------------------------------------
    def act(self, xp: Any, params: Any, fields: Any, state: Any) -> Any:
        """Not available: MPC is a solver, not an elementwise law over ``xp``; use ``predict``."""
        raise NotImplementedError("MPC solves an optimisation problem per row: use predict(), not act(xp, ...)")

    # -- the policy interface -------------------------------------------------------------------------
    def predict(
        self,
        observation: Array,
        state: tuple[_RowMemory, ...] | None = None,
        episode_start: Array | None = None,
        deterministic: bool = False,
    ) -> tuple[Array, tuple[_RowMemory, ...]]:
        """(actions, state) for an observation (k,) or a batch (N, k) (one solve per row), float32, within the bounds.

        SB3's contract (``Controller.predict``): ``state`` is what the previous call of the same
        rollout returned, one ``_RowMemory`` per row (the row's solver, plan and warm start;
        None: new episodes, and the solver log starts over). ``episode_start`` (bool, shape
        (N,)) forgets the plan of the rows whose episode begins. The returned memories are new
        objects, but each keeps its row's solver, whose QP hot start moves on with every solve:
        pass a state on once, as the rollout goes.
        """
        obs = self.check_observation(observation)
        if not math.isfinite(np.add.reduce(obs, axis=None)) and not np.all(np.isfinite(obs)):
            raise ValueError(f"observation must be finite, got {obs.tolist()}")
        rows = np.clip(np.atleast_2d(obs).astype(np.float64), -OBSERVATION_LIMIT, OBSERVATION_LIMIT)
        start = self.start_flags(len(rows), episode_start)
        if state is None:
            self.clear_log()
            memories = [_RowMemory() for _ in rows]
        elif isinstance(state, tuple) and len(state) == len(rows) and all(type(m) is _RowMemory for m in state):
            memories = [memory.copy() for memory in state]
        else:
            raise ValueError(
                f"state must be the state MPC.predict returned for the same {len(rows)} row(s), got "
                f"{type(state).__name__}; pass state=None to start new episodes"
            )
        row_params = self._rows_params(self.nominal_params, len(rows))
        reports, actions = [], np.empty((len(rows), self.n_actions))
        for i, row in enumerate(rows):
            if start is not None and start[i]:
                memories[i] = _RowMemory()
            actions[i], report = self._control(memories[i], row, row_params[i])
            reports.append(report)
        self.diagnostics = reports
        self._log.append(reports)
        self._log_arrays = None
        action = actions.astype(np.float32)
        return (action[0] if obs.ndim == 1 else action), tuple(memories)

    def _rows_params(self, params: Any, rows: int) -> list[Any]:
        """Per batch row, its nominal parameters (``_row_params``), kept while ``params`` is the same object."""
        held = self.__dict__.get("_row_params_of")
        if held is None or held[0] is not params or len(held[1]) != rows:
            held = self._row_params_of = (params, [_row_params(params, i) for i in range(rows)])
        return held[1]

    def clear_log(self) -> None:
        """Forget the solver log and ``diagnostics`` (done by every ``predict`` with ``state=None``)."""
        self.diagnostics, self._log, self._log_arrays = [], [], None

    def solver_log(self) -> dict[str, Array]:
        """(T, N) arrays since the last ``predict`` with ``state=None``: ``status`` (SOLVED, FAILED, HELD),
        ``solve_time`` [s], ``iterations``."""
        if not self._log:
            empty = np.zeros((0, 0), dtype=int)
            return {"status": empty, "solve_time": np.zeros((0, 0)), "iterations": empty}
        if self._log_arrays is None:  # made from the periods' reports when asked for, then kept until the next call
            status = np.array([[_code(r) for r in reports] for reports in self._log])
            times = np.array([[r.solve_time for r in reports] for reports in self._log])
            iterations = np.array([[r.iterations for r in reports] for reports in self._log])
            self._log_arrays = {"status": status, "solve_time": times, "iterations": iterations}
        return dict(self._log_arrays)

    def failures(self, row: int = 0, steps: int | None = None) -> int:
        """Failed solves (fallbacks) of batch row ``row`` in its first ``steps`` periods (all by default)."""
        status = self.solver_log()["status"]
        return int(np.sum(status[:steps, row] == FAILED)) if status.size else 0

    # -- one row ---------------------------------------------------------------------------------------
    def _control(self, memory: _RowMemory, row: Array, params: Any) -> tuple[Array, SolveReport]:
        """The action of one row for this period, and its report; updates ``memory``."""
        due = not memory.started or memory.since_solve >= self.solve_every
        report = HELD_REPORT
        if due:
            memory.started, memory.since_solve = True, 0
            report = self._solve(memory, row, params)
        m = self.width
        if memory.plan is None:  # no plan yet (the solves so far failed): the last iterate, else the feed-forward
            inputs = self._guess(row, params)[:m] if memory.warm is None else memory.warm[0][:m]
        else:
            stage = min(int((memory.age * self.dt + 1e-9) // self.step), self.horizon - 1)
            inputs = memory.plan[m * stage : m * stage + m]
        action = np.clip(self.actions_of(inputs, row, params), self.action_low, self.action_high)
        memory.age += 1
        memory.warm_age += 1
        memory.since_solve += 1
        return action, report

    def _solve(self, memory: _RowMemory, row: Array, params: Any) -> SolveReport:
        """One solve from the warm start; on success the new plan replaces ``memory.plan``."""
        p = self.problem_parameters(row, params)
        guess, lam_x, lam_g = self._warm_start(memory, row, params)
        lower_g, upper_g = self.constraint_bounds(p, params)
        lower, upper = self._input_bounds
        if memory.solver is None:
            memory.solver = build_solver(*self._settings)
        begin = time.perf_counter()
        try:
            solution = memory.solver(guess, p, lower, upper, lower_g, upper_g, lam_x, lam_g)
            stats = memory.solver.stats()
            status, iterations = str(stats.get("return_status", "unknown")), int(stats.get("iter_count", 0))
            success = bool(stats.get("success", False))
        except RuntimeError as error:  # CasADi raises for evaluation errors (e.g. a NaN in the QP)
            solution, status, iterations, success = None, f"error: {error}".splitlines()[0][:80], 0, False
        elapsed = time.perf_counter() - begin
        if solution is not None:
            iterate = tuple(np.asarray(solution[i], dtype=np.float64).ravel() for i in (0, 3, 4))
            finite = all(np.all(np.isfinite(values)) for values in iterate)
            if success and not finite:
                status, success = "non-finite plan", False
            if finite:  # the next solve goes on from here, also after an iteration limit
                memory.warm, memory.warm_age = iterate, 0
        if success:
            memory.plan, memory.age = memory.warm[0], 0
        return SolveReport(status, success, iterations, elapsed, not success)

    def constraint_bounds(self, p: Array, params: Any) -> tuple[Array, Array]:
        """(lower, upper) of g, stage after stage in ``constraint_layout``'s order: a steering stop ±β_max [rad], a
        wheel rate ±1 (× φ̇_max), a castor axis's squared speed ≤ 1 (× (r φ̇_max)²), V_k ≥ min(0, V^d_k) [m/s]."""
        stop = self._stop(params)
        held = self.__dict__.get("_g_bounds")
        if held is None or held[0] != stop:  # the bounds but the speed column's, kept per stop
            bounds = {"stop": (-stop, stop), "rate": (-1.0, 1.0), "castor": (-math.inf, 1.0), "speed": (0.0, math.inf)}
            lower = np.array([[bounds[kind][0] for kind in self._g_kinds]] * self.horizon)
            upper = np.array([[bounds[kind][1] for kind in self._g_kinds]] * self.horizon)
            extra = np.ones(self._g_extra)
            lower, upper = np.concatenate([lower.ravel(), -extra]), np.concatenate([upper.ravel(), extra])
            held = self._g_bounds = (stop, lower, upper)
        lower, upper = held[1].copy(), held[2]
        if "speed" in self._g_kinds:
            column = self._g_kinds.index("speed")
            width = len(self._g_kinds)
            lower[column : width * self.horizon : width] = np.minimum(0.0, p[4 : 6 * self.horizon : 6])
        return lower, upper

    def problem_parameters(self, row: Array, params: Any) -> Array:
        """The problem's p for one observation row (``_problem``): references, lengths, start angles (and φ̇_max)."""
        angles = self._start_angles(row, params)
        if self.mode == "twist":
            lengths = [float(getattr(params, name)) for name in self.robot_model.scaled_fields]
            drive_limit = float(self.action_high[0])
            n_s = len(self.table.steerable)
            swing_limit = float(getattr(params, registry.spec(self.robot).steering_limit))
            angles = np.concatenate([angles[:n_s], [drive_limit, swing_limit], angles[n_s:]])
        else:
            lengths = [float(getattr(params, name)) for name in model_fields(self.robot_model)]
        return np.concatenate([self.stage_references(row).ravel(), lengths, angles])

    def predicted_postures(self, row: Array, plan: Array) -> Array:
        """The postures (x_k, y_k, θ_k) [m, m, rad] the problem predicts after stages k = 1 … N for ``plan`` (the
        flattened inputs) from the observation ``row``, in its robot frame; shape (N, 3)."""
        params = _row_params(self.nominal_params, 0)
        postures = _problem(*self._settings)[4]
        return np.asarray(postures(np.asarray(plan, dtype=np.float64), self.problem_parameters(row, params))).T

    def stage_references(self, row: Array) -> Array:
        """Per stage k = 0 … N−1, (x^d, y^d, sin, cos of θ^d − θ at (k+1)Δ, V^d_k, w^d_k), shape (N, 6).

        Positions and headings from the preview (interpolated, heading renormalised); V^d_k the
        stage's mean reference speed, the displacement between the reference at kΔ and (k+1)Δ
        along their mean heading over Δ (signed; 0 once the reference stops); w^d_k the heading
        change over Δ for the ``"unicycle"`` form (ω^d), 0 for the ``"bicycle"`` (its w is β̇).
        """
        ends = (1.0 - self._weight) * row[self._before] + self._weight * row[self._after]  # (N, 4): x, y, sin, cos
        ends[:, 2:] /= np.maximum(np.hypot(ends[:, 2], ends[:, 3]), 1e-12)[:, None]
        starts = np.vstack([row[self._current], ends[:-1]])
        mean_sin, mean_cos = starts[:, 2] + ends[:, 2], starts[:, 3] + ends[:, 3]
        norm = np.maximum(np.hypot(mean_sin, mean_cos), 1e-12)
        moved = (ends[:, 0] - starts[:, 0]) * mean_cos + (ends[:, 1] - starts[:, 1]) * mean_sin
        speed = moved / (norm * self.step)
        if not self.steered:
            turn = np.arctan2(ends[:, 2] * starts[:, 3] - ends[:, 3] * starts[:, 2],
                              ends[:, 3] * starts[:, 3] + ends[:, 2] * starts[:, 2]) / self.step  # fmt: skip
        else:
            turn = np.zeros(self.horizon)
        return np.column_stack([ends, speed, turn])

    def _warm_start(self, memory: _RowMemory, row: Array, params: Any) -> tuple[Array, Array, Array]:
        """(u guess, λ_x, λ_g): the last solve's final iterate (the plan, or where a failed solve stopped)
        shifted by the stages that have passed since, or the feed-forward guess."""
        stops = self.horizon * self._g_width + self._g_extra
        m = self.width
        if memory.warm is None:
            return self._guess(row, params), np.zeros(m * self.horizon), np.zeros(stops)
        shift = min(int((memory.warm_age * self.dt + 1e-9) // self.step), self.horizon - 1)

        def shifted(values: Array, width: int) -> Array:
            if shift == 0 or values.size == 0:
                return values
            return np.concatenate([values[shift * width :], np.tile(values[-width:], shift)])

        plan, lam_x, lam_g = memory.warm
        blocks = self.horizon * self._g_width  # the stages' constraints, then the first stage's castor swings
        return shifted(plan, m), shifted(lam_x, m), np.concatenate([shifted(lam_g[:blocks], self._g_width),
                                                                    lam_g[blocks:]])  # fmt: skip

    def _stop(self, params: Any) -> float:
        """The steerable wheels' nominal stop |β| ≤ β_max [rad] (the robot's ``steering_stop`` field; 0 if none)."""
        if not self.table.steerable:
            return 0.0
        return float(getattr(params, registry.spec(self.robot).steering_stop))

    def _start_angles(self, row: Array, params: Any) -> Array:
        """The state's angles at the plan's start [rad]: the measured steering angles within the nominal stops,
        then the measured castor angles (the observation's ``angle_names`` entries)."""
        stop, n_s = self._stop(params), len(self.table.steerable)
        values = row[self._angle_index].tolist()
        return np.array([min(max(v, -stop), stop) if k < n_s else v for k, v in enumerate(values)])

    def _guess(self, row: Array, params: Any) -> Array:
        """The feed-forward inputs, repeated over the horizon: the generic IKM (``agents.table.drive_commands``)
        of the reference twist (V^d, 0, ω^d) at the measured angles, steering rates 0 (on Table 2.1:
        φ̇3 = V^d / (r cos β), β̇ = 0; on the (2,0) table (V^d ± L ω^d) / r)."""
        speed = float(row[self.layout.index("reference_speed")])
        yaw_rate = float(row[self.layout.index("reference_yaw_rate")])
        nominal = self.geometry.nominal(params)
        names = (*self.geometry.steering_fields, *self.geometry.castor_fields)
        fields = dict(zip(names, self._start_angles(row, params).tolist(), strict=True))
        angles = measured_angles(scalar, self.geometry, fields, params)
        steering = [0.0] * len(self.table.steerable)
        if self.mode == "twist":  # η: the least-squares fit of Σ(β) η = (V^d, 0, ω^d), β̇_s = 0
            columns = kernel_columns(scalar, nominal.table, angles, nominal.scale)
            matrix = [[column[j] for column in columns] for j in range(3)]
            first = [*least_squares(scalar, matrix, [speed, 0.0, yaw_rate]), *steering]
        else:
            first = drive_commands(scalar, self.geometry, nominal, (speed, 0.0, yaw_rate), steering, angles, self.dt)
        first = np.nan_to_num(np.asarray(first, dtype=np.float64), nan=0.0, posinf=0.0, neginf=0.0)
        return np.clip(np.tile(first, self.horizon), np.tile(self._low, self.horizon),
                       np.tile(self._high, self.horizon))  # fmt: skip

    def actions_of(self, inputs: Array, row: Array, params: Any) -> Array:
        """The actuator commands [rad/s] of one stage's inputs: themselves (``"actions"``), or for ``"twist"`` the
        generic IKM (``agents.table.drive_commands``) of ᵐξ̇ = Σ(β) η at the measured angles with the rates β̇_s
        (``_twist_actions``, compiled once)."""
        if self.mode == "actions":
            return np.asarray(inputs, dtype=np.float64)
        function = self.__dict__.get("_twist_function")
        if function is None:  # the nominal parameters' structure is the robot's: one trace per controller
            function = self._twist_function = _compile_twist_actions(self, params)
        angles = self._start_angles(row, params).tolist()
        rates = function(scalar, [float(v) for v in inputs], angles, flatten(params))[0]
        return np.nan_to_num(np.asarray(rates, dtype=np.float64), nan=0.0, posinf=0.0, neginf=0.0)

    def _twist_actions(self, xp: Any, inputs: list[Any], angles: list[Any], params: Any) -> list[Any]:
        """``actions_of``'s commands for ``"twist"`` inputs (η, β̇_s) at the start ``angles`` (``_start_angles``'
        order), over ``xp``: the definition ``_compile_twist_actions`` traces."""
        delta_m = self.table.characteristics.delta_m
        nominal = self.geometry.nominal(params)
        names = (*self.geometry.steering_fields, *self.geometry.castor_fields)
        measured = measured_angles(xp, self.geometry, dict(zip(names, angles, strict=True)), params)
        columns = kernel_columns(xp, nominal.table, measured, nominal.scale)
        twist = twist_from_inputs(columns, list(inputs[:delta_m]))
        return drive_commands(xp, self.geometry, nominal, twist, list(inputs[delta_m:]), measured, self.dt)


def _compile_twist_actions(mpc: MPC, params: Any) -> Any:
    """``MPC._twist_actions`` traced once (``mobile_envs.compile.compile_groups``) into
    ``f(xp, inputs, angles, param_leaves) -> [rates]``: a few microseconds a period on floats instead of ~150."""
    from mobile_envs import compile as compiler

    leaves = flatten(params)

    def traced(xp: Any, inputs: Any, angles: Any, values: Any) -> list[list[Any]]:
        return [list(mpc._twist_actions(xp, list(inputs), list(angles), unflatten(params, iter(values))))]

    sizes = [mpc.width, len(mpc.robot_model.angle_names), len(leaves)]
    return compiler.compile_groups(traced, sizes, [True, True, False], name="twist_actions").function


def _check_count(name: str, value: int) -> int:
    """``value`` if it is an integer ≥ 1, else a ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)


def _code(report: SolveReport) -> int:
    if report.status == "held":
        return HELD
    return SOLVED if report.success else FAILED


def _row_params(params: Any, row: int) -> Any:
    """The nominal parameters of batch row ``row`` (fields may be arrays, one value per row; none: ``params``)."""
    if not any(np.ndim(value) for name, value in vars(params).items() if name != "table"):
        return params
    changes = {name: (float(np.asarray(value).reshape(-1)[row]) if np.ndim(value) else value)
               for name, value in vars(params).items()}  # fmt: skip
    return replace_unchecked(params, changes)
