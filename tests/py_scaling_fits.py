"""crater_client.fits on synthetic data with known exponents and noise: the power law
(D_c ∝ H^{1/4}), the δ φ^n collapse (n = 9/2) and Katsuragi's drag (d₁, κ). Each fit must
recover its constant within 3 of its reported σ, that σ must be of the size the noise implies
(neither zero nor absurd), and over many synthetic studies the reported σ must match the actual
spread of the estimates."""
import pathlib
import sys
import warnings

import numpy as np

from crater_test_support import CraterTestCase, run_tests

H_POINTS = np.array([0.02, 0.05, 0.1, 0.3, 0.7, 1.0])
PHIS = np.array([0.55, 0.58, 0.61, 0.64])
NOISE = 0.03  # relative scatter between replicas (beds)


def power_law_study(rng, replicas=3):
    h = np.repeat(H_POINTS, replicas)
    return h, 0.05 * h**0.25 * np.exp(rng.normal(0.0, NOISE, h.size))


def collapse_study(rng, replicas=3, n=4.5):
    """δ = A H^{1/3} φ^{−n}, φ and H measured per replica around each study point's nominal."""
    h = np.repeat(np.tile(H_POINTS, len(PHIS)), replicas)
    phi_nominal = np.repeat(np.repeat(PHIS, len(H_POINTS)), replicas)
    phi = phi_nominal + rng.normal(0.0, 0.003, h.size)
    total = h + 0.02 + rng.normal(0.0, 0.002, h.size)
    delta = 0.01 * total ** (1 / 3) * phi**-n * np.exp(rng.normal(0.0, NOISE, h.size))
    return delta, phi, total, np.column_stack([phi_nominal, h])


def expected_slope_sigma(log_x, noise):
    """σ of an ordinary least-squares slope: noise / (Σ (log x − mean)²)^{1/2}."""
    return noise / np.sqrt(np.sum((log_x - log_x.mean()) ** 2))


def synthetic_studies(fits, replicas, studies):
    """(b, σ_b, n, σ_n) of many synthetic studies, σ by bootstrap."""
    rows = []
    for seed in range(studies):
        rng = np.random.default_rng(100 + seed)
        f = fits.fit_power_law(*power_law_study(rng, replicas), n_boot=400, seed=seed)
        delta, phi, total, point = collapse_study(rng, replicas)
        c = fits.fit_collapse_exponent(delta, phi, total, groups=point, n_boot=400, seed=seed)
        rows.append((f.exponent, f.exponent_sigma, c.n, c.n_sigma))
    return np.array(rows).T


def trajectory(speed, d1, kappa_per_mass, g=9.81, dt=2e-5):
    """(a_y, y, V) of a sphere under exactly a_y = V²/d₁ + (κ/m_p) y − g until it stops."""
    y, v, rows = 0.0, speed, []
    while v > 0:
        a = v * v / d1 + kappa_per_mass * y - g
        rows.append((a, y, v))
        v_half = v - 0.5 * dt * a
        y += dt * v_half
        v = v_half - 0.5 * dt * (v_half * v_half / d1 + kappa_per_mass * y - g)
    return np.array(rows)


class ScalingFitsTest(CraterTestCase):
    @classmethod
    def setUpClass(cls):
        sys.path.insert(0, str(pathlib.Path(cls.source_dir) / "client" / "python"))
        from crater_client import fits
        cls.fits = fits

    def test_power_law(self):
        fits = self.fits
        h, d_c = power_law_study(np.random.default_rng(1))
        f = fits.fit_power_law(h, d_c)
        sigma = expected_slope_sigma(np.log(h), NOISE)
        self.expect(abs(f.exponent - 0.25) < 3 * f.exponent_sigma,
                    f"D_c ∝ H^b: b = {f.exponent:.4f} ± {f.exponent_sigma:.4f} (bootstrap), true 1/4")
        # With 3 replicas at 6 points a σ estimate scatters by ~27 % itself: 0.4-2.5 × is > 2 of that.
        self.expect(0.4 * sigma < f.exponent_sigma < 2.5 * sigma and 0.4 * sigma < f.exponent_sigma_cov < 2.5 * sigma,
                    f"σ_b bootstrap {f.exponent_sigma:.4f}, covariance {f.exponent_sigma_cov:.4f}: "
                    f"the noise implies {sigma:.4f}")
        self.expect(abs(f.prefactor - 0.05) < 3 * f.prefactor_sigma and f.prefactor_sigma > 0,
                    f"A = {f.prefactor:.5f} ± {f.prefactor_sigma:.5f}, true 0.05")
        self.expect(f.exponent_interval[0] < f.exponent < f.exponent_interval[1] and f.n_points == 6,
                    f"95 % interval {f.exponent_interval[0]:.4f}–{f.exponent_interval[1]:.4f}, 6 points")
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            single = fits.fit_power_law(H_POINTS, 0.05 * H_POINTS**0.25 * (1 + 0.01 * np.arange(6)))
        self.expect(np.isnan(single.exponent_sigma) and caught and single.exponent_sigma_cov > 0,
                    "without replicas the bootstrap σ is NaN (with a warning), the covariance σ remains")

    def test_collapse(self):
        fits = self.fits
        delta, phi, total, point = collapse_study(np.random.default_rng(2))
        c = fits.fit_collapse_exponent(delta, phi, total, groups=point)
        self.expect(abs(c.n - 4.5) < 3 * c.n_sigma, f"δ φ^n collapse: n = {c.n:.3f} ± {c.n_sigma:.3f}, true 9/2")
        self.expect(0.02 < c.n_sigma < 0.5 and 0.5 < c.n_sigma / c.n_sigma_cov < 2,
                    f"σ_n bootstrap {c.n_sigma:.3f}, covariance {c.n_sigma_cov:.3f}")
        self.expect(abs(c.exponent - 1 / 3) < 3 * c.exponent_sigma, f"master law δ φ^n ∝ H^{c.exponent:.3f}")
        at_fit, at_zero = c.scatter, fits.collapse_scatter(0.0, delta, phi, total)
        self.expect(at_fit <= fits.collapse_scatter(c.n + 0.3, delta, phi, total) and at_fit < 0.5 * at_zero,
                    f"scatter {at_fit:.3f} at n = {c.n:.2f}, larger at n ± 0.3 and {at_zero:.3f} at n = 0")

    def test_calibration(self, studies=300):
        fits = self.fits
        b, sigma_b, n, sigma_n = synthetic_studies(fits, 3, studies)
        for name, value, sigma, true in [("b", b, sigma_b, 0.25), ("n", n, sigma_n, 4.5)]:
            spread, reported = np.std(value), np.sqrt(np.mean(sigma**2))
            # The spread of 300 estimates is itself known to ~4 %. The plain bootstrap (no
            # small-sample factor) reports 0.82 × at 3 replicas and fails this.
            self.expect(0.88 < reported / spread < 1.12 and abs(np.mean(value) - true) < 3 * spread / np.sqrt(studies),
                        f"{studies} studies of 3 replicas: {name} = {np.mean(value):.4f}, spread {spread:.4f}, "
                        f"reported σ (rms) {reported:.4f}")
            # The σ of 3 replicas scatters, so 2σ holds the truth ~92 % of the time (95 % for a known σ).
            inside = np.mean(np.abs(value - true) < 2 * sigma)
            self.expect(0.86 <= inside <= 0.98, f"{name}: 2σ intervals hold the true value in {inside:.1%}")

    def test_katsuragi(self):
        fits = self.fits
        d1, kappa, mass = 0.0189, 37.6287, 0.0138986
        rng = np.random.default_rng(3)
        runs = [trajectory(v, d1, kappa / mass) for v in (0.6, 1.0, 1.4, 2.0, 2.6, 3.2, 3.8, 4.4)]
        a_y = np.concatenate([r[::10, 0] for r in runs])
        a_y = a_y + rng.normal(0.0, 5.0, a_y.size)  # m/s², the noise of a measured deceleration
        y = np.concatenate([r[::10, 1] for r in runs])
        v = np.concatenate([r[::10, 2] for r in runs])
        label = np.concatenate([np.full(len(r[::10]), i) for i, r in enumerate(runs)])
        k = fits.fit_katsuragi_drag(a_y, y, v, mass=mass, runs=label)
        self.expect(abs(k.d1 - d1) < 3 * k.d1_sigma_cov and 0 < k.d1_sigma_cov < 0.05 * d1,
                    f"d₁ = {k.d1 * 1e3:.3f} ± {k.d1_sigma_cov * 1e3:.3f} mm (covariance), true 18.9")
        self.expect(abs(k.kappa - kappa) < 3 * k.kappa_sigma_cov and 0 < k.kappa_sigma_cov < 0.2 * kappa,
                    f"κ = {k.kappa:.2f} ± {k.kappa_sigma_cov:.2f} N/m (covariance), true 37.63")
        self.expect(abs(k.xi - mass / d1) < 3 * k.xi_sigma_cov, f"ξ = {k.xi:.4f} kg/m, true {mass / d1:.4f}")
        self.expect(k.n_runs == 8 and 0.3 < k.d1_sigma_boot / k.d1_sigma_cov < 3
                    and 0.3 < k.kappa_sigma_boot / k.kappa_sigma_cov < 3,
                    f"bootstrap over 8 runs: σ_d₁ {k.d1_sigma_boot * 1e3:.3f} mm, σ_κ {k.kappa_sigma_boot:.2f}")


if __name__ == "__main__":
    run_tests()
