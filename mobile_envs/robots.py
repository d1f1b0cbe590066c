"""Every robot is a wheel table: one robot class, a compiled posture model, integrators from structure.

``TableRobot(spec, table)`` runs the robot of a ``mobile_envs.wheels.WheelTable`` whose name,
parameters and limits ``mobile_envs.registry`` gives (``spec``). It holds no episode state:
every method takes the array namespace ``xp`` first and is elementwise, so the single env
(Python floats), the vector env (numpy arrays of shape (N,)) and the JAX env run it, and a
controller can evaluate it on its nominal parameters.

**State** z = (x, y, θ, β_s, β_c): the posture of O_m [m, m, rad], the steering angle of every
steerable wheel [rad] and the angle of every castor that is driven or steered [rad]. A passive
castor does not change how O_m moves (its no-slip row only sets its own β̇_c): not simulated.

**Action**: the driven wheels' φ̇ [rad/s], then the steered wheels' β̇ [rad/s], table order;
clipped to ±``drive_limit`` and ±``steering_limit`` (``limit``), and a steerable wheel's rate
reduced to land on its stop ±``steering_stop`` rather than pass it (``stop``).

**Model** (docs/math.md, "A wheel table as an env's plant"): the driven wheels' rates and the
steered castors' rates b fix u_m by A(β) u_m = b (least squares if over-actuated), then
ᵐξ̇ = Σ(β_s) u_m, ξ̇ = R(θ) ᵐξ̇, β̇_s = the steering rates, β̇_c = D(β_c) ᵐξ̇. It is written
once, elementwise (``_solve``, ``_twist``, ``_derivative`` below, over the rows and kernel of
``mobile_envs.wheels`` and the Cramer solve of ``mobile_envs.wheeled``), and compiled at
construction (``mobile_envs.compile``) into flat functions of the state, the rates and the
robot's lengths: the step of each integrator, ż, and (V, ω, ᵐẏ).

**Lengths.** The robot's lengths are its ``scaled_fields`` (``DiffDriveParams``: r, L;
``TricycleParams``: r, L, a; ``WheeledParams``: the table's ``scale``). Every length of the
table (ℓ, r, d of each wheel) must be one of them times a constant, or a constant; this is
found once by doubling each field (``length_map``). When a robot has one length field that
every length is proportional to (the table robots' ``scale``), the model is evaluated on the
table as given and its linear velocities multiplied by it (the model is homogeneous:
scaling every length scales ᵐẋ, ᵐẏ and leaves θ̇ and every angular rate).

**Integrators**, chosen from the table's structure, the default first:

- ``"exact"``, when the twist is constant over a period (no steerable wheel, no simulated
  castor: Σ and A do not depend on the state): O_m moves on the arc
  x⁺ = x + dt sinc(ω dt / 2) R(θ + ω dt / 2) (ᵐẋ, ᵐẏ), θ⁺ = θ + ω dt.
- ``"simpson"``, when one steering angle β is the only angle, A(β) does not depend on β (u_m is
  constant over the period) and the twist is Σ(β) u_m = P cos β + Q sin β + C (Table 2.1's
  structure; checked numerically at construction): with β = β0 + u t linear over the period,
  θ(t) = θ0 + t [(P_θ cos β(t/2) + Q_θ sin β(t/2)) sinc(u t / 2) + C_θ] is exact, and x, y by
  Simpson's rule on t = 0, dt/2, dt (local error O(dt⁵)).
- ``"gauss"``, when there are steerable wheels but no simulated castor: β(t) = β0 + u t is
  exact, so the twist is a known function of time and the four-node Gauss–Legendre method
  (order 8) is explicit (``_gauss_step``): four evaluations of the twist per period.
- ``"dopri5"``, when a castor is simulated: Dormand–Prince 5(4) steps, error-controlled per
  row (``CASTOR_TOLERANCE`` on each step's estimate, at most ``MAX_ATTEMPTS`` attempts;
  ``integrators.dopri5_attempt``). A driven castor's rates are not bounded by the limits
  (fighting wheels swing it at hundreds of rad/s, and the least-squares ω is unbounded where
  both castor arms of the (2,1) robot point at O_m), so no fixed sub-step count is exact.
- ``"rk4"`` and ``"euler"``, on request: RK4 takes n = ⌈dt / (CASTOR_STEP τ_min)⌉ equal
  sub-steps for a simulated castor, τ_min = min d / (r max |φ̇|) at the actuator limits, and
  n ≥ ⌈dt max|β̇| / STEERING_STEP⌉ for a steerable wheel (``substeps``).

docs/math.md ("A wheel table as an env's plant") gives each one's error against a fine reference.
"""

from __future__ import annotations

import dataclasses
import math
import operator
import types
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from mobile_envs import compile as compiler
from mobile_envs.backend import scalar
from mobile_envs.integrators import dopri5_attempt, euler_step, rk4_step
from mobile_envs.kinematics import wrap_angle
from mobile_envs.params import make_params, register_jax_pytrees, replace_unchecked, with_model_error
from mobile_envs.validation import check_choice, check_known_keys, check_range
from mobile_envs.wheels import WheelTable, kernel_columns

Value = Any

CASTOR_STEP = 1.0 / 8.0
"""RK4's sub-step (``integrator="rk4"``) as a fraction of the fastest simulated castor's time constant
d / v at the limits (not exact under fighting commands: docs/math.md, "Driven castors")."""
CASTOR_TOLERANCE = 5e-8
"""The error-controlled integrator's (``"dopri5"``) bound on each step's error estimate [m and rad]:
one period then equals a fine reference to 1e-6 m and 1e-6 rad (tests/mobile_envs/test_model.py)."""
CASTOR_TURN = 0.1
"""The error-controlled integrator's first guess of a step: at most this turn [rad] of any angle
at the rate it has at the step's start (``integrators.dopri5_attempt``)."""
MAX_ATTEMPTS = 256
"""The error-controlled integrator's attempts per period (accepted and rejected steps); the last
one is accepted whatever its error, so that a period always ends (docs/math.md, "Driven castors")."""
FLOAT_ROWS = 4
"""Rows at most which an error-controlled attempt runs row by row on Python floats (``backend.scalar``: the same
bits as numpy's): numpy's cost per call, paid once per operation of the model, is that of ~10 rows on floats."""

GAUSS_STAGES = 4
"""The Gauss–Legendre collocation's nodes per period (``TableRobot._gauss_step``; order 2 × this)."""


def gauss_legendre(stages: int) -> tuple[tuple[float, ...], tuple[float, ...], tuple[tuple[float, ...], ...]]:
    """The Gauss–Legendre method's nodes c_i on [0, 1], weights b_i and a_ij = ∫₀^{c_i} ℓ_j (ℓ_j the
    Lagrange polynomials through the nodes): Butcher's tableau of the collocation method of order 2 s."""
    roots, weights = np.polynomial.legendre.leggauss(stages)
    c = 0.5 * (roots + 1.0)
    rows = []
    for i in range(stages):
        row = []
        for j in range(stages):
            others = np.delete(c, j)
            basis = np.poly1d(np.poly(others)) / np.prod(c[j] - others)
            row.append(float(basis.integ()(c[i])))
        rows.append(tuple(row))
    return tuple(float(v) for v in c), tuple(float(v) for v in 0.5 * weights), tuple(rows)


GAUSS_C, GAUSS_B, GAUSS_A = gauss_legendre(GAUSS_STAGES)
STEERING_STEP = 0.1
"""RK4's sub-step as a bound on the steering angles' change [rad] (max|β̇| h ≤ this)."""
SIDEWAYS_TOLERANCE = 1e-9
"""|ᵐẏ| per unit u_m [m/s] below which a kernel column counts as having no lateral motion."""
STRUCTURE_TOLERANCE = 1e-10
"""Relative tolerance of the numeric structure checks (A independent of β, Σ linear in cos β, sin β)."""


class DiffDriveState(NamedTuple):
    """Posture of the (2,0) robot: O_m = (x, y) [m], heading θ [rad]."""

    x: Value
    y: Value
    theta: Value


class TricycleState(NamedTuple):
    """Configuration of the (1,1) robot: O_m = (x, y) [m], heading θ [rad], steering angle β [rad]."""

    x: Value
    y: Value
    theta: Value
    steering_angle: Value


class TableRobot:
    """The robot of a wheel table (module docstring): state, action, limits, the compiled model.

    Args:
        spec: the robot's ``mobile_envs.registry.RobotSpec`` (name, parameters, limits).
        table: its ``WheelTable`` (default: the spec's table at the default parameters).
        defaults: its parameters at their defaults (default: ``spec.params_class()``, or
            ``WheeledParams(table)``).
    """

    def __init__(self, spec: Any, table: WheelTable | None = None, defaults: Any = None) -> None:
        self.spec = spec
        self.name = spec.name
        self.params_class = spec.params_class
        if defaults is None:
            defaults = spec.params_class(table) if table is not None else spec.params_class()
        self.defaults = defaults
        self.table = table if table is not None else spec.table_of(defaults)
        table = self.table
        self.robot_type = table.characteristics.robot_type
        self.scaled_fields = tuple(spec.scaled_fields)
        self.model_error_fields = tuple(spec.model_error_fields)
        steerable, castors = table.steerable, table.castors
        self.state_castors = tuple(i for i in castors if i in table.driven or i in table.steered)
        single = len(steerable) == 1
        self.angle_names = tuple("steering_angle" if single else f"steering_angle_{i}" for i in steerable) + tuple(
            f"castor_angle_{i}" for i in self.state_castors
        )
        self.State = spec.state_class or state_class(self.angle_names)
        if tuple(self.State._fields) != ("x", "y", "theta", *self.angle_names):
            raise ValueError(f"{spec.name}: state class {self.State.__name__} does not match the table's angles")
        table_actions = tuple(f"wheel_speed_{i}" for i in table.driven) + tuple(
            f"steering_rate_{i}" for i in table.steered
        )
        self.action_names = tuple(spec.action_names or table_actions)
        self.n_actions = len(self.action_names)
        if len(table_actions) != self.n_actions:
            raise ValueError(f"{spec.name}: {self.n_actions} action names for {len(table_actions)} actuators")
        self.action_units = ("rad/s",) * self.n_actions
        self.slipping = (True,) * len(table.driven) + (False,) * len(table.steered)
        self.constant_twist = not steerable and not self.state_castors
        self._steering_places = tuple(len(table.driven) + table.steered.index(i) for i in steerable)
        self._steered_castors = tuple(
            (k, len(table.driven) + table.steered.index(i))
            for k, i in enumerate(self.state_castors)
            if i in table.steered
        )
        self._lengths_map = length_map(spec, defaults, table)
        self.homogeneous = len(self.scaled_fields) == 1 and all(
            not isinstance(v, float) or v == 0.0 for entry in self._lengths_map for v in entry.values()
        )
        get = operator.attrgetter(*self.scaled_fields)
        self._lengths = get if len(self.scaled_fields) > 1 else (lambda params: (get(params),))
        self.lateral = self._moves_sideways()
        self._measured_fields = (("lateral_speed", "m/s"),) * self.lateral + tuple((n, "rad") for n in self.angle_names)
        self.simpson = self._simpson_structure()
        if self.constant_twist:
            self.integrators: tuple[str, ...] = ("exact", "rk4", "euler")
        elif self.simpson:
            self.integrators = ("simpson", "rk4", "euler")
        elif self.state_castors:
            self.integrators = ("dopri5", "rk4", "euler")
        elif self.table.steerable:
            self.integrators = ("gauss", "rk4", "euler")
        else:
            self.integrators = ("rk4", "euler")
        self._compile()
        self._substeps_cache: dict[tuple[float, float], int] = {}

    def __reduce__(self) -> tuple:
        """Pickled by name (its compiled functions are rebuilt, from the cache, when unpickled)."""
        from mobile_envs import registry

        return registry.make_robot, (self.name,)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, {self.table.title}, type {self.robot_type})"

    # -- the model, written once, elementwise (traced by mobile_envs.compile) --------------------
    def _wheels(self, lengths: Sequence[Value]) -> list[Any]:
        """The wheels with their lengths from the length fields (unit lengths when ``homogeneous``)."""
        if self.homogeneous:
            lengths = (1.0,)
        wheels = []
        for wheel, entry in zip(self.table.wheels, self._lengths_map, strict=True):
            values = {
                attr: (value if isinstance(value, float) else value[0] * lengths[value[1]])
                for attr, value in entry.items()
            }
            wheels.append(dataclasses.replace(wheel, **values) if values else wheel)
        return wheels

    def _kernel_view(self, wheels: Sequence[Any]) -> Any:
        table = self.table
        return types.SimpleNamespace(
            characteristics=table.characteristics, kernel_sign=table.kernel_sign, kernel_rows=table.kernel_rows,
            star=table.star, wheels=tuple(wheels),
        )  # fmt: skip

    def wheel_angles(self, state: Any) -> list[Value]:
        """β of every wheel in table order: the state's for steerable and simulated castors, the table's else."""
        angles: list[Value] = [wheel.beta for wheel in self.table.wheels]
        for k, i in enumerate((*self.table.steerable, *self.state_castors)):
            angles[i] = state[3 + k]
        return angles

    def _solve(self, xp: Any, wheels: Sequence[Any], angles: Sequence[Value], rates: Sequence[Value]) -> tuple:
        """(Σ's columns, u_m): A(β) u_m = b by ``least_squares`` (``mobile_envs.wheeled``)."""
        from mobile_envs.wheeled import dot, least_squares
        from mobile_envs.wheels import castor_rate_row, wheel_rate_row

        table = self.table
        columns = kernel_columns(xp, self._kernel_view(wheels), angles)
        rows = [wheel_rate_row(xp, wheels[i], angles[i]) for i in table.driven]
        targets = list(rates[: len(table.driven)])
        for k, place in self._steered_castors:
            i = self.state_castors[k]
            rows.append(castor_rate_row(xp, wheels[i], angles[i]))
            targets.append(rates[place])
        matrix = [[dot(row, column) for column in columns] for row in rows]
        return columns, least_squares(xp, matrix, targets)

    def _twist(self, xp: Any, angles: Sequence[Value], rates: Sequence[Value], lengths: Sequence[Value]) -> tuple:
        """(ᵐẋ, ᵐẏ, θ̇, β̇_c of each simulated castor) for the rates at the wheels' ``angles``."""
        from mobile_envs.wheeled import dot, twist_from_inputs
        from mobile_envs.wheels import castor_rate_row

        wheels = self._wheels(lengths)
        columns, inputs = self._solve(xp, wheels, angles, rates)
        twist = twist_from_inputs(columns, inputs)
        castors = [dot(castor_rate_row(xp, wheels[i], angles[i]), twist) for i in self.state_castors]
        forward, lateral, yaw_rate = twist
        if self.homogeneous:
            forward, lateral = lengths[0] * forward, lengths[0] * lateral
        return (forward, lateral, yaw_rate, *castors)

    def _derivative(self, xp: Any, state: Any, applied: Sequence[Value], lengths: Sequence[Value]) -> Any:
        """ż = (R(θ) ᵐξ̇, β̇_s, β̇_c)."""
        forward, lateral, yaw_rate, *castors = self._twist(xp, self.wheel_angles(state), applied, lengths)
        cos, sin = xp.cos(state.theta), xp.sin(state.theta)
        steering = [applied[place] for place in self._steering_places]
        return self.State(cos * forward - sin * lateral, sin * forward + cos * lateral, yaw_rate, *steering, *castors)

    def _wrap(self, xp: Any, new: Sequence[Value]) -> Any:
        """θ and the castors' angles wrapped to (−π, π] (the steering angles stay within their stops)."""
        n_s = len(self.table.steerable)
        castors = [wrap_angle(xp, angle) for angle in new[3 + n_s :]]
        return self.State(new[0], new[1], wrap_angle(xp, new[2]), *new[3 : 3 + n_s], *castors)

    def _exact_step(self, xp: Any, state: Any, applied: Sequence[Value], lengths: Sequence[Value], dt: Value) -> Any:
        """The arc of a constant twist (module docstring)."""
        forward, lateral, yaw_rate = self._twist(xp, self.wheel_angles(state), applied, lengths)
        half = (0.5 * dt) * yaw_rate
        zero = half == 0.0
        chord = dt * ((xp.sin(half) + zero) / (half + zero))  # dt sinc(ω dt / 2), as kinematics.sinc
        middle = state.theta + half
        cos, sin = xp.cos(middle), xp.sin(middle)
        x = state.x + chord * (cos * forward - sin * lateral)
        y = state.y + chord * (sin * forward + cos * lateral)
        return self.State(x, y, wrap_angle(xp, state.theta + 2.0 * half))

    def _simpson_coefficients(self, xp: Any, rates: Sequence[Value], lengths: Sequence[Value]) -> list[tuple]:
        """(P, Q, C) of each twist component: Σ(β) u_m = P cos β + Q sin β + C, u_m solved at β = 0."""
        from mobile_envs.wheeled import twist_from_inputs

        (i,) = self.table.steerable
        wheels = self._wheels(lengths)

        def angles(beta: float) -> list[Value]:
            values: list[Value] = [wheel.beta for wheel in self.table.wheels]
            values[i] = beta
            return values

        _, inputs = self._solve(xp, wheels, angles(0.0), rates)
        twists = [
            twist_from_inputs(kernel_columns(xp, self._kernel_view(wheels), angles(beta)), inputs)
            for beta in (0.0, 0.5 * math.pi, math.pi, -0.5 * math.pi)
        ]
        out = []
        for j in range(3):
            t0, t1, t2, t3 = (t[j] for t in twists)
            p, q, c = 0.5 * (t0 - t2), 0.5 * (t1 - t3), 0.5 * (t0 + t2)
            if self.homogeneous and j < 2:
                p, q, c = lengths[0] * p, lengths[0] * q, lengths[0] * c
            out.append((p, q, c))
        return out

    def _simpson_step(self, xp: Any, state: Any, applied: Sequence[Value], lengths: Sequence[Value], dt: Value) -> Any:
        """Exact β and θ, Simpson's rule for x and y (module docstring)."""
        (px, qx, cx), (py, qy, cy), (pt, qt, ct) = self._simpson_coefficients(xp, applied, lengths)
        rate = applied[self._steering_places[0]]
        beta = state[3]
        quarter = (0.25 * dt) * rate  # u dt / 4
        cos0, sin0 = xp.cos(beta), xp.sin(beta)
        cos4, sin4 = xp.cos(quarter), xp.sin(quarter)
        cos2, sin2 = cos4 * cos4 - sin4 * sin4, 2.0 * sin4 * cos4  # of u dt / 2
        zero = quarter == 0.0  # sinc(a) = (sin a + [a = 0]) / (a + [a = 0]), as kinematics.sinc
        sinc4 = (sin4 + zero) / (quarter + zero)
        sinc2 = (sin2 + zero) / (2.0 * quarter + zero)
        cos_q, sin_q = cos0 * cos4 - sin0 * sin4, sin0 * cos4 + cos0 * sin4  # β(dt/4)
        cos_mid, sin_mid = cos0 * cos2 - sin0 * sin2, sin0 * cos2 + cos0 * sin2  # β(dt/2)
        cos_end, sin_end = cos_mid * cos2 - sin_mid * sin2, sin_mid * cos2 + cos_mid * sin2  # β(dt)
        theta_mid = state.theta + (0.5 * dt) * ((pt * cos_q + qt * sin_q) * sinc4 + ct)
        theta_end = state.theta + dt * ((pt * cos_mid + qt * sin_mid) * sinc2 + ct)
        nodes = ((cos0, sin0, state.theta, 1.0), (cos_mid, sin_mid, theta_mid, 4.0), (cos_end, sin_end, theta_end, 1.0))
        dx, dy = 0.0, 0.0
        for c, s, heading, weight in nodes:  # Simpson's weights 1, 4, 1
            forward, lateral = px * c + qx * s + cx, py * c + qy * s + cy
            cos, sin = xp.cos(heading), xp.sin(heading)
            dx = dx + weight * (cos * forward - sin * lateral)
            dy = dy + weight * (sin * forward + cos * lateral)
        sixth = dt / 6.0
        return self.State(state.x + sixth * dx, state.y + sixth * dy, wrap_angle(xp, theta_end), beta + dt * rate)

    def _gauss_step(self, xp: Any, state: Any, applied: Sequence[Value], lengths: Sequence[Value], dt: Value) -> Any:
        """Gauss–Legendre collocation (``GAUSS_STAGES`` nodes, order 8) of a twist known as a function of time.

        With no simulated castor the steering angles are β(t) = β0 + u t exactly, so the body twist
        (ᵐẋ, ᵐẏ, ω)(t) = Σ(β(t)) u_m(β(t)) does not depend on (x, y, θ): the stages of the
        implicit Gauss method are explicit. At the nodes t_i = c_i dt: θ_i = θ0 + dt Σ_j a_ij ω_j,
        then θ⁺ = θ0 + dt Σ b_i ω_i and (x, y)⁺ = (x, y) + dt Σ b_i R(θ_i) (ᵐẋ, ᵐẏ)_i
        (``GAUSS_C``, ``GAUSS_A``, ``GAUSS_B``): ``GAUSS_STAGES`` evaluations of the twist per period.
        """
        n_s = len(self.table.steerable)
        rates = [applied[place] for place in self._steering_places]
        twists = []
        for c in GAUSS_C:
            angles = [beta + (c * dt) * rate for beta, rate in zip(state[3 : 3 + n_s], rates, strict=True)]
            node = self.State(state.x, state.y, state.theta, *angles, *state[3 + n_s :])
            twists.append(self._twist(xp, self.wheel_angles(node), applied, lengths))
        x, y = state.x, state.y
        for row, b, (forward, lateral, _, *_) in zip(GAUSS_A, GAUSS_B, twists, strict=True):
            heading = state.theta + dt * sum(a * twist[2] for a, twist in zip(row, twists, strict=True))
            cos, sin = xp.cos(heading), xp.sin(heading)
            x = x + (b * dt) * (cos * forward - sin * lateral)
            y = y + (b * dt) * (sin * forward + cos * lateral)
        theta = state.theta + dt * sum(b * twist[2] for b, twist in zip(GAUSS_B, twists, strict=True))
        steering = [beta + dt * rate for beta, rate in zip(state[3 : 3 + n_s], rates, strict=True)]
        return self.State(x, y, wrap_angle(xp, theta), *steering, *state[3 + n_s :])

    # -- compilation -----------------------------------------------------------------------------
    def _compile(self) -> None:
        """The flat functions of the model (``mobile_envs.compile``), cached by the table's structure."""
        state_names = list(self.State._fields)
        rates = [f"u{k}" for k in range(self.n_actions)]
        lengths = [f"p{k}" for k in range(len(self.scaled_fields))]
        n_state = len(state_names)
        key = (self.table.wheels, tuple(map(tuple, (sorted(e.items()) for e in self._lengths_map))), self.homogeneous,
               tuple(self.State._fields), self.n_actions)  # fmt: skip

        def split(args: Sequence[Any]) -> tuple:
            state = self.State(*args[:n_state])
            return state, tuple(args[n_state : n_state + self.n_actions]), tuple(args[n_state + self.n_actions :])

        def step_of(body: Any) -> Any:
            def function(xp: Any, *args: Any) -> Any:
                state, applied, rest = split(args)
                return body(xp, state, applied, rest[:-1], rest[-1])

            return function

        def derivative(xp: Any, *args: Any) -> Any:
            state, applied, rest = split(args)
            return self._derivative(xp, state, applied, rest)

        def velocities(xp: Any, *args: Any) -> Any:
            state, applied, rest = split(args)
            forward, lateral, yaw_rate, *_ = self._twist(xp, self.wheel_angles(state), applied, rest)
            return (forward, yaw_rate, lateral) if self.lateral else (forward, yaw_rate)

        def rk4(xp: Any, state: Any, applied: Any, rest: Any, dt: Any) -> Any:
            return rk4_step(xp, self._derivative, state, applied, rest, dt)

        def euler(xp: Any, state: Any, applied: Any, rest: Any, dt: Any) -> Any:
            return euler_step(xp, self._derivative, state, applied, rest, dt)

        def dopri5(xp: Any, *args: Any) -> Any:
            state, applied, rest = split(args)
            first = self.State(*rest[-n_state - 4 : -4])
            elapsed, h, dt, force = rest[-4:]
            new, elapsed, h, rate = dopri5_attempt(
                xp, self._derivative, state, applied, rest[: -n_state - 4], elapsed, h, dt, CASTOR_TOLERANCE, force,
                CASTOR_TURN, 2, first,
            )  # fmt: skip
            return (*new, elapsed, h, *rate)

        names = [*state_names, *rates, *lengths]
        stepped = [*names, "dt"]
        self._functions = {
            "derivative": compiler.compiled((key, "derivative"), derivative, names, state_names),
            "velocities": compiler.compiled((key, "velocities"), velocities, names, state_names),
            "rk4": compiler.compiled((key, "rk4"), step_of(rk4), stepped, state_names),
            "euler": compiler.compiled((key, "euler"), step_of(euler), stepped, state_names),
        }
        if self.constant_twist:
            self._functions["exact"] = compiler.compiled(
                (key, "exact"), step_of(self._exact_step), stepped, state_names
            )
        if "dopri5" in self.integrators:
            self._functions["dopri5"] = compiler.compiled(
                ((key, CASTOR_TOLERANCE, CASTOR_TURN), "dopri5"),
                dopri5,
                [*names, *(f"k_{name}" for name in state_names), "elapsed", "h", "dt", "force"],
                state_names,
            )
        if "gauss" in self.integrators:
            self._functions["gauss"] = compiler.compiled(
                (key, "gauss"), step_of(self._gauss_step), stepped, state_names
            )
        if self.simpson:
            self._functions["simpson"] = compiler.compiled(
                (key, "simpson"), step_of(self._simpson_step), stepped, state_names
            )
        self.compile_key = key

    def source(self, function: str) -> str:
        """The generated Python source of one compiled function (``"rk4"``, ``"derivative"``, ...)."""
        if function == "dopri5":
            return compiler.source(((self.compile_key, CASTOR_TOLERANCE, CASTOR_TURN), function))
        return compiler.source((self.compile_key, function))

    # -- the structure checks (numeric, at the default parameters) -------------------------------
    def _moves_sideways(self) -> bool:
        """Whether Σ(β_s) has a lateral entry (beyond round-off) at the table's angles or turned by 0.5, −1 rad."""
        for turn in (0.0, 0.5, -1.0):
            angles = [wheel.beta + turn * (wheel.kind == "steerable") for wheel in self.table.wheels]
            if any(abs(column[1]) > SIDEWAYS_TOLERANCE for column in kernel_columns(math, self.table, angles)):
                return True
        return False

    def _simpson_structure(self) -> bool:
        """Table 2.1's structure: one steerable wheel, no simulated castor, A(β) constant, Σ linear in cos β, sin β."""
        if len(self.table.steerable) != 1 or self.state_castors:
            return False
        (i,) = self.table.steerable
        lengths = tuple(float(v) for v in self._lengths(self.defaults))
        wheels = self._wheels(lengths)
        rng = np.random.default_rng(1)
        rates = [float(v) for v in rng.uniform(-1.0, 1.0, size=self.n_actions)]

        def at(beta: float) -> tuple[list[float], list[float]]:
            angles = [wheel.beta for wheel in self.table.wheels]
            angles[i] = beta
            columns, inputs = self._solve(math, wheels, angles, rates)
            return [v for column in columns for v in column], list(inputs)

        base = {beta: at(beta)[0] for beta in (0.0, 0.5 * math.pi, math.pi, -0.5 * math.pi)}
        inputs0 = at(0.0)[1]
        for beta in rng.uniform(-math.pi, math.pi, size=5):
            columns, inputs = at(float(beta))
            scale = 1.0 + max(abs(v) for v in inputs0)
            if any(abs(a - b) > STRUCTURE_TOLERANCE * scale for a, b in zip(inputs, inputs0, strict=True)):
                return False
            for k, value in enumerate(columns):
                t0, t1, t2, t3 = (base[b][k] for b in base)
                fit = 0.5 * (t0 - t2) * math.cos(beta) + 0.5 * (t1 - t3) * math.sin(beta) + 0.5 * (t0 + t2)
                if abs(fit - value) > STRUCTURE_TOLERANCE * (1.0 + abs(value)):
                    return False
        return True

    # -- parameters ------------------------------------------------------------------------------
    def param_names(self) -> tuple[str, ...]:
        """The keyword overrides an env takes for this robot (its parameter class's numeric fields)."""
        return tuple(name for name in self.params_class.__dataclass_fields__ if name != "table")

    def make_params(self, overrides: Mapping[str, Any]) -> Any:
        """The robot's parameters with keyword overrides (real numbers)."""
        if "table" not in self.params_class.__dataclass_fields__:
            return make_params(self.params_class, dict(overrides))
        check_known_keys(f"{self.params_class.__name__} parameters", overrides, self.param_names())
        params = make_params(self.params_class, {"table": self.table, **overrides}, skip=("table",))
        stop = getattr(params, self.spec.steering_stop)
        for i in self.table.steerable:
            if abs(self.table.wheels[i].beta) > stop:
                raise ValueError(
                    f"{self.table.label(i)} beta must be within the steering stops ±{self.spec.steering_stop} = "
                    f"±{stop:g} rad, got {self.table.wheels[i].beta!r}"
                )
        return params

    def nominal_params(self, params: Any, model_error: Value) -> Any:
        """The controllers' parameters: ``model_error_fields`` × (1 + ε) (elementwise; JAX-traceable)."""
        _register_if_jax(model_error)
        return with_model_error(params, model_error)

    def true_params(self, params: Any, plant_scale: Value) -> Any:
        """The true plant's parameters: every length (``scaled_fields``) × (1 + δ) (elementwise; JAX-traceable)."""
        _register_if_jax(plant_scale)
        factor = 1.0 + plant_scale
        return replace_unchecked(params, {name: getattr(params, name) * factor for name in self.scaled_fields})

    def action_high(self, params: Any) -> tuple[Value, ...]:
        """Upper actuator bounds [rad/s]: ``drive_limit`` per driven wheel, ``steering_limit`` per steered one."""
        drive, steer = getattr(params, self.spec.drive_limit), None
        if self.table.steered:
            steer = getattr(params, self.spec.steering_limit)
        return (drive,) * len(self.table.driven) + (steer,) * len(self.table.steered)

    def check_integrator(self, integrator: str) -> str:
        """``integrator`` if the robot has it (``integrators``), else a ValueError listing them."""
        return check_choice("integrator", integrator, self.integrators)

    def substeps(self, dt: float, params: Any) -> int:
        """RK4's sub-steps per period (module docstring): the larger of ⌈dt / (CASTOR_STEP τ_min)⌉,
        τ_min = min d / v over the simulated castors at the actuator limits (v = r max|φ̇| of a driven
        castor; the fastest driven rim for a steered one), and ⌈dt max|β̇| / STEERING_STEP⌉.

        Neither changes with ``plant_scale`` or ε (d and r scale alike); the limits are read from
        ``params`` when they are numbers, else (JAX tracers) from the defaults.
        """
        if not self.state_castors and not self.table.steerable:
            return 1
        limits = []
        for name in (self.spec.drive_limit, self.spec.steering_limit):
            value = getattr(params, name, None)
            try:
                limits.append(float(np.max(value)))
            except Exception:  # a traced value (or a robot without steering): the default limit
                limits.append(float(getattr(self.defaults, name, 0.0) or 0.0))
        key = (float(dt), *limits)
        if key not in self._substeps_cache:
            drive, steering = limits
            wheels = self._wheels(tuple(float(v) for v in self._lengths(self.defaults)))
            fastest = max(wheels[i].radius for i in self.table.driven) * drive  # the fastest rim [m/s]
            rates = [(wheels[i].radius * drive if i in self.table.driven else fastest) / wheels[i].d
                     for i in self.state_castors]  # fmt: skip
            n = max([1] + [math.ceil(dt * rate / CASTOR_STEP - 1e-9) for rate in rates])
            if self.table.steerable:
                n = max(n, math.ceil(dt * steering / STEERING_STEP - 1e-9))
            self._substeps_cache[key] = n
        return self._substeps_cache[key]

    # -- the protocol --------------------------------------------------------------------------------
    def limit(self, xp: Any, action: tuple, params: Any) -> tuple:
        """The command clipped to ±``action_high``."""
        return clip_actions(xp, action, self.action_high(params))

    def stop(self, xp: Any, state: Any, rates: tuple, params: Any, dt: float) -> tuple:
        """The steerable wheels' rates reduced to land on ±``steering_stop`` rather than pass it."""
        if not self._steering_places:
            return rates
        rates = list(rates)
        stop = getattr(params, self.spec.steering_stop)
        for k, place in enumerate(self._steering_places):
            rates[place] = steering_rate_to_stop(xp, rates[place], state[3 + k], stop, dt)
        return tuple(rates)

    def saturate(self, xp: Any, state: Any, action: tuple, params: Any, dt: float) -> tuple:
        """What the actuators deliver for ``action``: ``limit``, then ``stop``."""
        return self.stop(xp, state, self.limit(xp, action, params), params, dt)

    def velocities(self, xp: Any, state: Any, rates: tuple, params: Any) -> tuple[Value, ...]:
        """(V = ᵐẋ [m/s], ω [rad/s]) of O_m, and ᵐẏ [m/s] if the robot moves sideways (``lateral``)."""
        xp = scalar if xp is math else xp  # ``math`` lacks ``where``: its floats run on backend.scalar
        return self._functions["velocities"](xp, *state, *rates, *self._lengths(params))

    def twist_of(self, xp: Any, state: Any, rates: tuple, params: Any) -> tuple[Value, Value, Value]:
        """ᵐξ̇ = (ᵐẋ [m/s], ᵐẏ [m/s], θ̇ [rad/s]) for the actuators' ``rates`` at ``state``."""
        xp = scalar if xp is math else xp
        values = self._functions["velocities"](xp, *state, *rates, *self._lengths(params))
        return (values[0], values[2], values[1]) if self.lateral else (values[0], 0.0 * values[0], values[1])

    def derivative(self, xp: Any, state: Any, applied: tuple, params: Any) -> Any:
        """ż, a ``State`` of rates."""
        xp = scalar if xp is math else xp
        return self.State(*self._functions["derivative"](xp, *state, *applied, *self._lengths(params)))

    def advance(self, xp: Any, state: Any, applied: tuple, params: Any, dt: float, integrator: str) -> Any:
        """The state ``dt`` seconds later with the delivered rates held, by ``integrator``; θ (and castors) wrapped."""
        xp = scalar if xp is math else xp
        lengths = self._lengths(params)
        if integrator == "dopri5":
            return self._wrap(xp, self._error_controlled(xp, state, applied, lengths, dt))
        if integrator == "rk4" or integrator == "euler":
            n = self.substeps(dt, params) if integrator == "rk4" else 1
            step, h = self._functions[integrator], dt / n
            if n > 1 and getattr(xp, "__name__", "") == "jax.numpy":  # a traced loop, not n unrolled copies
                import jax

                def body(_: Any, fields: tuple) -> tuple:
                    return tuple(step(xp, *fields, *applied, *lengths, h))

                start = tuple(xp.asarray(value) for value in state)
                return self._wrap(xp, jax.lax.fori_loop(0, n, body, start))
            for _ in range(n):
                state = step(xp, *state, *applied, *lengths, h)
            return self._wrap(xp, state)
        return self.State(*self._functions[integrator](xp, *state, *applied, *lengths, dt))

    def _error_controlled(self, xp: Any, state: Any, applied: tuple, lengths: tuple, dt: float) -> Any:
        """One period by Dormand–Prince 5(4) steps, each row's own (``integrators.dopri5_attempt``).

        Every row starts with the whole period as its trial step and makes at most
        ``MAX_ATTEMPTS`` attempts, each carrying f(z) on to the next (FSAL: six new evaluations of
        ż per attempt after the first). The loop stops when every row has reached ``dt`` (a row
        that has is left unchanged by further attempts, so a row's result does not depend on its
        batch: the single env and the vector env agree bit for bit); under JAX a ``while_loop``.
        """
        attempt, n = self._functions["dopri5"], len(state)
        zero = 0.0 * state.x
        elapsed, h = zero, zero + dt
        if xp is np and np.broadcast(*state, *applied, *lengths).ndim <= 1:
            return self._error_controlled_rows(state, applied, lengths, dt)
        rates = tuple(self._functions["derivative"](xp, *state, *applied, *lengths))
        if getattr(xp, "__name__", "") == "jax.numpy":
            import jax

            def cond(carry: tuple) -> Any:
                return (carry[0] < MAX_ATTEMPTS) & xp.any(carry[2] < dt)

            def body(carry: tuple) -> tuple:
                k, fields, elapsed, h, rates = carry
                force = xp.where(k == MAX_ATTEMPTS - 1, 1.0, 0.0)
                out = attempt(xp, *fields, *applied, *lengths, *rates, elapsed, h, dt, force)
                return k + 1, tuple(out[:n]), out[n], out[n + 1], tuple(out[n + 2 :])

            start = (
                0,
                tuple(map(xp.asarray, state)),
                xp.asarray(elapsed),
                xp.asarray(h),
                tuple(map(xp.asarray, rates)),
            )
            return self.State(*jax.lax.while_loop(cond, body, start)[1])
        fields = tuple(state)
        for k in range(MAX_ATTEMPTS):
            force = 1.0 if k == MAX_ATTEMPTS - 1 else 0.0
            out = attempt(xp, *fields, *applied, *lengths, *rates, elapsed, h, dt, force)
            fields, elapsed, h, rates = out[:n], out[n], out[n + 1], out[n + 2 :]
            if xp is scalar:
                if dt - elapsed <= 0.0:
                    break
            elif bool(xp.all(dt - elapsed <= 0.0)):
                break
        return self.State(*fields)

    def _error_controlled_rows(self, state: Any, applied: tuple, lengths: tuple, dt: float) -> Any:
        """``_error_controlled`` on numpy rows: each attempt only on the rows that have not reached ``dt``
        (the same operations per row as on all of them, so the rows equal the single env's)."""
        attempt, n = self._functions["dopri5"], len(state)
        shape = np.broadcast(*state, *applied, *lengths).shape
        fields = [np.array(np.broadcast_to(value, shape)) for value in state]
        applied = tuple(np.broadcast_to(u, shape) for u in applied)
        lengths = tuple(np.broadcast_to(p, shape) for p in lengths)
        rates = [
            np.array(np.broadcast_to(v, shape)) for v in self._functions["derivative"](np, *fields, *applied, *lengths)
        ]
        elapsed = np.zeros_like(fields[0])
        h = elapsed + dt
        everything = not shape
        index: Any = () if everything else np.arange(elapsed.size)

        def take(value: Any) -> Any:
            return value if everything else value[index]

        columns = (*fields, elapsed, h, *rates)
        for k in range(MAX_ATTEMPTS):
            force = 1.0 if k == MAX_ATTEMPTS - 1 else 0.0
            if not everything and index.size <= FLOAT_ROWS:  # the last few rows on floats: the same bits, less cost
                for row in index.tolist():
                    values = [float(value[row]) for value in (*fields, *applied, *lengths, *rates, elapsed, h)]
                    for field, value in zip(columns, attempt(scalar, *values, dt, force), strict=True):
                        field[row] = value
                index = index[dt - elapsed[index] > 0.0]
                if index.size == 0:
                    break
                continue
            out = attempt(
                np, *map(take, fields), *map(take, applied), *map(take, lengths), *map(take, rates),
                take(elapsed), take(h), dt, force,
            )  # fmt: skip
            for field, value in zip(columns, out, strict=True):
                field[index] = value
            if everything:
                if bool(np.all(dt - elapsed <= 0.0)):
                    break
                continue
            index = index[dt - out[n] > 0.0]
            if index.size == 0:
                break
        return self.State(*fields)

    def closed_form_step(self, xp: Any, state: Any, applied: tuple, params: Any, dt: float) -> Any:
        """One period by the robot's default integrator (``integrators[0]``)."""
        return self.advance(xp, state, applied, params, dt, self.integrators[0])

    # -- what the task and the renderer read --------------------------------------------------------
    def initial_angles(self, zero: Value, steering_angle: Any = None) -> tuple[Value, ...]:
        """The state's angles after a reset: the table's β (or ``steering_angle``, one value or one
        per steerable wheel), the castors' wrapped to (−π, π]."""
        steering = [self.table.wheels[i].beta for i in self.table.steerable]
        if steering_angle is not None:
            steering = (
                list(steering_angle) if isinstance(steering_angle, (tuple, list)) else [steering_angle] * len(steering)
            )
        castors = [wrap_angle(math, self.table.wheels[i].beta) for i in self.state_castors]
        return tuple(zero + value for value in (*steering, *castors))

    def check_steering_angle(self, value: Any, limit: float) -> Any:
        """The reset option ``steering_angle`` [rad] within the stops ±``limit``: one angle (a float
        with one steerable wheel), or one per steerable wheel (a tuple)."""
        count = len(self.table.steerable)
        if count == 1 and not isinstance(value, (tuple, list)):
            return check_range("steering_angle", value, -limit, limit, "rad")
        values = list(value) if isinstance(value, (tuple, list)) else [value] * count
        if len(values) != count:
            raise ValueError(
                f"the reset option steering_angle must be one angle or {count} (one per steerable wheel), got {value!r}"
            )
        return tuple(check_range("steering_angle", v, -limit, limit, "rad") for v in values)

    def measured_fields(self) -> tuple[tuple[str, str], ...]:
        """The observation's (name, unit) entries after V and ω: ``lateral_speed`` (if ``lateral``), the angles."""
        return self._measured_fields

    def measured(self, state: Any, lateral_speed: Value) -> list[Value]:
        """The observation's entries after V and ω: ᵐẏ (if ``lateral``) and the state's angles."""
        return [lateral_speed] * self.lateral + list(state[3:])

    def wheel_poses(self, state: Any, params: Any) -> list[tuple[float, float, float, float]]:
        """Per wheel, for drawing: (x [m], y [m]) of its contact point in the mobile frame, its plane's angle ψ [rad]
        and its radius [m] (at ``params``' lengths, floats or arrays of one row); passive castors at their
        table angle."""
        lengths = tuple(float(np.max(v)) for v in self._lengths(params))
        wheels = self._wheels(lengths)
        scale = lengths[0] if self.homogeneous else 1.0
        poses = []
        for wheel, beta in zip(wheels, self.wheel_angles(state), strict=True):
            beta = float(beta)
            x = scale * (wheel.ell * math.cos(wheel.alpha) + wheel.d * math.cos(wheel.alpha + beta))
            y = scale * (wheel.ell * math.sin(wheel.alpha) + wheel.d * math.sin(wheel.alpha + beta))
            poses.append((x, y, wheel.alpha + beta + wheel.gamma, scale * wheel.radius))
        return poses


def length_map(spec: Any, params: Any, table: WheelTable) -> list[dict[str, Any]]:
    """Per wheel, {length: a constant [m], or (coefficient, k): coefficient × the k-th ``scaled_fields`` value}.

    Found by doubling each length field in turn (``spec.table_of``): a length that doubles with
    exactly one field and stays with the others is proportional to it; one that never changes
    is a constant. Anything else, or an angle that changes, is refused (ValueError).
    """
    fields = tuple(spec.scaled_fields)
    values = [float(getattr(params, name)) for name in fields]
    base = table
    doubled = [
        spec.table_of(dataclasses.replace(params, **{name: 2.0 * value}))
        for name, value in zip(fields, values, strict=True)
    ]
    out = []
    for i, wheel in enumerate(base.wheels):
        entry: dict[str, Any] = {}
        for attr in ("alpha", "beta", "gamma", "roller_angle"):
            if any(not math.isclose(getattr(t.wheels[i], attr), getattr(wheel, attr), abs_tol=1e-12) for t in doubled):
                raise ValueError(f"{spec.name}: {table.label(i)} {attr} changes with the lengths {fields}")
        for attr in ("ell", "radius", "d"):
            v0 = float(getattr(wheel, attr))
            values_doubled = [float(getattr(t.wheels[i], attr)) for t in doubled]
            changed = [k for k, v in enumerate(values_doubled) if not math.isclose(v, v0, rel_tol=1e-12)]
            if v0 == 0.0 or not changed:
                entry[attr] = v0
            elif len(changed) == 1 and math.isclose(values_doubled[changed[0]], 2.0 * v0, rel_tol=1e-12):
                entry[attr] = (v0 / values[changed[0]], changed[0])
            else:
                raise ValueError(
                    f"{spec.name}: {table.label(i)} {attr} is not one of {fields} times a constant; "
                    "each length of a robot's table must be"
                )
        out.append(entry)
    return out


_STATE_PREFIX = "WheeledState__"
_STATE_CLASSES: dict[tuple[str, ...], type] = {}


def state_class(angle_names: Sequence[str]) -> type:
    """The named tuple (x, y, theta, *angle_names) of a table robot's state, one class per field set.

    Its name spells its fields, so that pickle (vector envs in subprocesses, saved envs) finds
    it again through ``mobile_envs.wheeled``'s ``__getattr__``.
    """
    key = tuple(angle_names)
    if key not in _STATE_CLASSES:
        cls = NamedTuple(_STATE_PREFIX + "__".join(key), [(n, Any) for n in ("x", "y", "theta", *key)])
        cls.__module__ = "mobile_envs.wheeled"
        angles = ", ".join(key) or "no angles"
        cls.__doc__ = f"State of a robot built from a wheel table: x, y [m], theta [rad], {angles} [rad]."
        _STATE_CLASSES[key] = cls
    return _STATE_CLASSES[key]


def _register_if_jax(value: Any) -> None:
    """Register the parameter pytrees (``params.register_jax_pytrees``) the first time a JAX value comes."""
    if not _JAX_REGISTERED and type(value).__module__.startswith("jax"):
        register_jax_pytrees()
        _JAX_REGISTERED.append(True)


_JAX_REGISTERED: list[bool] = []


def clip_actions(xp: Any, action: tuple, high: tuple) -> tuple:
    """Each actuator's command clipped to ±its bound."""
    if len(action) == 2:  # unrolled (the single env's step is a few µs)
        return xp.clip(action[0], -high[0], high[0]), xp.clip(action[1], -high[1], high[1])
    return tuple(xp.clip(value, -bound, bound) for value, bound in zip(action, high, strict=True))


def any_changed(before: tuple, after: tuple) -> Value:
    """Whether any actuator's value differs (elementwise, a bool of the values' shape)."""
    if len(before) == 2:  # unrolled, as clip_actions
        return (before[0] != after[0]) | (before[1] != after[1])
    changed = before[0] != after[0]
    for old, new in zip(before[1:], after[1:], strict=True):
        changed = changed | (old != new)
    return changed


def steering_rate_to_stop(xp: Any, rate: Value, steering_angle: Value, limit: Value, dt: float) -> Value:
    """β̇ reduced so that β + β̇ dt stays within ±limit: clip(β̇, (−limit − β)/dt, (limit − β)/dt)."""
    return xp.clip(rate, (-limit - steering_angle) / dt, (limit - steering_angle) / dt)


def __getattr__(name: str) -> Any:
    """``ROBOTS``, ``DiffDrive``, ``Tricycle``: the robots that were hand-written, from the registry (compatibility)."""
    if name.startswith("__"):
        raise AttributeError(name)
    from mobile_envs import registry

    if name == "ROBOTS":
        return {robot: registry.make_robot(robot) for robot in registry.LEGACY_ROBOTS}
    legacy = registry.legacy_robot_by_class_name(name)
    if legacy is not None:
        return legacy
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
