"""The contact on the profile (steady2d, quasi-steady) against the transient 2D model, one passage.

Profiles of one harmonic at 4 mm, 1 cm and 3 cm, each at half the amplitude where the wheel
would lose contact with part of the profile (``2 p0 / (E* k)`` below the patch length, a full
contact's pressure swing; ``1 / (R k^2)`` above it, the curvature of the wheel), constant force
100 kN, xi = 1e-3 at 40 m/s.  The transient model (Kalker's 2D theory on a rail-fixed grid of
a/20, its normal contact solved on the profile at every step) follows each rail point through
the patch: the difference is the transient's memory.  Printed: the mean wear of each, and the
wear's harmonic at the profile's (amplitude over the mean, phase against the profile).

    python benchmarks/contact_transient.py
"""

from __future__ import annotations

import time
import warnings

import numpy as np


def main() -> int:
    from railrough.components.config.scenario import load_parameters
    from railrough.components.contact import wear as W
    from railrough.components.contact.elastic import elastic_from_params
    from railrough.components.contact.hertz import hertz_line

    warnings.simplefilter("ignore")
    params = load_parameters()
    N, L = params.period_points, params.period_m
    h = L / N
    x = np.arange(N) * h
    el = elastic_from_params(params)
    R = params.wheel.radius_m
    a, p0 = (float(v) for v in hertz_line(1e5 / params.contact.width_m, 1.0 / R, el.e_star))
    force = np.full(N, 1e5)
    print(f"Hertz patch: a = {a * 1e3:.2f} mm, p0 = {p0 / 1e6:.0f} MPa")
    print("wavelength  amplitude   model        mean wear      harmonic / mean   phase [deg]   time")
    for lam in (0.004, 0.01, 0.03):
        n = round(L / lam)
        k = 2 * np.pi * n / L
        lost = 2 * p0 / (el.e_star * k) if lam < 2 * a else 1.0 / (R * k * k)
        amp = 0.5 * lost
        r = amp * np.cos(k * x)
        for model in ("steady2d", "transient2d"):
            t0 = time.perf_counter()
            if model == "steady2d":
                w = W.passage_wear(params, force[None, :], r, [1e-3], [0.0], [0.0], model="steady2d")
            else:
                kappa = np.full(N, 1.0 / R)
                w = W._transient_wheel(params, force, kappa, r, 1e-3, N, h, params.operation.speed_m_s,
                                       normal="nonhertz")
            c = np.fft.rfft(w)[n] * 2 / N
            ref = np.fft.rfft(r)[n] * 2 / N
            print(f"{lam * 100:7.1f} cm  {amp * 1e6:7.2f} um   {model:11s}  {w.mean() * 1e9:.4f} nm     "
                  f"{abs(c) / w.mean():.4f}           {np.degrees(np.angle(c / ref)):7.1f}   "
                  f"{time.perf_counter() - t0:6.1f} s", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
