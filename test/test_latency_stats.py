"""grid_bus.latency.LatencyStats: percentiles within half a log bin of the exact ones, constant memory."""
import numpy as np

from grid_bus.latency import BINS_PER_DECADE, LatencyStats

HALF_BIN = 10 ** (0.5 / BINS_PER_DECADE) - 1      # relative half width of a bin: 0.58 %


def test_median_p99_and_max_of_a_skewed_sample_match_numpy():
    rng = np.random.default_rng(7)
    x = rng.lognormal(mean=np.log(1e-3), sigma=0.8, size=200_000)   # step latencies around 1 ms
    stats = LatencyStats()
    size = stats.counts.nbytes
    for v in x:
        stats.add(float(v))
    assert stats.counts.nbytes == size and stats.n == x.size
    for q in (50, 99):
        exact = np.percentile(x, q, method="inverted_cdf")
        assert abs(stats.percentile_s(q) / exact - 1) <= 1.05 * HALF_BIN, q
    assert stats.max_s == x.max()


def test_empty_and_out_of_range_values():
    stats = LatencyStats()
    assert stats.percentile_s(50) == 0.0
    stats.add(0.0)
    stats.add(5000.0)               # beyond the last bin: still counted, the maximum exact
    assert stats.n == 2 and stats.max_s == 5000.0 and stats.percentile_s(100) == 5000.0
