"""Any wheeled robot from its wheel table: the report's parametrisation procedure as code.

The report's chapter 2 derives the (1,1) robot's models by hand from its wheel table
(Table 2.1). This module does the same for any table of fixed, steerable, castor and Swedish
wheels (Campion, Bastin and d'Andréa-Novel's procedure, written in the report's notation).

**Geometry (the report's (2.2)).** A wheel's steering axis (or its centre, for a wheel without
one) is at the polar position (ℓ, α) in the mobile frame; β is the steering angle (a constant
for fixed and Swedish wheels, a configuration variable for steerable and castor wheels); the
contact point is at a further distance d (the castor offset) in the direction α + β; the wheel
rolls in the direction ψ = α + β + γ. A Swedish wheel's rollers leave the contact point free
except along the direction ψ + η (η the roller angle, Campion's γ; η = 0 for an omniwheel,
±π/4 for a mecanum wheel). Table 2.1 reads, in these symbols (ℓ is the report's column L):

    1f: ℓ = a, α =  π/2, β = 0, γ = −π/2        2f: ℓ = a, α = −π/2, β = 0, γ = π/2
    3s: ℓ = L, α = 0,    β = β3s, γ = 0          (d = 0, ψ = α + β + γ: 0, 0, β3s)

**Constraints.** With ᵐξ̇ = R(θ)ᵀ ξ̇ = (ẋ_m, ẏ_m, θ̇) the velocity of O_m in the mobile frame,
the contact point p = ℓ e(α) + d e(α+β) moves at v = (ẋ_m − θ̇ p_y, ẏ_m + θ̇ p_x) + d β̇ e(α+β+π/2).
Every wheel rolls without slipping, v · e(ψ+η) = r cos η φ̇, and every conventional wheel
moves without skidding, v · e(ψ+π/2) = 0:

    rolling   (cos(ψ+η), sin(ψ+η), ℓ sin(β+γ+η) + d sin(γ+η)) ᵐξ̇ − r cos η φ̇ = 0
    no slip   (−sin ψ, cos ψ, ℓ cos(β+γ) + d cos γ) ᵐξ̇ + d cos γ β̇_c = 0

stacked as J₁(β_s, β_c) R(θ)ᵀ ξ̇ + J₂ φ̇ = 0 (one row a wheel, table order; J₂ = diag(−r cos η))
and C₁(β_s, β_c) R(θ)ᵀ ξ̇ + C₂ β̇_c = 0 (one row a conventional wheel; C₂ holds d cos γ in a
castor's row). C₁f, C₁s, C₁c are the rows of C₁ of the fixed, steerable and castor wheels, and
C₁* = (C₁f; C₁s). Only castors have d > 0, and a castor's plane lies along its arm (sin γ = 0),
so no steering rate enters a rolling constraint.

**Characteristics.** δ_m = 3 − rank C₁*(β_s), δ_s = rank C₁s(β_s), δ_M = δ_m + δ_s, and the
report's δ_f = rank C₁f; the type is (δ_m, δ_s). Ranks are numeric (``RANK_TOLERANCE``) and
taken at generic steering angles: the largest over the table's own angles and
``GENERIC_SAMPLES`` seeded random draws (the ranks are maximal almost everywhere and drop only
on singular configurations, such as two steering axles aligned). A table with δ_m = 0 cannot
move and is refused; so is one with δ_M = δ_m + δ_s < 2 (fixed wheels whose axles cross: O_m
can only circle their common point, a type outside Campion's five). Steerable wheels are
independent: a table whose steering must be coordinated to move (Ackermann) has δ_m = 0 here.

**Kernel basis.** ᵐξ̇ = Σ(β_s) u_m with Σ a smooth basis of ker C₁*(β_s), chosen in closed form:

- δ_m = 3 (no fixed or steerable wheel): Σ = I, u_m = (ẋ_m, ẏ_m, θ̇).
- δ_m = 2 (the no-slip rows are parallel; c = (c_x, c_y, c_θ) the first of them):
  Σ = [±(c_y, −c_x, 0), (−c_θ c_x, −c_θ c_y, c_x² + c_y²)]: a translation along that wheel's
  plane and a unit rotation about the point of its axle nearest O_m. For the (2,0) robot,
  u_m = (V, ω).
- δ_m = 1: Σ = ±(c_i × c_j), the cross product of the first pair of no-slip rows that are
  independent at generic angles: the rotation about the instantaneous centre of rotation,
  scaled so that it vanishes only where the two wheels' axles coincide. For Table 2.1 this is
  the report's Σ₃ = (L cos β, 0, sin β), regular for every β. The report chose
  Σ₂ = (1, 0, tan β / L) = Σ₃ / (L cos β) (its u_m = V), which is singular at β = ±π/2;
  V = L cos β u_m converts.

The sign ± is fixed once per table: at the table's own angles u_m > 0 moves O_m forward
(ẋ_m > 0), or, failing that, to its left (ẏ_m > 0), or counter-clockwise.

**Models.** Posture (2.14): ż = (ξ, β_s)˙ = B(z) u, B = [R(θ) Σ(β_s), 0; 0, I], u = (u_m, u_s),
u_s = β̇_s. Configuration (2.16): q̇ = (ξ̇, β̇_s, β̇_c, φ̇) = S(q) u,
S = [R(θ) Σ, 0; 0, I; D Σ, 0; E Σ, 0] with D(β_c) = −C₂c⁻¹ C₁c(β_c) and
E(β_s, β_c) = −J₂⁻¹ J₁(β_s, β_c) (closed forms: J₂ and C₂c are diagonal).

**Motorisation.** The driven wheels' φ̇ and the steered castors' β̇_c are rows of
E Σ u_m and D Σ u_m: A(β) u_m = b. ``posture_inputs`` solves it by least squares (QR) and
reports the residual ‖A u_m − b‖ [rad/s]: zero for rates a rigid body can have; for an
over-actuated robot (more rows than δ_m) a positive residual means the commanded wheels fight
each other. The steerable wheels' β̇_s are u_s. A table whose driven set gives A a rank below
δ_m at generic angles, or that has a steerable wheel without a steering motor, is refused.

Errata of the report's chapter 2 found on the way (docs/math.md, "Errata of the report"):

- (2.6) repeats the fixed wheel's (2.3) (angles 0 and −π/2, φ̇1f); the steerable wheel's
  matrix is [cos β, sin β, L sin β; −sin β, cos β, L cos β], which (2.7) then uses correctly.
- (2.3) writes L sin(−π/2) for wheel 1f: that L is Table 2.1's distance column ℓ = a, not the
  wheelbase L of (2.7); the entry is −a, as (2.4) and (2.8) have it. Here the column is ℓ.
- (2.2) has no steering-rate term: for a castor (d ≠ 0) the no-slip row gains d cos γ β̇_c
  (Campion's C₂). Exact for the report's robot, which has no castor.
- After (2.12), "Σ₁ ... singularities at kπ/2 and at 0, Σ₁ ... at kπ/2": the second is Σ₂.
  Σ₁ = (L / tan β, 0, 1) is singular at β = kπ only, Σ₂ at β = π/2 + kπ only, Σ₃ nowhere.
- (2.18) lacks the zero second column of the φ̇ block (φ̇ does not depend on β̇); its last
  entry cos β + sin β tan β is 1 / cos β.

J₁, J₂, C₁ of (2.8)–(2.9), E of (2.17) and the wheel speeds of (2.19) are right as printed
(J₂ = −r I, so E = J₁ / r).

Conventions: every function takes the array namespace ``xp`` first (``numpy`` or
``jax.numpy``). Per-wheel angles and rates are sequences of values (floats or arrays of one
batch shape), one per steerable wheel (``beta_s``), castor (``beta_c``), driven wheel or
steered wheel, in table order; vectors and matrices come back as arrays with a trailing
vector or matrix shape, batched over the leading axes. The per-wheel rows and the kernel basis
(``rolling_row`` ... ``kernel_columns``) are also written elementwise, for the plant of the
envs built from tables (``mobile_envs.wheeled``): those run on floats, numpy and jax.numpy.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from mobile_envs.params import DiffDriveParams, TricycleParams
from mobile_envs.validation import check_choice, check_finite, check_positive, check_range

Value = Any  # a float, or an array of numpy or jax.numpy
Array = Any  # an array of numpy or jax.numpy
Samples = Sequence[tuple[Sequence[float], Sequence[float]]]  # configurations (β_s, β_c) of floats

KINDS = ("fixed", "steerable", "castor", "swedish")
RANK_TOLERANCE = 1e-9
"""A singular value counts towards a rank if it exceeds this times max(1, the largest one).
The no-slip rows have a unit planar part, so the largest singular value is at least 1."""
GENERIC_SAMPLES = 8
"""Seeded random steering angles, besides the table's own, at which the generic ranks are taken."""
CASTOR_RADIUS = 0.025
"""r of the canonical tables' castors [m] (the project has no castor size of its own)."""
CASTOR_OFFSET = 0.05
"""d of the canonical tables' castors [m]."""
CASTOR_SIN_GAMMA = 1e-9
"""A castor's plane must lie along its arm: |sin γ| below this."""


@dataclass(frozen=True)
class Wheel:
    """One row of a wheel table (checked by ``WheelTable``, which names it by index and name).

    Attributes:
        kind: ``"fixed"``, ``"steerable"`` (centred, orientable), ``"castor"`` (off-centred,
            orientable) or ``"swedish"``.
        ell: ℓ, distance of the steering axis (or centre) from O_m [m] (the report's column L).
        alpha: α, its polar angle in the mobile frame [rad].
        radius: r [m].
        beta: β, the steering angle [rad]: a constant for fixed and Swedish wheels, the
            nominal value for steerable and castor wheels.
        gamma: γ, the wheel plane's angle to the arm direction α + β [rad] (ψ = α + β + γ).
        d: the castor offset, from the steering axis to the contact point [m] (0 for the other kinds).
        roller_angle: η, a Swedish wheel's roller angle [rad] in (−π/2, π/2).
        driven: whether φ̇ is motorised.
        steered: whether β is motorised (steerable wheels must be; castors may be).
        name: a label for messages (the report's 1f, 2f, 3s).
    """

    kind: str
    ell: float
    alpha: float
    radius: float
    beta: float = 0.0
    gamma: float = 0.0
    d: float = 0.0
    roller_angle: float = 0.0
    driven: bool = False
    steered: bool = False
    name: str = ""


@dataclass(frozen=True)
class Characteristics:
    """Table 2.2: degrees of mobility δ_m, steerability δ_s, δ_f = rank C₁f, and wheel counts."""

    delta_m: int
    delta_s: int
    delta_f: int
    n_fixed: int
    n_steerable: int
    n_castor: int
    n_swedish: int

    @property
    def delta_M(self) -> int:
        """Degree of manoeuvrability δ_M = δ_m + δ_s."""
        return self.delta_m + self.delta_s

    @property
    def robot_type(self) -> tuple[int, int]:
        """Campion's type (δ_m, δ_s)."""
        return self.delta_m, self.delta_s

    @property
    def n_total(self) -> int:
        return self.n_fixed + self.n_steerable + self.n_castor + self.n_swedish


class PostureInputs(NamedTuple):
    """What ``posture_inputs`` returns: u_m (..., δ_m), u_s = β̇_s (..., N_s) and the residual (...)."""

    u_m: Array
    u_s: Array
    residual: Array


@dataclass(frozen=True)
class WheelTable:
    """A robot as its wheel table: validated, classified, and refused if it cannot move.

    Construction checks every wheel (``ValueError`` naming its index and name and why), then
    refuses δ_m = 0 and a driven set that cannot produce u (module docstring). The derived
    fields (``characteristics``, the kernel basis's rows and sign) are computed once here.
    The canonical tables of the five types are the class methods ``type_3_0`` ... ``type_1_2``.
    """

    wheels: tuple[Wheel, ...]
    name: str = ""
    characteristics: Characteristics = dataclasses.field(init=False, repr=False, compare=False)
    kernel_rows: tuple[int, ...] = dataclasses.field(init=False, repr=False, compare=False)
    kernel_sign: float = dataclasses.field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "wheels", tuple(self.wheels))
        if not self.wheels:
            raise ValueError(f"{self.title}: a wheel table needs at least one wheel, got none")
        for index, wheel in enumerate(self.wheels):
            _check_wheel(self.label(index), wheel)
        samples = _generic_samples(self)
        object.__setattr__(self, "characteristics", _characteristics(self, samples))
        if self.characteristics.delta_m == 0:
            raise ValueError(
                f"{self.title} cannot move: δ_m = 3 − rank C₁*(β_s) = 0 at every steering angle tried; the "
                f"no-slip constraints of {self.labels(self.star)} leave no velocity (their axles do not meet "
                "in one point). Put the fixed wheels on one axle, or make a wheel a castor or Swedish wheel."
            )
        if self.characteristics.delta_M < 2:
            raise ValueError(
                f"{self.title} can only turn about one fixed point: δ_m = 1 and δ_s = 0, so δ_M = δ_m + δ_s = 1, "
                f"below the 2 that any of Campion's five types has (the axles of {self.labels(self.fixed)} meet "
                "in one point, which O_m can only circle). Put the fixed wheels on one axle, or make one steerable."
            )
        object.__setattr__(self, "kernel_rows", _kernel_rows(self, samples))
        object.__setattr__(self, "kernel_sign", 1.0)
        object.__setattr__(self, "kernel_sign", _kernel_sign(self, samples))
        _check_actuation(self, samples)

    # -- the wheels by kind and by role, as indices in table order --------------------------------

    def indices(self, *kinds: str) -> tuple[int, ...]:
        """Indices of the wheels of the given kinds."""
        return tuple(i for i, wheel in enumerate(self.wheels) if wheel.kind in kinds)

    @functools.cached_property
    def fixed(self) -> tuple[int, ...]:
        return self.indices("fixed")

    @functools.cached_property
    def steerable(self) -> tuple[int, ...]:
        return self.indices("steerable")

    @functools.cached_property
    def castors(self) -> tuple[int, ...]:
        return self.indices("castor")

    @functools.cached_property
    def conventional(self) -> tuple[int, ...]:
        """The wheels with a no-slip constraint (the rows of C₁): all but the Swedish ones."""
        return self.indices("fixed", "steerable", "castor")

    @functools.cached_property
    def star(self) -> tuple[int, ...]:
        """The rows of C₁*: fixed and steerable wheels."""
        return self.indices("fixed", "steerable")

    @functools.cached_property
    def driven(self) -> tuple[int, ...]:
        return tuple(i for i, wheel in enumerate(self.wheels) if wheel.driven)

    @functools.cached_property
    def steered(self) -> tuple[int, ...]:
        return tuple(i for i, wheel in enumerate(self.wheels) if wheel.steered)

    @functools.cached_property
    def nominal_beta_s(self) -> tuple[float, ...]:
        return tuple(self.wheels[i].beta for i in self.steerable)

    @functools.cached_property
    def nominal_beta_c(self) -> tuple[float, ...]:
        return tuple(self.wheels[i].beta for i in self.castors)

    @property
    def title(self) -> str:
        return f"wheel table {self.name!r}" if self.name else "wheel table"

    def label(self, index: int) -> str:
        """``wheel 2 ('3s')``: how messages name a wheel."""
        name = self.wheels[index].name
        return f"wheel {index} ({name!r})" if name else f"wheel {index}"

    def labels(self, indices: Sequence[int]) -> str:
        return "[" + ", ".join(self.label(i) for i in indices) + "]"

    def scaled(self, scale: float) -> WheelTable:
        """The table with every length (ℓ, d, r) × ``scale`` (the same angles and roles)."""
        if scale == 1.0:
            return self
        wheels = tuple(
            dataclasses.replace(w, ell=w.ell * scale, radius=w.radius * scale, d=w.d * scale) for w in self.wheels
        )
        return WheelTable(wheels, name=self.name)

    # -- the canonical tables of the five types -----------------------------------------------------

    @classmethod
    def type_3_0(cls, wheel_radius: float = 0.05, ell: float = 0.2) -> WheelTable:
        """(3,0): three driven Swedish omniwheels (η = 0) at α = 0, 2π/3, 4π/3, rolling tangentially.

        r [m] and ℓ [m] default to the (2,0) robot's r and half-track (the project has no
        omnidirectional robot yet). φ̇_i = (−sin α_i ẋ_m + cos α_i ẏ_m + ℓ θ̇) / r; Σ = I.
        """
        wheels = tuple(
            Wheel("swedish", ell, alpha, wheel_radius, gamma=math.pi / 2, driven=True, name=f"w{k + 1}")
            for k, alpha in enumerate((0.0, 2.0 * math.pi / 3.0, 4.0 * math.pi / 3.0))
        )
        return cls(wheels, name="(3,0) three Swedish wheels")

    @classmethod
    def type_2_0(cls, params: DiffDriveParams | None = None) -> WheelTable:
        """(2,0): the differential drive: driven right (φ̇1) and left (φ̇2) fixed wheels at ±L, and a castor.

        r and L from ``DiffDriveParams`` (0.05 m, 0.2 m). The passive castor trails a distance
        L behind O_m (``CASTOR_RADIUS``, ``CASTOR_OFFSET``). Σ = [e_x, e_θ], so u_m = (V, ω) and
        φ̇1 = (V + L ω) / r, φ̇2 = (V − L ω) / r.
        """
        params = params or DiffDriveParams()
        r, half_track = params.wheel_radius, params.half_track
        return cls(
            (
                Wheel("fixed", half_track, -math.pi / 2, r, gamma=math.pi / 2, driven=True, name="right"),
                Wheel("fixed", half_track, math.pi / 2, r, gamma=-math.pi / 2, driven=True, name="left"),
                trailing_castor(-half_track, 0.0, name="castor"),
            ),
            name="(2,0) differential drive",
        )

    @classmethod
    def type_2_1(cls, wheel_radius: float = 0.1, wheelbase: float = 0.4, rear_half_axle: float = 0.2) -> WheelTable:
        """(2,1): one steerable wheel at O_m, driven and steered, and two driven castors at (−L, ±a).

        Sizes [m] default to the tricycle's. Σ = [(cos β, sin β, 0), e_θ]: u_m = (the speed of
        O_m along the wheel, ω). The steerable wheel's φ̇ gives only the first, so the castors
        are driven too (three rates for δ_m = 2: least squares).
        """
        return cls(
            (
                Wheel("steerable", 0.0, 0.0, wheel_radius, driven=True, steered=True, name="steer"),
                trailing_castor(-wheelbase, -rear_half_axle, driven=True, name="right"),
                trailing_castor(-wheelbase, rear_half_axle, driven=True, name="left"),
            ),
            name="(2,1) steerable wheel and castors",
        )

    @classmethod
    def type_1_1(cls, params: TricycleParams | None = None) -> WheelTable:
        """(1,1): the report's Table 2.1: passive fixed wheels 1f (left), 2f (right) at ±a, and 3s.

        3s, a distance L ahead of O_m, is driven (φ̇3s) and steered (β3s); r, a, L from
        ``TricycleParams`` (0.1 m, 0.2 m, 0.4 m). Σ = Σ₃ = (L cos β, 0, sin β), so
        u_m = r φ̇3s / L and the report's u = (V, β̇) is (L cos β u_m, u_s).
        """
        params = params or TricycleParams()
        r, a, wheelbase = params.wheel_radius, params.rear_half_axle, params.wheelbase
        return cls(
            (
                Wheel("fixed", a, math.pi / 2, r, gamma=-math.pi / 2, name="1f"),
                Wheel("fixed", a, -math.pi / 2, r, gamma=math.pi / 2, name="2f"),
                Wheel("steerable", wheelbase, 0.0, r, driven=True, steered=True, name="3s"),
            ),
            name="(1,1) Table 2.1",
        )

    @classmethod
    def type_1_2(cls, wheel_radius: float = 0.1, half_wheelbase: float = 0.2, castor_y: float = 0.2) -> WheelTable:
        """(1,2): steerable wheels at (±L/2, 0), both driven and steered, and a passive castor at (0, castor_y).

        Sizes [m]; the wheelbase L = 0.4 m is the tricycle's. Σ = ±(c_front × c_rear): at
        β = (0, 0) it is (L, 0, 0). Two drive rates for δ_m = 1: least squares.
        """
        return cls(
            (
                Wheel("steerable", half_wheelbase, 0.0, wheel_radius, driven=True, steered=True, name="front"),
                Wheel(
                    "steerable",
                    half_wheelbase,
                    math.pi,
                    wheel_radius,
                    gamma=math.pi,
                    driven=True,
                    steered=True,
                    name="rear",
                ),
                trailing_castor(0.0, castor_y, name="castor"),
            ),
            name="(1,2) two steerable wheels",
        )


def trailing_castor(
    x: float,
    y: float,
    radius: float = CASTOR_RADIUS,
    offset: float = CASTOR_OFFSET,
    driven: bool = False,
    steered: bool = False,
    name: str = "",
) -> Wheel:
    """A castor whose steering axis is at (x, y) [m] in the mobile frame, trailing when O_m moves forward.

    β = π − α points the arm backwards and γ = π turns the wheel plane forwards (ψ = 2π), so
    β_c = its nominal value is the steady state of a straight forward run.
    """
    alpha = math.atan2(y, x)
    return Wheel(
        "castor",
        math.hypot(x, y),
        alpha,
        radius,
        beta=math.pi - alpha,
        gamma=math.pi,
        d=offset,
        driven=driven,
        steered=steered,
        name=name,
    )


CANONICAL_TABLES = {
    (3, 0): WheelTable.type_3_0,
    (2, 0): WheelTable.type_2_0,
    (2, 1): WheelTable.type_2_1,
    (1, 1): WheelTable.type_1_1,
    (1, 2): WheelTable.type_1_2,
}
"""The canonical table of each of Campion's five types, by type (δ_m, δ_s)."""


# -- one wheel's constraint rows and the kernel basis, elementwise -----------------------------------
#
# These take one wheel (or the table) and values (floats or arrays of one batch shape) and return
# lists of values: the robot of a wheel table (``mobile_envs.wheeled``) runs them on Python floats,
# numpy and jax.numpy alike. ``scale`` multiplies every length of the table (ℓ, d, r) [1]. Constant
# angles are evaluated with ``xp.constant_namespace`` if the namespace has one (the tracer of
# ``mobile_envs.compile``, which snaps sin and cos of multiples of π/2), else with ``math``.


def rolling_row(xp: Any, wheel: Wheel, beta: Value, scale: Value = 1.0) -> list[Value]:
    """J₁'s row of ``wheel`` at steering angle β: (cos(ψ+η), sin(ψ+η), ℓ sin(β+γ+η) + d sin(γ+η)) [1, 1, m]."""
    cxp = getattr(xp, "constant_namespace", math)  # for constants: math (floats, which dtypes ignore)
    xp = cxp if isinstance(beta, (int, float)) else xp
    turn = beta + wheel.gamma + wheel.roller_angle  # ψ + η − α
    arm = wheel.d * cxp.sin(wheel.gamma + wheel.roller_angle)
    return [xp.cos(wheel.alpha + turn), xp.sin(wheel.alpha + turn), scale * (wheel.ell * xp.sin(turn) + arm)]


def no_slip_row(xp: Any, wheel: Wheel, beta: Value, scale: Value = 1.0) -> list[Value]:
    """C₁'s row of a conventional ``wheel`` at β: (−sin ψ, cos ψ, ℓ cos(β+γ) + d cos γ) [1, 1, m]."""
    cxp = getattr(xp, "constant_namespace", math)  # as rolling_row
    xp = cxp if isinstance(beta, (int, float)) else xp
    turn = beta + wheel.gamma  # ψ − α
    arm = wheel.d * cxp.cos(wheel.gamma)
    return [-xp.sin(wheel.alpha + turn), xp.cos(wheel.alpha + turn), scale * (wheel.ell * xp.cos(turn) + arm)]


def wheel_rate_row(xp: Any, wheel: Wheel, beta: Value, scale: Value = 1.0) -> list[Value]:
    """E's row of ``wheel``: φ̇ = E ᵐξ̇ [rad/s] with E = −J₂⁻¹ J₁ = J₁'s row / (r cos η) [1/m, 1/m, 1]."""
    rim = scale * wheel.radius * getattr(xp, "constant_namespace", math).cos(wheel.roller_angle)
    return [entry / rim for entry in rolling_row(xp, wheel, beta, scale)]


def castor_rate_row(xp: Any, wheel: Wheel, beta: Value, scale: Value = 1.0) -> list[Value]:
    """D's row of a castor: β̇_c = D ᵐξ̇ [rad/s] with D = −C₂c⁻¹ C₁c = −C₁'s row / (d cos γ) [1/m, 1/m, 1]."""
    arm = -scale * wheel.d * getattr(xp, "constant_namespace", math).cos(wheel.gamma)
    return [entry / arm for entry in no_slip_row(xp, wheel, beta, scale)]


def kernel_columns(xp: Any, table: WheelTable, angles: Sequence[Value], scale: Value = 1.0) -> list[list[Value]]:
    """Σ(β_s)'s δ_m columns, each (ᵐẋ, ᵐẏ, θ̇) per unit u_m, from every wheel's angle in table order.

    The closed forms of the module docstring: I (δ_m = 3); a translation along the first
    no-slip row's wheel plane and a unit rotation about its axle's nearest point (δ_m = 2);
    the cross product of the two kernel rows (δ_m = 1). Lengths scale with ``scale``.
    """
    delta_m, sign = table.characteristics.delta_m, table.kernel_sign
    if delta_m == 3:
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    rows = [no_slip_row(xp, table.wheels[table.star[k]], angles[table.star[k]], scale) for k in table.kernel_rows]
    if delta_m == 2:
        ((cx, cy, cm),) = rows
        return [[sign * cy, -sign * cx, 0.0], [-cm * cx, -cm * cy, cx * cx + cy * cy]]
    (ax, ay, am), (bx, by, bm) = rows
    return [[sign * (ay * bm - am * by), sign * (am * bx - ax * bm), sign * (ax * by - ay * bx)]]


# -- the elementwise solve of the motorisation (A u_m = b) -------------------------------------------


def least_squares(xp: Any, matrix: Sequence[Sequence[Value]], targets: Sequence[Value]) -> list[Value]:
    """u minimising ‖A u − b‖ for A (n × k, k ≤ 3, n ≥ k) given as rows of values: A⁻¹ b if square,
    else (AᵀA)⁻¹ Aᵀ b; Cramer's rule, elementwise; u = 0 where the determinant is exactly 0."""
    size = len(matrix[0])
    if len(matrix) != size:
        columns = list(zip(*matrix, strict=True))
        targets = [dot(column, targets) for column in columns]
        matrix = [[dot(a, b) for b in columns] for a in columns]
    return _cramer(xp, matrix, targets)


def _cramer(xp: Any, m: Sequence[Sequence[Value]], b: Sequence[Value]) -> list[Value]:
    """The solution of the square system m u = b (k ≤ 3) by Cramer's rule."""
    size = len(m)
    if size == 1:
        det = m[0][0]
        numerators = [b[0]]
    elif size == 2:
        (a, c), (d, e) = m
        det = a * e - c * d
        numerators = [b[0] * e - c * b[1], a * b[1] - b[0] * d]
    else:
        det = _det3(m)
        numerators = [
            _det3([[b[r] if col == j else m[r][col] for col in range(3)] for r in range(3)]) for j in range(3)
        ]
    if isinstance(det, (int, float)):  # a constant matrix: stay in Python floats (no dtype of their own)
        return [numerator * (1.0 / det) if det != 0.0 else 0.0 * numerator for numerator in numerators]
    static = getattr(xp, "is_static", None)  # the tracer: a determinant of the parameters only needs no guard
    if static is not None and static(det):  # (nonzero: the actuation's rank is checked at construction)
        inverse = 1.0 / det
        return [numerator * inverse for numerator in numerators]
    singular = det == 0.0
    safe = xp.where(singular, 1.0, det)
    return [xp.where(singular, 0.0, numerator / safe) for numerator in numerators]


def _det3(m: Sequence[Sequence[Value]]) -> Value:
    (a, b, c), (d, e, f), (g, h, i) = m
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)


def twist_from_inputs(columns: Sequence[Sequence[Value]], inputs: Sequence[Value]) -> tuple[Value, Value, Value]:
    """ᵐξ̇ = Σ u_m [m/s, m/s, rad/s] from Σ's columns and the mobility inputs u_m."""
    return tuple(_combine([column[j] for column in columns], inputs) for j in range(3))


def dot(a: Sequence[Value], b: Sequence[Value]) -> Value:
    """Σ a_k b_k of two sequences of values (a wheel's row and a twist, elementwise)."""
    if len(a) == 3 == len(b):  # a wheel's row and a twist: the common case, unrolled
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    return sum(x * y for x, y in zip(a, b, strict=True))


def _combine(coefficients: Sequence[Value], values: Sequence[Value]) -> Value:
    """Σ c_k v_k, skipping the constant coefficients 0 and not multiplying by a constant 1 (fewer array calls)."""
    total: Value = 0.0
    for c, v in zip(coefficients, values, strict=True):
        if isinstance(c, (int, float)) and not isinstance(c, bool):
            if c == 0.0:
                continue
            if c == 1.0:
                total = total + v
                continue
        total = total + c * v
    return total



# -- constraint matrices ---------------------------------------------------------------------------


def rolling_constraints(
    xp: Any, table: WheelTable, beta_s: Sequence[Value] = (), beta_c: Sequence[Value] = ()
) -> tuple[Array, Array]:
    """(J₁(β_s, β_c) (..., N, 3), J₂ (N, N)): J₁ R(θ)ᵀ ξ̇ + J₂ φ̇ = 0, a row a wheel in table order.

    J₁ row: (cos(ψ+η), sin(ψ+η), ℓ sin(β+γ+η) + d sin(γ+η)) [1, 1, m]; J₂ = diag(−r cos η) [m].
    """
    angles, shape = _wheel_angles(table, beta_s, beta_c)
    rows = [rolling_row(xp, wheel, beta) for wheel, beta in zip(table.wheels, angles, strict=True)]
    return _matrix(xp, rows, shape), xp.asarray(np.diag(_j2_diagonal(table)))


def no_slip_constraints(
    xp: Any, table: WheelTable, beta_s: Sequence[Value] = (), beta_c: Sequence[Value] = ()
) -> tuple[Array, Array]:
    """(C₁(β_s, β_c) (..., N_f + N_s + N_c, 3), C₂ (N_f + N_s + N_c, N_c)): C₁ R(θ)ᵀ ξ̇ + C₂ β̇_c = 0.

    A row a conventional wheel in table order: (−sin ψ, cos ψ, ℓ cos(β+γ) + d cos γ) [1, 1, m];
    C₂ holds d cos γ [m] at (the castor's row, the castor's column), zeros elsewhere.
    """
    angles, shape = _wheel_angles(table, beta_s, beta_c)
    c2 = np.zeros((len(table.conventional), len(table.castors)))
    c2[[table.conventional.index(i) for i in table.castors], range(len(table.castors))] = _c2_diagonal(table)
    return _matrix(xp, _no_slip_rows(xp, table, table.conventional, angles), shape), xp.asarray(c2)


def c1_star(xp: Any, table: WheelTable, beta_s: Sequence[Value] = ()) -> Array:
    """C₁*(β_s) (..., N_f + N_s, 3): the no-slip rows of the fixed and steerable wheels."""
    angles, shape = _wheel_angles(table, beta_s, table.nominal_beta_c)
    return _matrix(xp, _no_slip_rows(xp, table, table.star, angles), shape)


def characteristics(table: WheelTable, beta_s: Sequence[float] | None = None) -> Characteristics:
    """Table 2.2 at generic angles (``beta_s`` None: ``table.characteristics``) or at ``beta_s`` (floats)."""
    if beta_s is None:
        return table.characteristics
    return _characteristics(table, [(tuple(beta_s), table.nominal_beta_c)])


# -- kernel basis and the posture model -------------------------------------------------------------


def kernel_basis(xp: Any, table: WheelTable, beta_s: Sequence[Value] = ()) -> Array:
    """Σ(β_s) (..., 3, δ_m): a basis of ker C₁*(β_s), in closed form (``kernel_columns``)."""
    angles, shape = _wheel_angles(table, beta_s, table.nominal_beta_c)
    if table.characteristics.delta_m == 3:
        return xp.broadcast_to(xp.eye(3), (*shape, 3, 3))
    return xp.swapaxes(_matrix(xp, kernel_columns(xp, table, angles), shape), -1, -2)


def rotation(xp: Any, theta: Value) -> Array:
    """R(θ) (..., 3, 3): the mobile frame's velocities to the world's, (ẋ, ẏ, θ̇) = R(θ) ᵐξ̇."""
    cos, sin = xp.cos(theta), xp.sin(theta)
    return _matrix(xp, [[cos, -sin, 0.0], [sin, cos, 0.0], [0.0, 0.0, 1.0]], np.shape(theta))


def posture_matrix(xp: Any, table: WheelTable, theta: Value, beta_s: Sequence[Value] = ()) -> Array:
    """B(z) = [R(θ) Σ(β_s), 0; 0, I] (..., 3 + N_s, δ_m + N_s): ż = B(z) u, z = (x, y, θ, β_s) (report (2.14))."""
    world_twist = xp.matmul(rotation(xp, theta), kernel_basis(xp, table, beta_s))
    return _with_steering(xp, world_twist, None, len(table.steerable))


def posture_derivative(xp: Any, table: WheelTable, theta: Value, beta_s: Sequence[Value], u: Array) -> Array:
    """ż = B(z) u (..., 3 + N_s) [m/s, m/s, rad/s, rad/s ...] for u = (u_m, u_s) (..., δ_m + N_s)."""
    return _apply(xp, posture_matrix(xp, table, theta, beta_s), u)


# -- configuration model and motorisation -----------------------------------------------------------


def configuration_matrices(
    xp: Any, table: WheelTable, beta_s: Sequence[Value] = (), beta_c: Sequence[Value] = ()
) -> tuple[Array, Array]:
    """(D(β_c) (..., N_c, 3), E(β_s, β_c) (..., N, 3)): β̇_c = D Σ u_m, φ̇ = E Σ u_m (report (2.16)–(2.17)).

    D = −C₂c⁻¹ C₁c(β_c) [1/m, 1/m, 1] and E = −J₂⁻¹ J₁(β_s, β_c) [1/m, 1/m, 1]; J₂ and C₂c are
    diagonal, so both are row scalings of the constraint rows.
    """
    angles, shape = _wheel_angles(table, beta_s, beta_c)
    c1c = _matrix(xp, _no_slip_rows(xp, table, table.castors, angles), shape)
    j1 = rolling_constraints(xp, table, beta_s, beta_c)[0]
    return -c1c / _c2_diagonal(table)[:, None], -j1 / _j2_diagonal(table)[:, None]


def wheel_rates(
    xp: Any, table: WheelTable, beta_s: Sequence[Value], beta_c: Sequence[Value], u_m: Array
) -> tuple[Array, Array]:
    """(β̇_c (..., N_c), φ̇ (..., N)) [rad/s] = (D Σ u_m, E Σ u_m): the castors' and the wheels' rates."""
    d, e = configuration_matrices(xp, table, beta_s, beta_c)
    twist = _apply(xp, kernel_basis(xp, table, beta_s), u_m)
    return _apply(xp, d, twist), _apply(xp, e, twist)


def configuration_matrix(
    xp: Any, table: WheelTable, theta: Value, beta_s: Sequence[Value] = (), beta_c: Sequence[Value] = ()
) -> Array:
    """S(q) = [R Σ, 0; 0, I; D Σ, 0; E Σ, 0] (..., 3 + N_s + N_c + N, δ_m + N_s): q̇ = S(q) u (report (2.16))."""
    sigma = kernel_basis(xp, table, beta_s)
    d, e = configuration_matrices(xp, table, beta_s, beta_c)
    wheels = xp.matmul(xp.concatenate([d, e], axis=-2), sigma)
    return _with_steering(xp, xp.matmul(rotation(xp, theta), sigma), wheels, len(table.steerable))


def actuation_matrix(xp: Any, table: WheelTable, beta_s: Sequence[Value] = (), beta_c: Sequence[Value] = ()) -> Array:
    """A(β) (..., n_driven + n_steered_castors, δ_m): the driven wheels' rows of E Σ, the steered castors' of D Σ."""
    d, e = configuration_matrices(xp, table, beta_s, beta_c)
    steered_castors = [table.castors.index(i) for i in table.steered if i in table.castors]
    rows = xp.concatenate([e[..., list(table.driven), :], d[..., steered_castors, :]], axis=-2)
    return xp.matmul(rows, kernel_basis(xp, table, beta_s))


def posture_inputs(
    xp: Any,
    table: WheelTable,
    beta_s: Sequence[Value],
    beta_c: Sequence[Value],
    drive_rates: Sequence[Value],
    steering_rates: Sequence[Value] = (),
) -> PostureInputs:
    """u from the actuators' rates [rad/s]: ``drive_rates`` one per driven wheel, ``steering_rates``
    one per steered wheel (table order).

    u_s is the steerable wheels' β̇_s. u_m solves A(β) u_m = b (``actuation_matrix``; b the
    drive rates over the steered castors' rates) by least squares, A = QR, u_m = R⁻¹ Qᵀ b,
    exact when A is square (as many rows as δ_m). ``residual`` = ‖A u_m − b‖ [rad/s] is zero
    for rates a rigid body can have; for an over-actuated robot a positive residual means the
    wheels fight (they slip). Where A is singular (where Σ is, two steering axles aligned say)
    the solve fails or returns non-finite values.
    """
    _check_count("drive_rates", drive_rates, len(table.driven), "driven wheel")
    _check_count("steering_rates", steering_rates, len(table.steered), "steered wheel")
    matrix = actuation_matrix(xp, table, beta_s, beta_c)
    shape = np.broadcast_shapes(matrix.shape[:-2], *(np.shape(rate) for rate in (*drive_rates, *steering_rates)))
    matrix = xp.broadcast_to(matrix, (*shape, *matrix.shape[-2:]))
    steering = dict(zip(table.steered, steering_rates, strict=True))
    b = _vector(xp, [*drive_rates, *(steering[i] for i in table.castors if i in steering)], shape)
    q, r = xp.linalg.qr(matrix)
    u_m = xp.linalg.solve(r, xp.matmul(xp.swapaxes(q, -1, -2), b[..., None]))[..., 0]
    residual = xp.sqrt(xp.sum((_apply(xp, matrix, u_m) - b) ** 2, axis=-1))
    return PostureInputs(u_m, _vector(xp, [steering[i] for i in table.steerable], shape), residual)


# -- helpers ------------------------------------------------------------------------------------------


def _check_wheel(label: str, wheel: Wheel) -> None:
    """ValueError naming the wheel (``label``), the field, the value and the valid range."""
    check_choice(f"{label} kind", wheel.kind, KINDS)
    check_range(f"{label} ell", wheel.ell, 0.0, math.inf, "m")
    for field in ("alpha", "beta", "gamma"):
        check_finite(f"{label} {field}", getattr(wheel, field), "rad")
    check_positive(f"{label} radius", wheel.radius, "m")
    check_range(f"{label} d", wheel.d, 0.0, math.inf, "m")
    check_range(
        f"{label} roller_angle",
        wheel.roller_angle,
        -math.pi / 2,
        math.pi / 2,
        "rad",
        low_inclusive=False,
        high_inclusive=False,
    )
    for flag in ("driven", "steered"):
        if not isinstance(getattr(wheel, flag), (bool, np.bool_)):
            raise ValueError(f"{label} {flag} must be True or False, got {getattr(wheel, flag)!r}")
    if wheel.kind != "swedish" and wheel.roller_angle != 0.0:
        raise ValueError(
            f"{label} roller_angle must be 0 for a {wheel.kind} wheel (rollers are Swedish), got {wheel.roller_angle!r}"
        )
    if wheel.kind != "castor" and wheel.d != 0.0:
        raise ValueError(
            f"{label} d must be 0 m for a {wheel.kind} wheel, got {wheel.d!r}: d is a castor's offset "
            "(an off-centred orientable wheel is a castor; move a fixed or Swedish wheel with ℓ and α)"
        )
    if wheel.kind == "castor" and wheel.d <= 0.0:
        raise ValueError(
            f"{label} d must be > 0 m for a castor (its steering angle is otherwise undetermined), "
            f"got {wheel.d!r}; a centred orientable wheel is steerable"
        )
    if wheel.kind == "castor" and abs(math.sin(wheel.gamma)) > CASTOR_SIN_GAMMA:
        raise ValueError(
            f"{label} gamma must be 0 or π rad for a castor (its plane lies along its arm), got {wheel.gamma!r}"
        )
    if wheel.steered and wheel.kind in ("fixed", "swedish"):
        raise ValueError(f"{label} steered must be False for a {wheel.kind} wheel: it has no steering joint")
    if wheel.kind == "steerable" and not wheel.steered:
        raise ValueError(
            f"{label} steered must be True for a steerable wheel: its rate β̇_s is a posture "
            "input u_s, so the steering is motorised (a passive orientable wheel is a castor, d > 0)"
        )


def _j2_diagonal(table: WheelTable) -> np.ndarray:
    """The diagonal of J₂: −r cos η of every wheel [m]."""
    return np.array([-wheel.radius * math.cos(wheel.roller_angle) for wheel in table.wheels])


def _c2_diagonal(table: WheelTable) -> np.ndarray:
    """The diagonal of C₂c: d cos γ of every castor [m]."""
    return np.array([table.wheels[i].d * math.cos(table.wheels[i].gamma) for i in table.castors])


def _check_count(name: str, values: Sequence[Value], expected: int, what: str) -> None:
    if len(values) != expected:
        raise ValueError(f"{name} must hold one value per {what} ({expected}), got {len(values)}")


def _wheel_angles(
    table: WheelTable, beta_s: Sequence[Value], beta_c: Sequence[Value]
) -> tuple[list[Value], tuple[int, ...]]:
    """β of every wheel in table order (the given β_s, β_c; the constant β of the others) and the batch shape."""
    _check_count("beta_s", beta_s, len(table.steerable), "steerable wheel")
    _check_count("beta_c", beta_c, len(table.castors), "castor")
    angles: list[Value] = [wheel.beta for wheel in table.wheels]
    for indices, values in ((table.steerable, beta_s), (table.castors, beta_c)):
        for i, value in zip(indices, values, strict=True):
            angles[i] = value
    return angles, np.broadcast_shapes(*(np.shape(value) for value in angles))


def _no_slip_rows(xp: Any, table: WheelTable, indices: Sequence[int], angles: Sequence[Value]) -> list[list[Value]]:
    return [no_slip_row(xp, table.wheels[i], angles[i]) for i in indices]


def _matrix(xp: Any, rows: Sequence[Sequence[Value]], shape: tuple[int, ...], columns: int = 3) -> Array:
    """The matrix (*shape, len(rows), columns) whose entries (floats or arrays) are ``rows``."""
    if not rows:
        return xp.zeros((*shape, 0, columns))
    return xp.stack([_vector(xp, row, shape) for row in rows], axis=-2)


def _vector(xp: Any, values: Sequence[Value], shape: tuple[int, ...]) -> Array:
    """The vector (*shape, len(values)) of ``values`` (floats or arrays broadcast to ``shape``)."""
    if not values:
        return xp.zeros((*shape, 0))
    return xp.stack([xp.broadcast_to(xp.asarray(value), shape) for value in values], axis=-1)


def _apply(xp: Any, matrix: Array, vector: Array) -> Array:
    """matrix @ vector over the trailing axes: (..., m, n), (..., n) -> (..., m)."""
    return xp.matmul(matrix, xp.asarray(vector)[..., None])[..., 0]


def _with_steering(xp: Any, top: Array, bottom: Array | None, n_s: int) -> Array:
    """[top, 0; 0, I_{n_s}; bottom, 0] (``bottom`` None: [top, 0; 0, I]): the block shape of S(q) and B(z)."""
    blocks = [top] if bottom is None else [top, bottom]
    shape = np.broadcast_shapes(*(block.shape[:-2] for block in blocks))

    def full(block: Array) -> Array:
        return xp.broadcast_to(block, (*shape, *block.shape[-2:]))

    left = [full(block) for block in blocks]
    left.insert(1, xp.zeros((*shape, n_s, top.shape[-1])))
    right = [xp.zeros((*shape, block.shape[-2], n_s)) for block in blocks]
    right.insert(1, full(xp.eye(n_s)))
    return xp.concatenate([xp.concatenate(left, axis=-2), xp.concatenate(right, axis=-2)], axis=-1)


def _rank(matrix: np.ndarray) -> int:
    """Numeric rank: the singular values above RANK_TOLERANCE × max(1, the largest)."""
    if matrix.size == 0:
        return 0
    values = np.linalg.svd(matrix, compute_uv=False)
    return int(np.sum(values > RANK_TOLERANCE * max(1.0, float(values[0]))))


def _generic_samples(table: WheelTable) -> list[tuple[tuple[float, ...], tuple[float, ...]]]:
    """The table's own (β_s, β_c) and GENERIC_SAMPLES seeded draws, uniform in (−π, π]."""
    rng = np.random.default_rng(0)
    samples = [(table.nominal_beta_s, table.nominal_beta_c)]
    for _ in range(GENERIC_SAMPLES):
        draw = rng.uniform(-math.pi, math.pi, size=len(table.steerable) + len(table.castors))
        samples.append((tuple(draw[: len(table.steerable)]), tuple(draw[len(table.steerable) :])))
    return samples


def _characteristics(table: WheelTable, samples: Samples) -> Characteristics:
    """Ranks of C₁*, C₁s and C₁f: the largest over ``samples`` (float64)."""

    def rank(indices: Sequence[int]) -> int:
        return max(
            _rank(_matrix(np, _no_slip_rows(np, table, indices, _wheel_angles(table, s, c)[0]), ())) for s, c in samples
        )

    return Characteristics(
        delta_m=3 - rank(table.star),
        delta_s=rank(table.steerable),
        delta_f=rank(table.fixed),
        n_fixed=len(table.fixed),
        n_steerable=len(table.steerable),
        n_castor=len(table.castors),
        n_swedish=len(table.indices("swedish")),
    )


def _kernel_rows(table: WheelTable, samples: Samples) -> tuple[int, ...]:
    """The rows of C₁* that Σ is made of: none (δ_m = 3), the first (δ_m = 2), the first independent pair (δ_m = 1)."""
    delta_m = table.characteristics.delta_m
    if delta_m == 3:
        return ()
    if delta_m == 2:
        return (0,)
    for pair in itertools.combinations(range(len(table.star)), 2):
        if max(_rank(c1_star(np, table, s)[list(pair), :]) for s, _ in samples) == 2:
            return pair
    raise AssertionError("rank C₁* = 2 implies an independent pair of rows")  # pragma: no cover


def _kernel_sign(table: WheelTable, samples: Samples) -> float:
    """+1 or −1: u_m > 0 moves O_m forward (else left, else counter-clockwise) at the first sample where Σ ≠ 0."""
    for beta_s, _ in samples:
        first = kernel_basis(np, table, beta_s)[:, 0]
        for value in first:
            if abs(value) > RANK_TOLERANCE:
                return float(np.sign(value))
    raise AssertionError("Σ vanishes at every sample although rank C₁* < 3")  # pragma: no cover


def _check_actuation(table: WheelTable, samples: Samples) -> None:
    """ValueError unless the driven wheels (and steered castors) determine u_m at generic angles."""
    delta_m = table.characteristics.delta_m
    rank = max(_rank(actuation_matrix(np, table, s, c)) for s, c in samples)
    if rank < delta_m:
        castors = [i for i in table.steered if i in table.castors]
        actuators = f"driven wheels {table.labels(table.driven)}" + (
            f" and steered castors {table.labels(castors)}" if castors else ""
        )
        raise ValueError(
            f"{table.title}: the {actuators} cannot produce u: their rates fix {rank} of the δ_m = {delta_m} "
            f"mobility inputs u_m (the rank of their rows of E Σ and D Σ at generic angles); drive at least "
            f"{delta_m - rank} more wheel(s) whose rates are independent of these"
        )
