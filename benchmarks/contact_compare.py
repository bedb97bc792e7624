"""Reference comparisons of the contact models, printed for docs/contact.md.

    /tmp/venv/bin/python benchmarks/contact_compare.py

1. The 2D Carter case of Vollebregt's CONTACT documentation.
2. FASTSIM against Kalker's linear theory and the saturation mu N.
3. One-passage wear on the smooth rail: 2D (Carter, transient) vs FASTSIM,
   with the smooth-rail force of ``railrough.components.track.interaction`` when available
   (else a constant 100 kN), and the sensitivity of FASTSIM to the rail's
   transverse radius.
"""

from __future__ import annotations

import numpy as np

from railrough.components.config.scenario import load_parameters
from railrough.components.contact.carter import carter
from railrough.components.contact.elastic import elastic_from_params
from railrough.components.contact.fastsim import fastsim
from railrough.components.contact.hertz import hertz_ellipse, hertz_line
from railrough.components.contact.kalker import kalker_coefficients
from railrough.components.contact.wear import passage_wear


def carter_case():
    G, nu = 82e9, 0.28
    e_star = G / (1 - nu)
    P, R = 178.9e3, 0.5
    a, p0 = (float(v) for v in hertz_line(P, 1 / R, e_star))
    sol = carter(a, p0, 0.3, -2.4e-4, e_star)
    print("CONTACT 2D Carter case (R 500 mm, 178.9 N/mm, G 82 GPa, nu 0.28, mu 0.3, xi -2.4e-4)")
    print(f"  a = {a * 1e3:.4f} mm, Fx/(mu Fn) = {sol.force_per_width / (0.3 * P):.4f} (ref 0.64), "
          f"a'/a = {sol.adhesion_fraction:.4f} (ref 0.6)")


def fastsim_vs_kalker():
    p = load_parameters()
    el = elastic_from_params(p)
    ell = hertz_ellipse(1e5, 1 / p.wheel.radius_m, 1 / p.contact.transverse_radius_m, el.e_star)
    a, b = float(ell.a), float(ell.b)
    G, nu = el.shear_modulus_Pa, el.poisson_ratio
    c11, c22, c23 = kalker_coefficients(a / b, nu)
    print(f"FASTSIM vs Kalker, Table 1 ellipse a = {a * 1e3:.3f} mm, b = {b * 1e3:.3f} mm, "
          f"a/b = {a / b:.4f}, nu = {nu:.4f}: C11 {c11:.4f}, C22 {c22:.4f}, C23 {c23:.4f}")
    for n in (20, 50, 100):
        r1 = fastsim(a, b, 1e5, 1e-7, mu=0.3, G=G, nu=nu, nx=n, ny=n)
        r2 = fastsim(a, b, 1e5, 0.0, 1e-7, mu=0.3, G=G, nu=nu, nx=n, ny=n)
        r3 = fastsim(a, b, 1e5, 0.0, 0.0, 1e-5, mu=0.3, G=G, nu=nu, nx=n, ny=n)
        rs = fastsim(a, b, 1e5, 0.05, mu=0.3, G=G, nu=nu, nx=n, ny=n)
        print(f"  {n:3d} x {n:<3d}: Fx/(-G ab C11 xi) = {float(r1.fx) / (-G * a * b * c11 * 1e-7):.5f}, "
              f"Fy/(-G ab C22 eta) = {float(r2.fy) / (-G * a * b * c22 * 1e-7):.5f}, "
              f"Fy/(-G (ab)^1.5 C23 phi) = {float(r3.fy) / (-G * (a * b) ** 1.5 * c23 * 1e-5):.5f}, "
              f"|Fx|/(mu N) at xi = 0.05: {abs(float(rs.fx)) / 3e4:.5f}")


def wear_comparison():
    p = load_parameters()
    N = p.numerics.grid_points
    try:
        from railrough.components.track.interaction import WheelTrackInteraction

        res = WheelTrackInteraction(p).solve(None)
        force = np.atleast_2d(np.asarray(res.force))[:1]
        label = "smooth-rail force of railrough.components.track.interaction (40 m/s)"
    except ImportError:
        force = np.full((1, N), p.wheel.static_load_N)
        label = "constant 100 kN (railrough.components.track.interaction not available)"
    rough = np.zeros(N)
    xi = [p.contact.creepage_long]
    w_c = passage_wear(p, force, rough, xi, [0], [0], model="carter")
    w_t = passage_wear(p, force, rough, xi, [0], [0], model="transient2d")
    w_f = passage_wear(p, force, rough, xi, [0], [0], model="fastsim")
    print(f"one-passage wear, {label}: F {force.min() / 1e3:.1f} .. {force.max() / 1e3:.1f} kN")
    for name, w in (("carter", w_c), ("transient2d", w_t), ("fastsim", w_f)):
        print(f"  {name:12s} mean {w.mean() * 1e9:.4f} nm, min {w.min() * 1e9:.4f}, max {w.max() * 1e9:.4f}, "
              f"peak-to-peak {np.ptp(w) * 1e9:.4f} nm")
    print(f"  ratio fastsim/transient2d: mean {w_f.mean() / w_t.mean():.3f}, "
          f"peak-to-peak {np.ptp(w_f) / np.ptp(w_t):.3f}; transient2d/carter mean {w_t.mean() / w_c.mean():.4f}; "
          f"correlation fastsim~transient2d {np.corrcoef(w_f, w_t)[0, 1]:.3f}")
    el = elastic_from_params(p)
    print("  FASTSIM sensitivity to the transverse rail radius (mean force):")
    Fm = float(force.mean())
    a2d = float(hertz_line(Fm / p.contact.width_m, 1 / p.wheel.radius_m, el.e_star)[0])
    for Rt in (0.3, 0.5, 0.8, 1.0, 1.55, 2.5, 5.0, 10.0):
        q = p.replace(**{"contact.transverse_radius_m": Rt})
        w = passage_wear(q, force, rough, xi, [0], [0], model="fastsim")
        ell = hertz_ellipse(Fm, 1 / p.wheel.radius_m, 1 / Rt, el.e_star)
        print(f"    R_t = {Rt:5.2f} m: a = {float(ell.a) * 1e3:.2f} mm, b = {float(ell.b) * 1e3:.2f} mm, "
              f"area/(2a_2D * 2b) = {np.pi * float(ell.a * ell.b) / (2 * a2d * p.contact.width_m):.3f}, "
              f"wear mean {w.mean() * 1e9:.4f} nm = {w.mean() / w_t.mean():.3f} x 2D, "
              f"peak-to-peak {np.ptp(w) / np.ptp(w_t):.3f} x 2D")


if __name__ == "__main__":
    carter_case()
    print()
    fastsim_vs_kalker()
    print()
    wear_comparison()
