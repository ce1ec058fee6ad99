"""The filter's tuning read from a run's recorded IMU spec (uuvgen.navigate.setup)."""

import numpy as np

from uuvgen.config.imu import ImuSpec
from uuvgen.navigate.setup import process_noise


def test_a_run_with_an_error_free_imu_tunes_a_noise_free_filter():
    """`generate --imu none` records ImuSpec.IDEAL_TEXT, which is not YAML; the filter read
    it as YAML and stopped with an internal error. It is the ideal spec, tuned exactly as a
    run that records no spec at all."""
    assert ImuSpec.from_recorded(ImuSpec.IDEAL_TEXT).is_ideal
    assert ImuSpec.from_recorded(None).is_ideal
    noise, bias_prior, _ = process_noise(ImuSpec.IDEAL_TEXT)
    ideal, ideal_prior, _ = process_noise(None)
    assert np.array_equal(bias_prior, ideal_prior)
    assert np.all(np.asarray(bias_prior) <= 1e-9)     # the floor that keeps P invertible
    for name, value in vars(noise).items():
        assert np.array_equal(np.asarray(value), np.asarray(vars(ideal)[name])), name


def test_a_recorded_spec_round_trips():
    from pathlib import Path

    import yaml

    paths = sorted((Path(__file__).resolve().parents[1] / "vehicles" / "imu").glob("*.yaml"))
    assert paths
    for path in paths:
        spec = ImuSpec.from_recorded(path.read_text())
        assert spec == ImuSpec.model_validate(yaml.safe_load(path.read_text()))
        assert not spec.is_ideal
