"""Step-latency statistics in constant memory: a run of any length keeps a fixed histogram, not
one number per step (a list of floats grew the grid process by about 0.9 MiB a minute at
h = 1/240 s, measured with bench/soak.py).

Bins are logarithmic, BINS_PER_DECADE per decade from 1 us to 1000 s, so a median or a 99th
percentile is read to within half a bin (about 0.6 %); the maximum is exact.
"""
import math

import numpy as np

BINS_PER_DECADE = 200
LOW_S, HIGH_S = 1e-6, 1e3


class LatencyStats:
    def __init__(self):
        self.decades = math.log10(HIGH_S / LOW_S)
        self.counts = np.zeros(int(round(self.decades * BINS_PER_DECADE)) + 2, dtype=np.int64)  # + under, over
        self.n = 0
        self.max_s = 0.0

    def add(self, seconds: float) -> None:
        if seconds <= LOW_S:
            j = 0
        else:
            j = min(1 + int(math.log10(seconds / LOW_S) * BINS_PER_DECADE), self.counts.size - 1)
        self.counts[j] += 1
        self.n += 1
        if seconds > self.max_s:
            self.max_s = seconds

    def percentile_s(self, q: float) -> float:
        """The q-th percentile [s] (the geometric middle of its bin); 0 when empty."""
        if self.n == 0:
            return 0.0
        j = int(np.searchsorted(np.cumsum(self.counts), math.ceil(q / 100.0 * self.n)))
        if j == 0:
            return min(LOW_S, self.max_s)
        if j >= self.counts.size - 1:                # beyond HIGH_S: only the maximum is known
            return self.max_s
        return min(LOW_S * 10 ** ((j - 0.5) / BINS_PER_DECADE), self.max_s)
