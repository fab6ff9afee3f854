"""Random cable cases spanning large robots, with the edge cases of the cable models."""

from __future__ import annotations

import numpy as np


def random_cases(rng: np.random.Generator, n: int = 240) -> dict[str, np.ndarray]:
    """x_b 0.05-30 m, z_b -20..20 m, EA 1e4-1e7 N, w 0.05-20 N/m, L0 0.9-1.2 chord, and:
    near-vertical cables (x_b/L down to 1e-6), L0 within 1e-9 of the chord, L0 up to 1.5 L."""
    x = rng.uniform(0.05, 30.0, n)
    z = rng.uniform(-20.0, 20.0, n)
    EA = 10.0 ** rng.uniform(4.0, 7.0, n)
    w = 10.0 ** rng.uniform(np.log10(0.05), np.log10(20.0), n)
    ratio = rng.uniform(0.9, 1.2, n)
    k = n // 6
    # near-vertical: x_b/L from 1e-6 to 1e-2
    chord = np.hypot(x, z)
    x[:k] = chord[:k] * 10.0 ** rng.uniform(-6.0, -2.0, k)
    ratio[:k] = rng.uniform(0.995, 1.5, k)
    # within 1e-9 of the chord
    ratio[k : 2 * k] = 1.0 + rng.uniform(-1e-9, 1e-9, k)
    # very slack
    ratio[2 * k : 3 * k] = rng.uniform(1.3, 1.5, k)
    L0 = np.hypot(x, z) * ratio
    return {"x_b": x, "z_b": z, "L0": L0, "EA": EA, "w": w}
