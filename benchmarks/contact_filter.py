"""Benchmark of the contact filter methods (a script, not a test).

    python benchmarks/contact_filter.py

Prints, for Table 1's contact (100 kN, wheel radius 0.575 m) on the 35 bands
of ``railrough contact-filter`` (200 cm to 0.08 cm), the time of each method
as a ratio against the baseline measured in the same run, the closed-form
DPRS (``dprs``, 64 wavenumbers per band), and the solved nonlinear DPRS bed
(``dprs_sinusoid_response``, 8 phases per wavenumber, 4 wavenumbers per
band) for comparison, and the largest difference between the two.
"""

from __future__ import annotations

import numpy as np
from contact import best_of  # benchmarks/contact.py, beside this script

from railrough.components.config.scenario import load_parameters
from railrough.components.contact import filter as cf
from railrough.components.contact.elastic import elastic_from_params
from railrough.components.contact.hertz import hertz_ellipse


def main() -> None:
    p = load_parameters()
    es = elastic_from_params(p).e_star
    j = list(range(-3, 32))
    args = (j, 1e5, 0.575, p.contact.transverse_radius_m, es, p.contact.width_m)
    base = best_of(lambda: cf.contact_filter("dprs", *args))
    print(f"{'method':<24} {'time':>10} {'ratio to dprs':>14}")
    print(f"{'dprs (baseline)':<24} {base * 1e3:8.2f} ms {1.0:14.1f}")
    for method in ("dprs_uncorrelated", "elastic_ellipse", "elastic_strip", "nonhertz"):
        t = best_of(lambda: cf.contact_filter(method, *args), repeat=1 if method == "nonhertz" else 3)
        print(f"{method:<24} {t * 1e3:8.2f} ms {t / base:14.1f}")
    a = float(hertz_ellipse(1e5, 1 / 0.575, 1 / p.contact.transverse_radius_m, es).a)
    k = cf.band_wavenumbers(j, 4).ravel()
    t = best_of(lambda: cf.dprs_sinusoid_response(k, a, 0.575), repeat=1)
    print(f"{'solved DPRS bed':<24} {t * 1e3:8.2f} ms {t / base:14.1f}  (4 wavenumbers per band)")
    print(f"{'':<24} max |solved - closed form| = "
          f"{np.max(np.abs(10 * np.log10(cf.dprs_sinusoid_response(k, a, 0.575) / cf.dprs_response(k, a)))):.3f} dB"
          " (at the wavenumbers, not band means)")


if __name__ == "__main__":
    main()
