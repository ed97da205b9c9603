"""Box spaces: gymnasium.spaces.Box when gymnasium is importable, else a faithful stand-in.

The stand-in has what gainsched's environments and most RL code use of a Box: ``low``, ``high``,
``shape``, ``dtype``, ``sample()``, ``contains()`` (also ``x in box``), ``seed()`` and
``is_bounded()``, with gymnasium's sampling rule (uniform where both bounds are finite, shifted
exponential where one is, normal where neither is).
"""

import numpy as np

try:  # pragma: no cover - gymnasium is not packaged by Debian
    from gymnasium.spaces import Box  # noqa: F401

    HAVE_GYMNASIUM = True
except ImportError:
    HAVE_GYMNASIUM = False

    class Box:
        """A (possibly unbounded) box in R^n, as gymnasium.spaces.Box."""

        def __init__(self, low, high, shape=None, dtype=np.float64, seed=None):
            """The box [low, high] of `shape` (from low or high when None) and dtype; ValueError when low > high."""
            self.dtype = np.dtype(dtype)
            if shape is None:
                shape = np.shape(low) if np.ndim(low) else np.shape(high)
            self.shape = tuple(int(n) for n in shape)
            self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
            self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
            if np.any(self.low > self.high):
                raise ValueError(f"Box: low {self.low} exceeds high {self.high}")
            self._np_random = None
            if seed is not None:
                self.seed(seed)

        @property
        def np_random(self):
            """numpy.random.Generator of sample(): seeded by seed(), else on first use."""
            if self._np_random is None:
                self.seed()
            return self._np_random

        def seed(self, seed=None):
            """Seeds sample()'s generator; returns [seed], as gymnasium does."""
            self._np_random = np.random.default_rng(seed)
            return [seed]

        def is_bounded(self, manner="both"):
            """Whether every bound is finite: "both", "below" or "above"."""
            below = bool(np.all(np.isfinite(self.low)))
            above = bool(np.all(np.isfinite(self.high)))
            return {"both": below and above, "below": below, "above": above}[manner]

        def sample(self, mask=None):
            """A random point: uniform where both bounds are finite, exponential from a finite one, normal where neither is."""
            rng = self.np_random
            low, high = self.low.astype(np.float64), self.high.astype(np.float64)
            both = np.isfinite(low) & np.isfinite(high)
            only_low = np.isfinite(low) & ~np.isfinite(high)
            only_high = ~np.isfinite(low) & np.isfinite(high)
            neither = ~np.isfinite(low) & ~np.isfinite(high)
            value = np.empty(self.shape)
            value[both] = rng.uniform(low[both], high[both])
            value[only_low] = low[only_low] + rng.exponential(size=only_low.sum())
            value[only_high] = high[only_high] - rng.exponential(size=only_high.sum())
            value[neither] = rng.normal(size=neither.sum())
            return value.astype(self.dtype)

        def contains(self, x):
            """Whether `x` has the box's shape, a dtype that casts to its own, and lies within the bounds."""
            x = np.asarray(x)
            return bool(
                x.shape == self.shape
                and np.can_cast(x.dtype, self.dtype, casting="same_kind")
                and np.all(x >= self.low)
                and np.all(x <= self.high)
            )

        def __contains__(self, x):
            return self.contains(x)

        def __eq__(self, other):
            return (
                isinstance(other, Box)
                and self.shape == other.shape
                and self.dtype == other.dtype
                and np.array_equal(self.low, other.low)
                and np.array_equal(self.high, other.high)
            )

        def __repr__(self):
            return f"Box({self.low}, {self.high}, {self.shape}, {self.dtype})"
