"""Fig. 4 of Sheng et al. (2006): FASTSIM wear-rate map and one-passage wear.

The smooth-rail normal force of a single wheel at 40 m/s (the force of
Fig. 2(b), from :class:`railrough.components.track.interaction.WheelTrackInteraction`) and
longitudinal creepage 0.001 only (the paper's case).

``fig4a.csv``: ``x_mm, y_mm, wear_rate_m_s`` — the FASTSIM local wear rate
``K q s / rho`` over the contact ellipse (transverse rail radius
``contact.transverse_radius_m``, 1.55 m) at the position of maximum force.
``fig4b.csv``: ``x_m, wear_2d_m, wear_fastsim_m`` — the wear on the centre
line after one passage along the bay by the transient 2D model and by
FASTSIM.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from railrough.components.contact.wear import fastsim_wear_rate_map, passage_wear
from railrough.components.track.interaction import WheelTrackInteraction

from ..style import SINGLE, pyplot, save_png

DESCRIPTION = "FASTSIM local wear-rate map at the maximum force and one-passage wear, 2D vs FASTSIM (40 m/s)"


def smooth_rail_force(params):
    """Positions (N,) and normal force (W, N) of the wheels on the smooth rail."""
    res = WheelTrackInteraction(params).solve(None)
    return np.asarray(res.x, dtype=float), np.atleast_2d(np.asarray(res.force, dtype=float))


def compute(params, x=None, force=None):
    """The data of both panels; ``x``, ``force`` default to the smooth-rail interaction."""
    if force is None:
        x, force = smooth_rail_force(params)
    force = np.atleast_2d(force)[:1]
    N = force.shape[1]
    kmax = int(np.argmax(force[0]))
    xm, ym, rate, res = fastsim_wear_rate_map(params, float(force[0, kmax]),
                                              creepage_long=params.contact.creepage_long,
                                              creepage_lat=0.0, spin=0.0)
    rough = np.zeros(N)
    xi = [params.contact.creepage_long]
    w2d = passage_wear(params, force, rough, xi, [0.0], [0.0], model="transient2d")
    wfs = passage_wear(params, force, rough, xi, [0.0], [0.0], model="fastsim")
    return {"x": x, "force": force[0], "kmax": kmax, "map": (xm, ym, rate, res.stick[0]),
            "wear_2d": w2d, "wear_fastsim": wfs}


def make(out_dir: Path, params, data=None) -> list[Path]:
    plt = pyplot()

    params = params.replace(**{"operation.speed_m_s": 40.0, "operation.wheel_offsets_m": [0.0],
                               "contact.creepage_lat": 0.0, "contact.spin_1_m": 0.0})
    d = compute(params) if data is None else data
    out_dir = Path(out_dir)
    xm, ym, rate, stick = d["map"]
    pa = out_dir / "fig4a.csv"
    with pa.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["x_mm", "y_mm", "wear_rate_m_s"])
        for xv, yv, rv in zip(xm.ravel(), ym.ravel(), rate.ravel()):
            w.writerow([f"{xv * 1e3:.6g}", f"{yv * 1e3:.6g}", f"{rv:.6g}"])
    pb = out_dir / "fig4b.csv"
    with pb.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["x_m", "wear_2d_m", "wear_fastsim_m"])
        for xv, a, b in zip(d["x"], d["wear_2d"], d["wear_fastsim"]):
            w.writerow([f"{xv:.6g}", f"{a:.6g}", f"{b:.6g}"])

    fig, ax = plt.subplots(figsize=SINGLE)
    X, Y, Rt = xm * 1e3, ym * 1e3, rate * 1e9
    cf = ax.contourf(X, Y, Rt, levels=20, cmap="viridis")
    cb = fig.colorbar(cf, ax=ax)
    cb.set_label("local wear rate (nm/s)")
    # stick/slip boundary: the first sliding element of each strip from the leading edge
    slide = ~stick
    first = np.where(slide.any(axis=1), slide.argmax(axis=1), slide.shape[1] - 1)
    rows = np.arange(X.shape[0])
    ax.plot(X[rows, first], Y[rows, 0], "w--", label="stick/slip boundary")
    a_ell = np.abs(X).max(axis=1).max()
    b_ell = np.abs(Y).max()
    th = np.linspace(0, 2 * np.pi, 200)
    ax.plot(a_ell * np.cos(th), b_ell * np.sin(th), "k-", label="contact ellipse")
    ax.text(0.55 * a_ell, 0.0, "adhesion\n(no wear)", ha="center", va="center", fontsize="small", color="w")
    ax.set_xlabel("x, rolling direction (leading edge at +a) (mm)")
    ax.set_ylabel("y, across the rail (mm)")
    ax.set_title(f"(a) FASTSIM local wear rate at x = {d['x'][d['kmax']]:.3f} m "
                 f"(F = {d['force'][d['kmax']] / 1e3:.1f} kN)")
    ax.set_aspect("equal")
    ax.legend(loc="upper right", facecolor="0.85")
    ax.set_xlim(-1.3 * a_ell, 1.3 * a_ell)
    pa_png = save_png(fig, out_dir / "fig4a.png")

    fig, ax = plt.subplots(figsize=SINGLE)
    ax.plot(d["x"], d["wear_2d"] * 1e9, "k-", label="two-dimensional model (transient)")
    ax.plot(d["x"], d["wear_fastsim"] * 1e9, "k--", label="FASTSIM model (centre line)")
    ax.set_xlabel("position along the rail x (m); 0 and 0.6 m: sleepers")
    ax.set_ylabel("wear depth after one passage (nm)")
    ax.set_title("(b) rail wear for one wheel passage on the smooth rail (40 m/s)")
    ax.legend()
    pb_png = save_png(fig, out_dir / "fig4b.png")
    return [pa, pa_png, pb, pb_png]
