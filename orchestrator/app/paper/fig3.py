"""Fig. 3 of Sheng et al. (2006): transient 2D traction and slip over a sinusoidal rail.

A single wheel at 40 m/s with the static load (100 kN) as normal force and
longitudinal creepage 0.001 rolls over a sinusoidal roughness of wavelength
0.04 m and amplitude 10 um.  The transient 2D model
(:func:`railrough.components.contact.transient2d.rolling_2d`, Hertz pressure with
1/R_eff = 1/R - r'' at each step) gives the traction and slip velocity in the
patch at t = 0, 0.25, 0.5, 0.75 and 1 ms (wheel at x = 0 ... 0.04 m).

``fig3.csv``: ``t_ms, x_mm`` (position in the patch relative to the wheel
centre, + ahead), ``traction_Pa`` (tangential traction on the rail, in the
rolling direction), ``slip_velocity_m_s`` (of the wheel relative to the rail).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from railrough.components.contact.elastic import elastic_from_params
from railrough.components.contact.hertz import hertz_line
from railrough.components.contact.transient2d import rolling_2d

from ..style import DOUBLE, OVER, pyplot, save_png

DESCRIPTION = "transient 2D traction and slip velocity over a 40 mm, 10 um sinusoidal rail (40 m/s)"

WAVELENGTH_M = 0.04
AMPLITUDE_M = 10e-6
TIMES_MS = (0.0, 0.25, 0.5, 0.75, 1.0)


def compute(params, points_per_cm: int = 64):
    """Return ``{t_ms: (x_rel_m, traction_on_rail_Pa, slip_m_s)}`` for the five instants."""
    c = params.contact
    V = params.operation.speed_m_s
    el = elastic_from_params(params)
    F = params.wheel.static_load_N
    R = params.wheel.radius_m
    k = 2.0 * np.pi / WAVELENGTH_M
    dx = 0.01 / points_per_cm
    t_end = max(TIMES_MS) * 1e-3
    x_end = V * t_end
    warm = 0.06
    n0 = int(round(warm / dx))
    S = n0 + int(round(x_end / dx)) + 1
    centres = (np.arange(S) - n0) * dx
    kappa = 1.0 / R + AMPLITUDE_M * k * k * np.sin(k * centres)  # r = A sin(kx): 1/R - r''
    a, p0 = hertz_line(F / c.width_m, kappa, el.e_star)
    rec = {int(round(V * t * 1e-3 / dx)) + n0: t for t in TIMES_MS}
    pad = int(np.ceil(2 * a.max() / dx)) + 4
    x0 = centres[0] - pad * dx
    res = rolling_2d(x0, dx, S + 2 * pad, centres, c.creepage_long, mu=c.friction_coefficient,
                     e_star=el.e_star, speed=V, ref_length=c.width_m, half_length=a, p0=p0,
                     record=rec.keys())
    out = {}
    for r in res.records:
        inside = r.pressure > 0.0  # drop the panel that has just left the patch
        out[rec[r.step]] = ((r.x - r.centre)[inside], -r.traction[inside], r.slip_velocity[inside])
    return out


def make(out_dir: Path, params) -> list[Path]:
    plt = pyplot()

    data = compute(params)
    out_dir = Path(out_dir)
    csv_path = out_dir / "fig3.csv"
    with csv_path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_ms", "x_mm", "traction_Pa", "slip_velocity_m_s"])
        for t in TIMES_MS:
            x, q, s = data[t]
            for xi, qi, si in zip(x, q, s):
                w.writerow([f"{t:g}", f"{xi * 1e3:.6g}", f"{qi:.6g}", f"{si:.6g}"])
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=DOUBLE, sharex=True)
    V = params.operation.speed_m_s
    period_ms = 1e3 * WAVELENGTH_M / V
    for i, t in enumerate(TIMES_MS):
        x, q, s = data[t]
        # Colours and line styles tell the times apart; a time one wavelength after the first (t = 1 ms) lies
        # on it, drawn with open markers over it.
        again = i > 0 and abs(t - TIMES_MS[0] - period_ms) < 1e-9
        style = {"color": f"C{i}", "linestyle": ("-", "--", "-.", ":", "-")[i % 5]}
        if again:
            style.update(OVER)
        label = f"t = {t:g} ms (x = {V * t * 1e-3:.2f} m)" + (": one wavelength on, as t = 0" if again else "")
        ax1.plot(x * 1e3, q / 1e6, label=label, **style)
        ax2.plot(x * 1e3, s, label=label, **style)
    ax1.set_ylabel("tangential stress on the rail (MPa)")
    ax1.set_title("(a) tangential contact stress")
    ax2.set_ylabel("slip velocity (m/s)")
    ax2.set_xlabel("position in the contact patch, relative to the wheel centre (mm)")
    ax2.set_title("(b) slip velocity")
    ax1.legend()
    fig.suptitle("Transient 2D contact, 40 mm / 10 µm sinusoidal rail, ξ = 0.001")
    png = save_png(fig, out_dir / "fig3.png")
    return [csv_path, png]
