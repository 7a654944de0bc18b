import numpy as np
import pytest

import taylorik as tk


@pytest.mark.parametrize("path", [tk.paths.tricuspid(0.5), tk.paths.astroid(0.15), tk.paths.circle(0.2)])
def test_velocity_is_the_derivative_of_position(path):
    t = np.linspace(0.1, 9.9, 50)
    dt = 1e-5
    fd = (path.position(t + dt) - path.position(t - dt)) / (2 * dt)
    # central differences: error ≈ dt²·|p'''| ≈ 1e-9 here, rounding ≈ 1e-16/dt ≈ 1e-11
    np.testing.assert_allclose(path.velocity(t), fd, atol=1e-7, rtol=0)


@pytest.mark.parametrize("path", [tk.paths.tricuspid(0.5), tk.paths.astroid(0.15)])
def test_starts_and_ends_at_rest_on_a_closed_shape(path):
    ends = np.array([0.0, path.period])
    np.testing.assert_allclose(path.velocity(ends), 0, atol=1e-15)
    np.testing.assert_allclose(path.position(ends)[0], path.position(ends)[1], atol=1e-12)
    assert np.all(path.position(np.linspace(0, 10, 7))[:, 2] == 0)  # in the base x-y plane


def test_shapes_are_the_papers():
    phi = np.linspace(0, 2 * np.pi, 9)
    np.testing.assert_allclose(
        tk.paths.tricuspid(0.5).shape(phi)[:, 0], 0.5 * (2 * np.cos(phi) + np.cos(2 * phi))
    )
    np.testing.assert_allclose(tk.paths.astroid(0.15).shape(phi)[:, 1], 0.15 * np.sin(phi) ** 3)
