"""The Lyapunov law against its linearisation and its steady state with model error, both robots."""

from __future__ import annotations

import math

import numpy as np
import pytest
from controller_runs import ANGULAR_SPEED, DT, RADIUS, dominant_frequency, run_episode

from agents import Lyapunov
from mobile_envs.observation import ObservationLayout
from mobile_envs.params import TricycleParams

KX, KY, KTHETA = 5.4, 11.3, 44.8
REFERENCE_SPEED = RADIUS * ANGULAR_SPEED


def slowest_rate() -> float:
    """Slowest decay rate of the linearised error dynamics on the circle.

    ė_x = ω e_y − V + V^d cos e_θ, ė_y = −ω e_x + V^d sin e_θ, ė_θ = ω^d − ω with the law give,
    at e = 0, the matrix [[−K_x, ω^d, 0], [−ω^d, 0, V^d], [0, −K_y V^d, −K_θ]] (eigenvalues
    −44.5, −5.35, −0.303 s⁻¹ for the report's gains: a slow lateral mode).
    """
    w, v = ANGULAR_SPEED, REFERENCE_SPEED
    matrix = np.array([[-KX, w, 0.0], [-w, 0.0, v], [0.0, -KY * v, -KTHETA]])
    return float(-np.max(np.linalg.eigvals(matrix).real))


@pytest.mark.parametrize("robot", ["diff_drive", "tricycle"])
def test_errors_go_to_zero_at_the_linearised_rate(robot):
    log = run_episode(robot, "lyapunov")
    assert np.linalg.norm(log.e[-1]) < 1e-3
    assert abs(log.eth[-1]) < 1e-3
    ten = np.searchsorted(log.t, 10.0)
    decay = np.linalg.norm(log.e[-1]) / np.linalg.norm(log.e[ten])
    assert decay == pytest.approx(math.exp(-slowest_rate() * (log.t[-1] - log.t[ten])), rel=0.1)


def steady_state(robot: str, model_error: float) -> tuple[float, float]:
    """(|e| [m], e_θ [rad]) of the constant robot-frame error with the model error.

    The plant gives V = V_c / (1 + ε); ω = g ω_c with g = 1 for (2,0) (r and L scale alike)
    and g = 1/(1 + ε) for (1,1) (ω = V tan β / L with tan β = L ω_c / V_c). Steady: ω = ω^d,
    ė_y = 0 gives e_x = V^d sin e_θ / ω^d, the ω law gives
    e_y = (ω^d (1/g − 1) − K_θ e_θ) / (K_y V^d sinc e_θ), and ė_x = 0 leaves one equation
    ω^d e_y + V^d cos e_θ − (V^d cos e_θ + K_x e_x) / (1 + ε) = 0, solved by bisection.
    """
    w, v = ANGULAR_SPEED, REFERENCE_SPEED
    g = 1.0 if robot == "diff_drive" else 1.0 / (1.0 + model_error)

    def errors(heading: float) -> tuple[float, float]:
        ex = v * math.sin(heading) / w
        ey = (w * (1.0 / g - 1.0) - KTHETA * heading) / (KY * v * np.sinc(heading / np.pi))
        return ex, ey

    def residual(heading: float) -> float:
        ex, ey = errors(heading)
        return w * ey + v * math.cos(heading) - (v * math.cos(heading) + KX * ex) / (1.0 + model_error)

    low, high = -0.3, 0.3
    assert residual(low) * residual(high) < 0
    for _ in range(80):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if residual(low) * residual(middle) > 0 else (low, middle)
    ex, ey = errors(low)
    return math.hypot(ex, ey), low


@pytest.mark.parametrize("robot", ["diff_drive", "tricycle"])
@pytest.mark.parametrize("model_error", [0.1, -0.1])
def test_model_error_steady_state_and_world_frame_oscillation(robot, model_error):
    log = run_episode(robot, "lyapunov", model_error=model_error)
    magnitude, heading = steady_state(robot, model_error)
    # At 20 s the slow mode (0.303 s⁻¹) has left about 1 % of the start transient.
    assert log.eth[-1] == pytest.approx(heading, rel=0.02)
    assert np.linalg.norm(log.e[-1]) == pytest.approx(magnitude, rel=0.02)
    frequency, bin_width = dominant_frequency(log.t, log.e[:, 0])
    assert abs(frequency - ANGULAR_SPEED / (2.0 * np.pi)) <= bin_width


def _tricycle_command(speed: float, yaw_rate: float) -> tuple[float, float]:
    """(φ̇3, β̇) of the tricycle law for an observation giving V = speed, ω = yaw_rate, β = 0.

    With V^d = 0: V = K_x e_x and ω = ω^d + K_θ e_θ; e_θ = 0.
    """
    layout = ObservationLayout("tricycle")
    fields = {name: np.zeros(1) for name in layout.names}
    fields["heading_error_cos"] = np.ones(1)
    fields["position_error_x"] = np.array([speed / KX])
    fields["reference_yaw_rate"] = np.array([yaw_rate])
    controller = Lyapunov("tricycle", TricycleParams(), DT)
    action, _ = controller.predict(layout.pack(**fields)[0])
    return float(action[0]), float(action[1])


def test_tricycle_steering_angle_forms():
    """β_des = atan(L ω V / max(V², v_min²)), reached by β̇ = (β_des − β)/dt (deadbeat)."""
    params = TricycleParams()
    wheelbase, v_min = params.wheelbase, 0.05
    # Forwards: atan(L ω / V); the drive command is V / (r cos β̄), β̄ = β_des / 2 mid-period.
    drive, rate = _tricycle_command(1.0, 0.5)
    beta = math.atan(wheelbase * 0.5 / 1.0)
    assert rate * DT == pytest.approx(beta, rel=1e-5)
    assert drive == pytest.approx(1.0 / (params.wheel_radius * math.cos(beta / 2)), rel=1e-5)
    # Reversing: the geometry flips (turning left backwards steers right), still atan(L ω / V).
    _, rate = _tricycle_command(-1.0, 0.5)
    assert rate * DT == pytest.approx(math.atan(wheelbase * 0.5 / -1.0), rel=1e-5)
    # Standstill: no angle gives any ω, the wheel stays straight.
    drive, rate = _tricycle_command(0.0, 0.5)
    assert (drive, rate) == (0.0, 0.0)
    # Below v_min: the angle fades with V (achieved ω = ω V² / v_min²).
    _, rate = _tricycle_command(0.02, 0.05)
    assert rate * DT == pytest.approx(math.atan(wheelbase * 0.05 * 0.02 / v_min**2), rel=1e-5)
    # Beyond the rate limit the loop saturates at max_steering_rate.
    _, rate = _tricycle_command(0.1, 5.0)
    assert rate == pytest.approx(params.max_steering_rate)
