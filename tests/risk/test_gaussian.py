import numpy as np
import pytest
from scipy.stats import multivariate_normal

from riskwarn_env.risk import gaussian_overlap, rotated_covariance


def random_covariances(rng, n):
    var_lon = rng.uniform(0.1, 25.0, n)
    var_lat = rng.uniform(0.1, 5.0, n)
    heading = rng.uniform(-np.pi, np.pi, n)  # arbitrary, so pairs cross at any angle
    return rotated_covariance(var_lon, var_lat, heading)


def test_matches_scipy_density_on_random_inputs(rng):
    n = 200
    mu_a, mu_b = rng.normal(0, 5, (n, 2)), rng.normal(0, 5, (n, 2))
    cov_a, cov_b = random_covariances(rng, n), random_covariances(rng, n)
    got = gaussian_overlap(mu_a, cov_a, mu_b, cov_b)
    want = np.array(
        [multivariate_normal(mean=np.zeros(2), cov=cov_a[i] + cov_b[i]).pdf(mu_b[i] - mu_a[i]) for i in range(n)]
    )
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-300)


def test_crossing_headings_perpendicular(rng):
    cov_a = rotated_covariance(9.0, 1.0, 0.0)
    cov_b = rotated_covariance(9.0, 1.0, np.pi / 2)
    d = np.array([1.5, -2.0])
    want = multivariate_normal(mean=np.zeros(2), cov=cov_a + cov_b).pdf(d)
    assert gaussian_overlap(np.zeros(2), cov_a, d, cov_b) == pytest.approx(want, rel=1e-12)
    # perpendicular crossing makes the sum isotropic: 10 I
    np.testing.assert_allclose(cov_a + cov_b, 10.0 * np.eye(2), atol=1e-12)


def test_broadcasts_over_leading_dimensions(rng):
    mu_a = rng.normal(size=(3, 1, 2))
    mu_b = rng.normal(size=(1, 4, 2))
    cov = random_covariances(rng, 4).reshape(1, 4, 2, 2)
    got = gaussian_overlap(mu_a, np.eye(2), mu_b, cov)
    assert got.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            want = multivariate_normal(mean=mu_a[i, 0], cov=np.eye(2) + cov[0, j]).pdf(mu_b[0, j])
            assert got[i, j] == pytest.approx(want, rel=1e-10)


def test_symmetric_in_the_two_vehicles(rng):
    mu_a, mu_b = rng.normal(size=(10, 2)), rng.normal(size=(10, 2))
    cov_a, cov_b = random_covariances(rng, 10), random_covariances(rng, 10)
    np.testing.assert_allclose(
        gaussian_overlap(mu_a, cov_a, mu_b, cov_b), gaussian_overlap(mu_b, cov_b, mu_a, cov_a), rtol=1e-13
    )


@pytest.mark.parametrize(
    ("mu_a", "cov_a", "message"),
    [
        (np.zeros(3), np.eye(2), "mu_a must have shape"),
        (np.zeros(2), np.eye(3), "cov_a must have shape"),
        (np.zeros(2), -2 * np.eye(2), "positive definite"),
    ],
)
def test_bad_shapes_and_values_raise(mu_a, cov_a, message):
    with pytest.raises(ValueError, match=message):
        gaussian_overlap(mu_a, cov_a, np.zeros(2), np.eye(2))


def test_rotated_covariance_is_rotation():
    heading = 0.3
    r = np.array([[np.cos(heading), -np.sin(heading)], [np.sin(heading), np.cos(heading)]])
    np.testing.assert_allclose(rotated_covariance(4.0, 0.5, heading), r @ np.diag([4.0, 0.5]) @ r.T, atol=1e-14)
