"""The figures of docs/contact.md on FASTSIM on the profile (model fastsim) against FASTSIM on the Hertz ellipse.

1. The wear of one passage with the track's force of Table 1 at 20 m/s (the ``fastsim_20ms``
   example), xi = 1e-3, eta = 2e-4, phi = 0.3 1/m: FASTSIM on the profile's patch (the simplified
   theory's normal contact, :mod:`railrough.components.contact.fastsim_profile`) against FASTSIM on
   the Hertz ellipse of the rail's curvature averaged over the patch (the model's earlier path,
   written here again as the reference, 200 elements), on the smooth rail and on one harmonic at the
   ISO 3095 limit (its band's rms) at 20, 10, 4 and 2 cm: the means' ratio and the largest pointwise
   difference over the mean; then a 4 cm harmonic of 100 um, where no ellipse exists (1/R_eff < 0).
2. The same wear against the elements per static half-length (20, 40, 80, 120: the default 120).
3. The cost of one passage (600 positions), FASTSIM on the profile against the ellipse.
4. The wear's response to a harmonic of 0.1 um at 2 cm (constant force 100 kN, the harmonic's wear per
   unit roughness) on 600, 900 and 1200 points, in partial slip (xi = 1e-3) and in full slip (2e-2).
5. FASTSIM's own response ``Re T_n`` below its patch length, where its wear is cut (the cut lifted
   here): 20, 12, 6, 4, 3 and 2 mm on 600 and 1200 points, xi = 1e-3 (positive: worn away).
6. The linear growth of the profile through the track's force and the contact (harmonics 26-43 of the bay,
   2.3-1.4 cm, at 20 m/s: ``tests/reference/linear_growth.py``) on 600, 1200 and 2400 points, and on 600
   points with 40, 80, 160 and 320 elements per half-length: the fastest mode's rate in dB per 10^6 passages.

    python benchmarks/fastsim_profile.py
"""

from __future__ import annotations

import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "reference"))
from linear_growth import linear_growth  # noqa: E402  (the tests' reference method)

#: the ISO 3095 limit [dB re 1 um] at 20, 10, 4, 2 cm (shared/reference/iso3095_limit.csv)
ISO = {0.20: 11.0, 0.10: 4.9, 0.04: -3.2, 0.02: -6.2}
SPEED = 20.0
CREEPAGES = ([1e-3], [2e-4], [0.3])


def ellipse_wear(params, F, r, xi, eta, phi, speed):
    """FASTSIM on the centre line of the local Hertz ellipse at each position (None where none exists)."""
    from railrough.components.contact.elastic import elastic_from_params
    from railrough.components.contact.fastsim import fastsim
    from railrough.components.contact.hertz import hertz_ellipse, hertz_line, patch_curvature
    from railrough.components.contact.wear import _deposit

    el = elastic_from_params(params)
    N, h = r.size, params.period_m / r.size
    kappa = np.full(N, 1.0 / params.wheel.radius_m)
    for _ in range(2):
        a, _ = hertz_line(F / params.contact.width_m, kappa, el.e_star)
        kappa = patch_curvature(params.wheel.radius_m, r, h, a)
        if not np.all(kappa > 0):
            return None
    ell = hertz_ellipse(F, kappa, 1.0 / params.contact.transverse_radius_m, el.e_star)
    nx = 200
    res = fastsim(ell.a, ell.b, F, xi, eta, phi, mu=params.contact.friction_coefficient,
                  G=el.shear_modulus_Pa, nu=el.poisson_ratio, speed=speed, nx=nx, y_over_b=[0.0])
    kr = params.contact.wear_constant_kg_N_m / params.rail.density_kg_m3
    elem = kr * res.power_density[:, 0, ::-1] * (2.0 * ell.a[:, None] / nx) / speed
    return _deposit(N, h, np.arange(N), np.asarray(ell.a), elem)


def main() -> int:
    import railrough.components.contact.wear as wear_module
    from railrough.components.config.scenario import load_parameters
    from railrough.components.contact.wear import passage_wear
    from railrough.components.track.interaction import WheelTrackInteraction

    warnings.simplefilter("ignore")
    params = load_parameters().replace(**{"operation.speed_m_s": SPEED, "contact.model": "fastsim"})
    N, L = params.period_points, params.period_m
    x = np.arange(N) * L / N
    sim = WheelTrackInteraction(params)
    print(f"1. one passage, FASTSIM on the profile against FASTSIM on the local ellipse (track force at {SPEED:g} m/s)")
    print("   profile                 mean ratio - 1   max |difference| / mean")
    cases = [("smooth", np.zeros(N))]
    for lam, level in ISO.items():
        amp = np.sqrt(2) * 1e-6 * 10 ** (level / 20)
        cases.append((f"{lam * 100:g} cm, {amp * 1e6:.2f} um", amp * np.cos(2 * np.pi * round(L / lam) * x / L + 0.7)))
    cases.append(("4 cm, 100 um", 100e-6 * np.cos(2 * np.pi * 15 * x / L + 0.7)))
    for name, r in cases:
        F = np.clip(sim.solve(r).force, 0.0, None)
        wp = passage_wear(params, F, r, *CREEPAGES, model="fastsim", speed=SPEED)
        we = ellipse_wear(params, F[0], r, CREEPAGES[0][0], CREEPAGES[1][0], CREEPAGES[2][0], SPEED)
        if we is None:
            print(f"   {name:22s}  no ellipse (1/R_eff <= 0); on the profile: mean {wp.mean():.3e} m, "
                  f"max / mean {wp.max() / wp.mean():.3g}, min / max {wp.min() / wp.max():+.3g} (the cut's ringing)")
            continue
        print(f"   {name:22s}  {wp.mean() / we.mean() - 1:+.4f}           {np.abs(wp - we).max() / we.mean():.4f}")

    print("\n2. elements per static half-length (the mean wear against 320 elements, 4 cm at the ISO limit)")
    r = cases[3][1]
    F = np.clip(sim.solve(r).force, 0.0, None)
    keep = wear_module.FASTSIM_POINTS_PER_HALF_LENGTH
    means = {}
    try:
        for ppa in (20, 40, 80, 120, 320):
            wear_module.FASTSIM_POINTS_PER_HALF_LENGTH = ppa
            means[ppa] = passage_wear(params, F, r, *CREEPAGES, model="fastsim", speed=SPEED)
    finally:
        wear_module.FASTSIM_POINTS_PER_HALF_LENGTH = keep
    for ppa in (20, 40, 80, 120):
        d = means[ppa] - means[320]
        print(f"   {ppa:4d}: mean {means[ppa].mean() / means[320].mean() - 1:+.5f}, max |difference| / mean "
              f"{np.abs(d).max() / means[320].mean():.5f}")

    print("\n3. cost of one passage (600 positions, best of 5)")
    def best(fn):
        t = []
        for _ in range(5):
            t0 = time.perf_counter()
            fn()
            t.append(time.perf_counter() - t0)
        return min(t)
    tp = best(lambda: passage_wear(params, F, r, *CREEPAGES, model="fastsim", speed=SPEED))
    te = best(lambda: ellipse_wear(params, F[0], r, CREEPAGES[0][0], CREEPAGES[1][0], CREEPAGES[2][0], SPEED))
    print(f"   on the profile {tp * 1e3:.1f} ms, on the ellipse {te * 1e3:.1f} ms: ratio {tp / te:.2f}")

    print("\n4. the wear's response to 0.1 um at 2 cm (harmonic 30, 100 kN): Re, Im per unit roughness")

    def response(points, xi):
        q = params.replace(**{"numerics.grid_points": points})
        xq = np.arange(points) * L / points
        Fq = np.full((1, points), 1e5)
        r = 1e-7 * np.cos(2 * np.pi * 30 * xq / L)
        w0 = passage_wear(q, Fq, np.zeros(points), [xi], [0.0], [0.0], speed=SPEED)
        w1 = passage_wear(q, Fq, r, [xi], [0.0], [0.0], speed=SPEED)
        R = np.fft.rfft(w1 - w0)[30] / np.fft.rfft(r)[30]
        return f"{R.real:+.3e} {R.imag:+.3e}"

    for xi in (1e-3, 2e-2):
        print(f"   xi = {xi:g}: " + "; ".join(f"{points}: {response(points, xi)}" for points in (600, 900, 1200)))
    try:
        for ppa, grids in ((40, (600,)), (80, (600,)), (120, (600, 1200)), (160, (600,)), (320, (600,))):
            wear_module.FASTSIM_POINTS_PER_HALF_LENGTH = ppa
            print(f"   xi = 0.001, {ppa} elements per half-length: "
                  + "; ".join(f"{points}: {response(points, 1e-3)}" for points in grids))
    finally:
        wear_module.FASTSIM_POINTS_PER_HALF_LENGTH = keep

    print("\n5. own response Re T_n per passage below the patch length (the cut lifted), xi = 0.001")
    from railrough.components.contact.wear import own_response

    cut = wear_module.FASTSIM_SHORTEST_HALF_LENGTHS
    try:
        wear_module.FASTSIM_SHORTEST_HALF_LENGTHS = 0.0
        for points in (600, 1200):
            q = params.replace(**{"numerics.grid_points": points})
            T = own_response(q, [1e-3], [0.0], [0.0], points=points)
            print(f"   {points}: " + "  ".join(f"{L / round(L / lam) * 1e3:.0f} mm {T[round(L / lam) - 1].real:+.2e}"
                                               for lam in (0.02, 0.012, 0.006, 0.004, 0.003, 0.002)))
    finally:
        wear_module.FASTSIM_SHORTEST_HALF_LENGTHS = cut

    print("\n6. linear growth of harmonics 26-43 (2.3-1.4 cm) at 20 m/s, xi = 0.001, the fastest mode")
    def fastest(points):
        rate = linear_growth(params.replace(**{"numerics.grid_points": points}), np.arange(26, 44))[0]
        return f"{rate.real * 1e6 * 20 / np.log(10):+.2f}"

    print("   " + ", ".join(f"{points} points {fastest(points)}" for points in (600, 1200, 2400))
          + f" dB per 10^6 passages ({keep} elements per half-length)")
    try:
        for ppa in (40, 80, 160, 320):
            wear_module.FASTSIM_POINTS_PER_HALF_LENGTH = ppa
            print(f"   {ppa} elements per half-length, 600 points: {fastest(600)}")
    finally:
        wear_module.FASTSIM_POINTS_PER_HALF_LENGTH = keep
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
