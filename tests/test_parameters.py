"""Parameter validation: clear errors naming the parameter and its range."""

import math

import pytest

from fpm_drake.fpm.parameters import (
    FpmParams,
    OmniWheelParams,
    RotationalParams,
    TranslationalParams,
    method_params,
)

pytestmark = pytest.mark.fast


@pytest.mark.parametrize("factory, kwargs, message", [
    (TranslationalParams, {"epsilon": 0.0}, r"translational.epsilon must be > 0"),
    (TranslationalParams, {"epsilon": -1.0}, r"translational.epsilon"),
    (TranslationalParams, {"eta": 1.0}, r"translational.eta must be >= 0 and < 1"),
    (TranslationalParams, {"eta": -0.1}, r"translational.eta"),
    (TranslationalParams, {"v_min": 0.6}, r"translational.v_min must be >= 0 and <= 0.5"),
    (TranslationalParams, {"sensing_range": math.inf}, r"translational.sensing_range"),
    (TranslationalParams, {"safety_distance": -0.1}, r"translational.safety_distance"),
    (RotationalParams, {"omega_min": 2.0}, r"rotational.omega_min must be >= 0 and <= 1"),
    (RotationalParams, {"window_half_width": -0.1}, r"rotational.window_half_width"),
    (RotationalParams, {"hysteresis": 2.0}, r"rotational.hysteresis"),
    (RotationalParams, {"omega_gain": math.nan}, r"rotational.omega_gain"),
    (OmniWheelParams, {"gradient_angle": 0.0}, r"wheels.gradient_angle must be > 0"),
    (OmniWheelParams, {"max_wheel_speed": -1.0}, r"wheels.max_wheel_speed"),
    (FpmParams, {"num_directions": 35}, r"num_directions must be an integer >= 36"),
    (FpmParams, {"num_directions": 360.5}, r"num_directions"),
    (FpmParams, {"control_period": 0.0}, r"control_period must be >= 0.001 and <= 1"),
])
def test_invalid_values_name_the_parameter_and_range(factory, kwargs, message):
    with pytest.raises(ValueError, match=message):
        factory(**kwargs)


def test_paper_defaults():
    p = FpmParams()
    assert (p.capsule.radius, p.capsule.left, p.capsule.right) == (0.3, 0.3, 0.3)
    t = p.translational
    assert (t.sensing_range, t.safety_distance, t.eta, t.epsilon, t.v_max, t.v_min) == (
        4.0, 0.3, 0.2, 1.0, 0.5, 0.0)
    assert p.alpha == 4.0  # α defaults to the range a
    assert p.num_directions == 360


def test_method_names_are_checked():
    with pytest.raises(ValueError, match="method must be one of 'capsule', 'circle'"):
        method_params("square")
