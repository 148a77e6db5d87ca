import numpy as np
import pytest

from riskwarn_env.risk import survival_risk


def test_survival_starts_at_one_and_never_increases(rng):
    rates = rng.exponential(2.0, (50, 60))
    survival, risk = survival_risk(rates, 0.1, 0.3)
    np.testing.assert_array_equal(survival[:, 0], 1.0)
    assert np.all(np.diff(survival, axis=-1) <= 0.0)
    assert np.all((risk >= 0.0) & (risk <= 1.0))


def test_constant_rate_matches_closed_form():
    # rate r and escape e over T: R = r / (r + e) * (1 - exp(-(r + e) T))
    r, e, t = 0.7, 0.3, 6.0
    _, risk = survival_risk(np.full(60, r), 0.1, e)
    assert risk == pytest.approx(r / (r + e) * (1 - np.exp(-(r + e) * t)), rel=1e-12)


def test_zero_rates_and_zero_escape_give_zero_risk():
    survival, risk = survival_risk(np.zeros((3, 10)), 0.1, 0.0)
    np.testing.assert_array_equal(risk, 0.0)
    np.testing.assert_array_equal(survival, 1.0)


def test_later_events_count_less():
    early = np.zeros(60)
    early[5] = 5.0
    late = np.zeros(60)
    late[50] = 5.0
    assert survival_risk(early, 0.1, 0.3)[1] > survival_risk(late, 0.1, 0.3)[1]
