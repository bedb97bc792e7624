"""The figures of docs/contact.md on the contact on the profile (model steady2d) against Carter's.

1. The wear of one passage, steady2d against carter, with the track's force of Table 1 at
   40 m/s, on the smooth rail and on one harmonic at the ISO 3095 limit (its band's rms) at
   20, 10, 4 and 2 cm: the means' ratio and the largest pointwise difference over the mean.
2. The contact's own response ``T_n`` to harmonic ``n`` of the profile (``own_response``:
   wear per passage per unit roughness at constant force) for both models, and the largest
   block an explicit update keeps stable, ``2 Re T / |T|^2`` (none where ``Re T < 0``).
3. The response of steady2d's wear to a harmonic of 0.5 um at 3.2 cm and 0.3 um at 1 cm and
   0.05 um at 3 mm (constant force) on 600, 1200 and 2400 points: its relative difference from
   2400 points.

    python benchmarks/contact_profile.py
"""

from __future__ import annotations

import warnings

import numpy as np

#: the ISO 3095 limit [dB re 1 um] at 20, 10, 4, 2 cm (shared/reference/iso3095_limit.csv)
ISO = {0.20: 11.0, 0.10: 4.9, 0.04: -3.2, 0.02: -6.2}


def main() -> int:
    from railrough.components.config.scenario import load_parameters
    from railrough.components.contact.wear import own_response, passage_wear
    from railrough.components.track.interaction import WheelTrackInteraction

    warnings.simplefilter("ignore")
    params = load_parameters()
    N, L = params.period_points, params.period_m
    x = np.arange(N) * L / N
    sim = WheelTrackInteraction(params)
    print("1. one passage, steady2d against carter (track force at 40 m/s, xi = 1e-3)")
    print("   profile                 mean ratio - 1   max |difference| / mean")
    cases = [("smooth", np.zeros(N))]
    for lam, level in ISO.items():
        amp = np.sqrt(2) * 1e-6 * 10 ** (level / 20)
        cases.append((f"{lam * 100:g} cm, {amp * 1e6:.2f} um", amp * np.cos(2 * np.pi * round(L / lam) * x / L + 0.7)))
    for name, r in cases:
        F = sim.solve(r).force
        wc = passage_wear(params, F, r, [1e-3], [0.0], [0.0], model="carter")
        ws = passage_wear(params, F, r, [1e-3], [0.0], [0.0], model="steady2d")
        print(f"   {name:22s}  {ws.mean() / wc.mean() - 1:+.4f}           {np.abs(ws - wc).max() / wc.mean():.4f}")

    print("\n2. the contact's own response T_n (per passage per unit roughness, constant force)")
    print("   wavelength   steady2d T            carter T              largest stable block (steady2d / carter)")
    Ts = own_response(params, [1e-3], [0.0], [0.0], model="steady2d")
    Tc = own_response(params, [1e-3], [0.0], [0.0], model="carter")
    for n in (10, 19, 30, 60, 120, 200, N // 2 - 2):
        def stable(T):
            return f"{2 * T.real / abs(T) ** 2:9.3g}" if T.real > 0 else "     none"
        ts, tc = Ts[n - 1], Tc[n - 1]
        print(f"   {L / n * 100:7.3g} cm   {ts.real:+.2e}{ts.imag:+.2e}i   {tc.real:+.2e}{tc.imag:+.2e}i   "
              f"{stable(ts)} / {stable(tc)}")

    print("\n3. steady2d's response to a harmonic on 600, 1200 and 2400 points (constant force)")
    print("   wavelength   |r_n|     600 / 2400 - 1   1200 / 2400 - 1")
    for n, amp in ((19, 0.5e-6), (61, 0.3e-6), (200, 0.05e-6)):
        resp = {}
        for points in (600, 1200, 2400):
            p = params.replace(**{"numerics.grid_points": points})
            xx = np.arange(points) * L / points
            r = amp * np.cos(2 * np.pi * n * xx / L + 0.4)
            w = passage_wear(p, np.full((1, points), 1e5), r, [1e-3], [0.0], [0.0], model="steady2d")
            resp[points] = np.fft.rfft(w)[n] / points
        print(f"   {L / n * 100:7.3g} cm   {amp * 1e6:.2f} um   {abs(resp[600] / resp[2400] - 1):.4f}"
              f"           {abs(resp[1200] / resp[2400] - 1):.4f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
