"""humanobs.blobs.noise_sigma: the image-noise estimate the detection thresholds scale with."""

from __future__ import annotations

import numpy as np
import pytest

from humanobs.blobs import noise_sigma


@pytest.mark.parametrize("sigma", [2.0, 6.0, 15.0])
def test_noise_estimate_recovers_white_noise(sigma):
    rng = np.random.default_rng(1)
    image = np.clip(np.rint(rng.normal(128.0, sigma, (240, 320, 3))), 0, 255).astype(np.uint8)
    # Rounding to integers adds 1/12 of variance.
    assert noise_sigma(image) == pytest.approx(np.hypot(sigma, np.sqrt(1 / 12)), rel=0.05)


def test_noise_estimate_ignores_edges():
    rng = np.random.default_rng(2)
    image = np.full((200, 200, 3), 40.0)
    image[:, 100:] = 220.0  # a strong vertical edge
    image[60:90, 20:50] = 180.0
    noisy = np.clip(np.rint(image + rng.normal(0.0, 4.0, image.shape)), 0, 255).astype(np.uint8)
    assert noise_sigma(noisy) == pytest.approx(4.0, rel=0.08)


@pytest.mark.parametrize("shape", [(5, 5), (6, 7, 3), (31, 40, 3)])
def test_integer_histogram_median_equals_the_float_path(shape):
    # uint8 images take the exact histogram median; float images the sorting median.
    rng = np.random.default_rng(sum(shape))
    for _ in range(5):
        image = rng.integers(0, 256, shape).astype(np.uint8)
        assert noise_sigma(image) == noise_sigma(image.astype(np.float32))
    flat = np.full(shape, 9, np.uint8)
    assert noise_sigma(flat) == 0.0
