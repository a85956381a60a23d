"""Matrix-pencil fit (analysis/matrix_pencil.py) on synthetic signals of known modes.

Every expected frequency, damping ratio and amplitude below is one that the test itself put
into the signal (closed-form damped sinusoids), not a number the fit printed. The two modes
resemble those of docs/model.md section 12 (a ~4.8 Hz, zeta ~0.15 mechanical mode and a ~1.9 Hz,
zeta ~0.45 electromechanical mode).
"""
import numpy as np
import pytest

from wind_emulator.analysis.matrix_pencil import (
    PencilError, dominant_modes, hankel_matrix, matrix_pencil, model_order, reconstruct,
)

FS_HZ = 240.0      # sample rate [Hz] (the emulator's default step 1/240 s)
DURATION_S = 3.0
#: (damped frequency [Hz], damping ratio, amplitude, phase [rad]) synthesised below
MODES = ((4.8, 0.15, 1.0, 0.3), (1.9, 0.45, 0.4, -1.0))
OFFSET = 1.01      # a constant the fit must remove (like a speed in pu)
SNR_DB = 40.0
SEED = 20240501


def damped_sinusoid(t, frequency_hz, zeta, amplitude, phase_rad):
    """A e^(sigma t) cos(omega_d t + phi), lambda = -zeta omega_n + j omega_d,
    omega_d = omega_n sqrt(1 - zeta^2): the mode's damped frequency is frequency_hz."""
    omega_d = 2 * np.pi * frequency_hz
    sigma = zeta * omega_d / np.sqrt(1 - zeta ** 2)
    return amplitude * np.exp(-sigma * t) * np.cos(omega_d * t + phase_rad)


def two_modes(noise=False):
    t = np.arange(round(FS_HZ * DURATION_S)) / FS_HZ
    clean = sum(damped_sinusoid(t, *m) for m in MODES)
    y = OFFSET + clean
    if noise:
        # SNR over the window: noise power = signal power / 10^(SNR/10)
        std = np.sqrt(np.mean(clean ** 2) / 10 ** (SNR_DB / 10))
        y = y + std * np.random.default_rng(SEED).standard_normal(t.size)
    return t, y


def test_noiseless_two_modes_recovered_to_1e_6():
    t, y = two_modes()
    result = matrix_pencil(y, 1 / FS_HZ)
    found = dominant_modes(result, max_modes=2)
    assert len(found) == 2
    # round-off alone limits the fit; 1e-6 relative / absolute leaves a wide margin
    for mode, (f, zeta, a, phi) in zip(found, MODES):
        assert mode.frequency_hz == pytest.approx(f, rel=1e-6)
        assert mode.damping_ratio == pytest.approx(zeta, abs=1e-6)
        assert mode.amplitude == pytest.approx(a, rel=1e-6)
        assert mode.phase_rad == pytest.approx(phi, abs=1e-6)
        omega_d = 2 * np.pi * f
        sigma = -zeta * omega_d / np.sqrt(1 - zeta ** 2)
        assert mode.eigenvalue == pytest.approx(complex(sigma, omega_d), rel=1e-6)
    assert result.explained_fraction == pytest.approx(1.0, abs=1e-9)
    assert np.max(np.abs(reconstruct(result, t) - y)) < 1e-9


def test_noisy_two_modes_within_1_percent_and_0_02_damping():
    _, y = two_modes(noise=True)
    result = matrix_pencil(y, 1 / FS_HZ)
    found = dominant_modes(result, max_modes=2)
    assert len(found) == len(MODES) == 2, found
    # tolerances of the brief: frequency 1 % (the ~0.05 Hz needed to tell the section-12
    # cases apart), damping ratio 0.02 absolute
    for mode, (f, zeta, _, _) in zip(found, MODES):
        assert mode.frequency_hz == pytest.approx(f, rel=0.01)
        assert mode.damping_ratio == pytest.approx(zeta, abs=0.02)
    # noise power is 1e-4 of the oscillation's; what the fit leaves is about that
    assert result.explained_fraction > 0.99
    # the noise floor criterion keeps the two pairs (+ the residual offset), not noise modes
    assert result.order <= 6


def test_order_override_and_relative_threshold_alone_overfits_noise():
    _, y = two_modes(noise=True)
    assert matrix_pencil(y, 1 / FS_HZ, order=4).order == 4
    # without the noise-floor term the 1e-3 threshold keeps noise singular values
    assert matrix_pencil(y, 1 / FS_HZ, noise_factor=0.0).order > 20


def test_pure_exponential_decay_is_a_real_mode():
    t = np.arange(round(FS_HZ * DURATION_S)) / FS_HZ
    tau_s, a = 0.4, 2.0
    result = matrix_pencil(a * np.exp(-t / tau_s), 1 / FS_HZ)
    top = result.modes[0]
    assert top.is_real and top.frequency_hz == 0.0
    assert top.eigenvalue.imag == 0.0
    assert top.eigenvalue.real == pytest.approx(-1 / tau_s, rel=1e-6)
    assert top.damping_ratio == pytest.approx(1.0)
    assert top.amplitude == pytest.approx(a, rel=1e-6)
    # no oscillating mode in a pure decay
    assert dominant_modes(result) == []
    assert result.explained_fraction == pytest.approx(1.0, abs=1e-9)


def test_modes_sorted_by_amplitude_pairs_reported_once():
    _, y = two_modes()
    result = matrix_pencil(y, 1 / FS_HZ)
    amplitudes = [m.amplitude for m in result.modes]
    assert amplitudes == sorted(amplitudes, reverse=True)
    assert all(m.eigenvalue.imag >= 0.0 and m.frequency_hz >= 0.0 for m in result.modes)
    # two conjugate pairs and one real mode (the offset left after removing the mean)
    assert result.order == 2 * 2 + 1 and len(result.modes) == 3


def test_model_order_criteria():
    s = np.array([1.0, 0.5, 0.2, 2e-4, 1e-4, 1e-4, 1e-4])
    assert model_order(s) == 3                        # 1e-3 relative threshold
    assert model_order(s, rel_threshold=1e-5, noise_factor=0.0) == 7
    # cumulative energy sum s_i^2 / sum s^2 = 0.775, 0.969, 0.99999997, ...
    assert model_order(s, energy_fraction=0.7) == 1
    assert model_order(s, energy_fraction=0.8) == 2
    assert model_order(s, energy_fraction=0.99) == 3


def test_hankel_layout():
    y = np.arange(6.0)
    assert hankel_matrix(y, 2).tolist() == [[0, 1, 2], [1, 2, 3], [2, 3, 4], [3, 4, 5]]


def test_errors():
    with pytest.raises(PencilError, match="at least 8 samples, got 5"):
        matrix_pencil(np.ones(5), 0.01)
    with pytest.raises(PencilError, match=r"sample period dt_s = 0 s must be positive"):
        matrix_pencil(np.ones(20), 0.0)
    with pytest.raises(PencilError, match=r"order M = 30 is outside \[1, min\(L, N - L\)\]"):
        matrix_pencil(np.sin(np.arange(30.0)), 0.01, order=30)
    with pytest.raises(PencilError, match="2 non-finite samples"):
        matrix_pencil(np.r_[np.ones(10), np.nan, np.inf], 0.01)
