"""Benchmark of the contact and wear models (a script, not a test).

    /tmp/venv/bin/python benchmarks/contact.py

Prints
1. FASTSIM contacts per second at 50 x 50 elements: the batched, vectorised
   ``railrough.components.contact.fastsim.fastsim`` against the plain per-element
   Python loop ``fastsim_loop``, both measured in this run, and their ratio;
2. the time of one passage's wear (600 positions, one wheel, 100 kN with a
   +-10 % sleeper-bay variation, smooth rail, creepage 0.001) for each model,
   as ratios against a baseline measured in this run: the quasi-steady
   Carter wear evaluated position by position in plain Python (one
   ``carter()`` and one quadrature per wheel position).
"""

from __future__ import annotations

import time

import numpy as np

from railrough.components.config.scenario import load_parameters
from railrough.components.contact.carter import carter
from railrough.components.contact.elastic import elastic_from_params
from railrough.components.contact.fastsim import fastsim, fastsim_loop
from railrough.components.contact.hertz import hertz_line
from railrough.components.contact.wear import MODELS, passage_wear


def best_of(fn, repeat=3):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench_fastsim():
    G, nu, mu = 8.1e10, 0.296, 0.3
    a, b, F = 0.006, 0.0117, 1.0e5
    B = 400
    rng = np.random.default_rng(0)
    fn = F * rng.uniform(0.8, 1.2, B)
    xi = 1e-3 * rng.uniform(0.5, 1.5, B)
    t_vec = best_of(lambda: fastsim(a, b, fn, xi, 2e-4, 0.05, mu=mu, G=G, nu=nu, nx=50, ny=50,
                                    fields=False))
    n_loop = 5
    t_loop = best_of(lambda: [fastsim_loop(a, b, F, 1e-3, 2e-4, 0.05, mu=mu, G=G, nu=nu, nx=50, ny=50)
                              for _ in range(n_loop)], repeat=2)
    rate_vec = B / t_vec
    rate_loop = n_loop / t_loop
    print("FASTSIM, 50 x 50 elements")
    print(f"  vectorised (batch of {B}): {rate_vec:10.0f} contacts/s")
    print(f"  per-element Python loop : {rate_loop:10.1f} contacts/s")
    print(f"  speed-up                : {rate_vec / rate_loop:10.1f} x")


def baseline_carter_loop(params, force, xi):
    """Plain per-position Carter wear (the same physics as the 'carter' model)."""
    el = elastic_from_params(params)
    N = force.size
    h = params.sleeper.spacing_m / N
    kr = params.contact.wear_constant_kg_N_m / params.rail.density_kg_m3
    wear = np.zeros(N)
    for k in range(N):
        a, p0 = (float(v) for v in hertz_line(force[k] / params.contact.width_m,
                                              1 / params.wheel.radius_m, el.e_star))
        sol = carter(a, p0, params.contact.friction_coefficient, xi, el.e_star)
        xs = np.linspace(-a, a, 201)
        dens = np.abs(sol.traction(xs) * sol.slip_velocity(xs, 1.0))
        j = np.round(xs / h).astype(int)
        np.add.at(wear, (k + j) % N, kr * dens * (xs[1] - xs[0]))
    return wear


def bench_wear():
    params = load_parameters()
    N = params.numerics.grid_points
    x = np.arange(N) * params.sleeper.spacing_m / N
    force = 1e5 * (1 + 0.1 * np.cos(2 * np.pi * (x - 0.55) / params.sleeper.spacing_m))
    rough = np.zeros(N)
    t_base = best_of(lambda: baseline_carter_loop(params, force, 1e-3))
    print(f"one-passage wear, {N} positions, one wheel")
    print(f"  baseline (per-position Python Carter loop): {t_base * 1e3:9.1f} ms = 1")
    for model in MODELS:
        rep = 1 if model == "transient2d" else 5
        t = best_of(lambda: passage_wear(params, force[None, :], rough, [1e-3], [0.0], [0.0],
                                         model=model), repeat=rep)
        print(f"  {model:12s}: {t * 1e3:9.1f} ms = {t / t_base:8.3f} x baseline")


if __name__ == "__main__":
    bench_fastsim()
    print()
    bench_wear()
