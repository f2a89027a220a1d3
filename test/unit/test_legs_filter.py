"""The constant-velocity filter on Sigma_H: little lag on a walk, less noise at rest."""

import numpy as np

from adaptive_guide.legs import ConstantVelocityFilter


def test_constant_velocity_is_followed_without_lag():
    kf = ConstantVelocityFilter(accel_std_mps2=2.0, meas_std_m=0.05, max_speed_mps=3.0)
    v = np.array([1.2, -0.3])
    kf.reset(np.zeros(2))
    for k in range(1, 40):
        kf.predict(0.1)
        kf.update(v * 0.1 * k)
    assert np.hypot(*(kf.position - v * 3.9)) < 0.005
    np.testing.assert_allclose(kf.velocity, v, atol=0.02)
    # a 5-scan moving average would lag by 2 scans: 0.25 m at 1.2 m/s
    assert np.hypot(*(kf.position - v * 3.9)) < 0.1 * np.hypot(*(v * 0.2))


def test_noise_at_rest_is_reduced():
    rng = np.random.default_rng(1)
    kf = ConstantVelocityFilter(accel_std_mps2=2.0, meas_std_m=0.05, max_speed_mps=3.0)
    kf.reset(np.zeros(2))
    z = rng.normal(0.0, 0.03, (300, 2))
    out = []
    for zk in z:
        kf.predict(0.1)
        kf.update(zk)
        out.append(kf.position)
    out = np.array(out[50:])
    assert out.std() < 0.75 * z[50:].std()


def test_speed_is_bounded_and_non_positive_dt_does_not_predict():
    kf = ConstantVelocityFilter(accel_std_mps2=50.0, meas_std_m=0.01, max_speed_mps=3.0)
    kf.reset(np.zeros(2))
    kf.predict(0.1)
    kf.update(np.array([5.0, 0.0]))  # a 50 m/s jump
    assert np.hypot(*kf.velocity) <= 3.0 + 1e-9
    x = kf.x.copy()
    kf.predict(0.0)
    kf.predict(-0.1)
    np.testing.assert_array_equal(kf.x, x)
