"""The agent's history ``H = <s_i, w_i, C_i>``, of which VIP uses the last ``N`` samples."""

from __future__ import annotations

import numpy as np


class History:
    """A ring buffer of the last ``capacity`` samples, kept in arrival order."""

    def __init__(self, context_dim: int, param_dim: int, capacity: int):
        self.capacity = int(capacity)
        self._s = np.empty((self.capacity, context_dim))
        self._w = np.empty((self.capacity, param_dim))
        self._C = np.empty(self.capacity)
        self._n = 0  # samples ever added
        self._start = 0

    def __len__(self) -> int:
        return min(self._n, self.capacity)

    @property
    def total(self) -> int:
        """Samples added since the start (including those the window dropped)."""
        return self._n

    def add(self, contexts: np.ndarray, params: np.ndarray, costs: np.ndarray) -> None:
        n = len(costs)
        keep = min(n, self.capacity)  # rows older than the window are dropped at once
        slots = (self._n + (n - keep) + np.arange(keep)) % self.capacity
        self._s[slots] = contexts[n - keep :]
        self._w[slots] = params[n - keep :]
        self._C[slots] = costs[n - keep :]
        self._n += n

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(s, w, C)`` of the window, oldest first."""
        n = len(self)
        if self._n <= self.capacity:
            order = np.arange(n)
        else:
            order = (np.arange(n) + self._n) % self.capacity
        return self._s[order], self._w[order], self._C[order]
