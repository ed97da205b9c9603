"""Plant.derivatives and Plant.jacobian: one point, a batch, and the Jacobian as the derivative
of the derivatives."""

import numpy as np
import pytest


@pytest.fixture(scope="module")
def plant(static_pid):
    return static_pid.plant


def initial(plant):
    return np.array([s["initial"] for s in plant.states])


def test_declared_variables(plant):
    assert [s["name"] for s in plant.states] == ["Ca", "Cb", "Cc", "T", "V"]
    assert [u["name"] for u in plant.inputs] == ["Tc", "Fin"]
    assert plant.time_unit == "min"
    assert plant.plugin == "cstr"
    assert all({"name", "unit", "lower", "upper", "nominal"} <= set(u) for u in plant.inputs)
    assert all({"name", "unit", "default", "value"} <= set(p) for p in plant.parameters)


def test_batch_rows_equal_single_points(plant):
    rng = np.random.default_rng(2)
    x = initial(plant) * rng.uniform(0.9, 1.1, size=(8, 5))
    u = np.array([u["nominal"] for u in plant.inputs]) * rng.uniform(0.95, 1.05, size=(8, 2))
    batch = plant.derivatives(0.0, x, u)
    assert batch.shape == (8, 5)
    for i in range(8):
        np.testing.assert_array_equal(batch[i], plant.derivatives(0.0, x[i], u[i]))
    # One row broadcasts against a batch.
    np.testing.assert_array_equal(plant.derivatives(0.0, x, u[0])[3],
                                  plant.derivatives(0.0, x[3], u[0]))


def test_jacobian_is_the_derivative_of_the_derivatives(plant):
    assert plant.has_jacobian
    x = initial(plant)
    jacobian = plant.jacobian(0.0, x)
    assert jacobian.shape == (5, 5)
    # Central differences, step 1e-6 relative: truncation and rounding both below 1e-6 relative
    # of the Jacobian's largest entry.
    numeric = np.empty((5, 5))
    for j in range(5):
        h = 1e-6 * max(1.0, abs(x[j]))
        up, down = x.copy(), x.copy()
        up[j] += h
        down[j] -= h
        numeric[:, j] = (plant.derivatives(0.0, up) - plant.derivatives(0.0, down)) / (2 * h)
    scale = np.abs(jacobian).max()
    np.testing.assert_allclose(jacobian, numeric, rtol=0, atol=1e-6 * scale)
    batch = plant.jacobian(0.0, np.tile(x, (3, 1)))
    assert batch.shape == (3, 5, 5)
    np.testing.assert_array_equal(batch[1], jacobian)


def test_parameters_change_the_physics(plant):
    x = initial(plant)
    p = np.array([q["value"] for q in plant.parameters])
    np.testing.assert_array_equal(plant.derivatives(0.0, x, p=p), plant.derivatives(0.0, x))
    if len(p):
        changed = p.copy()
        changed[0] *= 1.5
        assert not np.array_equal(plant.derivatives(0.0, x, p=changed), plant.derivatives(0.0, x))


def test_input_and_disturbance_jacobians(plant):
    x = initial(plant)
    u = np.array([v["nominal"] for v in plant.inputs])
    d = np.array([v["nominal"] for v in plant.disturbances])
    by_u = plant.jacobian(0.0, x, u, d, wrt="u")
    by_d = plant.jacobian(0.0, x, u, d, wrt="d")
    assert by_u.shape == (5, 2) and by_d.shape == (5, 1)
    # dV/dt = Fin - Fout: 1 per unit of Fin, nothing from Tc; dT/dt depends on Tc through the
    # jacket, UA / (V rho Cp).
    assert by_u[4].tolist() == [0.0, 1.0]
    assert by_u[3, 0] == pytest.approx(5e4 / (102.0 * 1000.0 * 0.239), rel=1e-9)
    # dCa/dt = (Fin Caf - Fout Ca)/V - r: d/dCaf = Fin / V (differences: 1e-7 relative).
    assert by_d[0, 0] == pytest.approx(100.0 / 102.0, rel=1e-7)
    with pytest.raises(ValueError, match="wrt='p': expected 'x', 'u' or 'd'"):
        plant.jacobian(0.0, x, wrt="p")
