"""The wheelset's rotational dynamics (components/vehicle/wheelset.py) against closed forms of torsional
oscillators, and its loop of creepage and tangential force against a time-stepping of the same wheelset."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from railrough.components.vehicle.wheelset import (Wheelset, WheelsetError, closed_loop, creepage_fluctuation,
                                                   creepage_gain)

WS = Wheelset(radius_m=0.46, wheel_inertia_kg_m2=57.0, axle_stiffness_N_m_rad=5.3e6, axle_damping_ratio=0.03)


def _twist_receptance(ws, omega):
    """Closed form: (theta_1 - theta_2) per torque pair (T, -T): 1 / (k - omega^2 J / 2 + i omega c)."""
    return 1.0 / (ws.axle_stiffness_N_m_rad - omega**2 * ws.wheel_inertia_kg_m2 / 2
                  + 1j * omega * ws.axle_damping_N_m_s_rad)


def test_the_two_wheels_twist_the_axle_as_a_two_inertia_oscillator():
    omega = np.array([3.0, 250.0, 431.0, 433.0, 900.0])  # away from and near the resonance (432 rad/s)
    Y = WS.mobility(omega)
    twist = (Y[:, 0, 0] - Y[:, 0, 1] - Y[:, 1, 0] + Y[:, 1, 1]) / (1j * omega)
    np.testing.assert_allclose(twist, _twist_receptance(WS, omega), rtol=1e-9)
    # a common torque turns both wheels together: the free rotation of the wheelset's inertia 2 J
    common = (Y[:, 0, 0] + Y[:, 0, 1] + Y[:, 1, 0] + Y[:, 1, 1]) / 2
    np.testing.assert_allclose(common, 2.0 / (1j * omega * 2 * WS.wheel_inertia_kg_m2), rtol=1e-10)


def test_eigenfrequency_damping_and_static_compliance():
    f0 = math.sqrt(2 * 5.3e6 / 57.0) / (2 * math.pi)
    assert WS.torsional_frequency_Hz == pytest.approx(f0, rel=1e-12)
    assert f0 == pytest.approx(68.6, abs=0.1)
    omega = 2 * math.pi * np.linspace(0.5 * f0, 1.5 * f0, 200001)
    Y = WS.mobility(omega)
    mag = np.abs((Y[:, 0, 0] - Y[:, 0, 1] - Y[:, 1, 0] + Y[:, 1, 1]) / (1j * omega))
    peak = omega[np.argmax(mag)]
    assert peak / (2 * math.pi) == pytest.approx(f0 * math.sqrt(1 - 2 * 0.03**2), rel=1e-5)
    half = omega[mag >= mag.max() / math.sqrt(2)]
    assert (half[-1] - half[0]) / peak == pytest.approx(2 * 0.03, rel=2e-3)  # half-power bandwidth 2 zeta
    low = WS.mobility(np.array([1.0]))[0]  # 1 rad/s: the inertia and damping terms are 6e-6 of k
    assert ((low[0, 0] - low[0, 1] - low[1, 0] + low[1, 1]) / 1j).real == pytest.approx(1 / 5.3e6, rel=1e-4)


def test_a_drive_on_a_stiff_axle_is_the_two_inertia_oscillator_of_wheelset_and_drive():
    """k_t -> oo: the wheels turn as one inertia 2 J against the drive's i^2 J_m over i^2 k_m."""
    ws = Wheelset(wheel_inertia_kg_m2=57.0, axle_stiffness_N_m_rad=1e13, drive_inertia_kg_m2=310.0,
                  drive_stiffness_N_m_rad=2.4e6, drive_damping_ratio=0.0, axle_damping_ratio=0.0)
    f = math.sqrt(2.4e6 * (2 * 57.0 + 310.0) / (2 * 57.0 * 310.0)) / (2 * math.pi)
    omega = 2 * math.pi * np.array([0.7 * f, 0.97 * f, 1.03 * f, 1.4 * f])
    Y = ws.mobility(omega)
    # with no damping the response to a torque on wheel 1 changes sign through the resonance, and is
    # that of the closed form: (K - w^2 J_d) / (i w (K (2J + J_d) - w^2 2J J_d)) for a torque on the 2J side
    expected = (2.4e6 - omega**2 * 310.0) / (1j * omega * (2.4e6 * (2 * 57.0 + 310.0) - omega**2 * 2 * 57.0 * 310.0))
    np.testing.assert_allclose(Y[:, 0, 0], expected, rtol=1e-4)  # the axle's own twist: 1e-6 of the wheels'


@pytest.mark.parametrize("bad, named", [
    (dict(radius_m=0.0), r"wheelset.radius_m = 0.0: must be finite and > 0"),
    (dict(wheel_inertia_kg_m2=-1.0), r"wheelset.wheel_inertia_kg_m2 = -1.0"),
    (dict(axle_damping_ratio=np.nan), r"wheelset.axle_damping_ratio = nan: must be finite and >= 0"),
    (dict(drive_inertia_kg_m2=300.0), r"wheelset.drive_stiffness_N_m_rad = 0.0: a drive")])
def test_a_wheelset_that_cannot_be_built_is_refused_by_name(bad, named):
    with pytest.raises(WheelsetError, match=named):
        Wheelset(**bad)


def test_the_gain_is_the_wheel_s_mobility_at_each_harmonic_of_the_passage():
    V, L, N = 37.0, 0.6, 96
    G = creepage_gain(WS, V, L, N, "smooth", opposite_slope=-4.1e6)
    assert G.shape == (N // 2 + 1,) and G[0] == 0
    n = 7
    omega = 2 * math.pi * n * V / L
    Y = WS.mobility(np.array([omega]), (0.0, 0.46**2 * 4.1e6 / V))[0]
    assert G[n] == pytest.approx(0.46**2 / V * Y[0, 0], rel=1e-12)
    same = creepage_gain(WS, V, L, N, "same")
    Y0 = WS.mobility(np.array([omega]))[0]
    assert same[n] == pytest.approx(0.46**2 / V * (Y0[0, 0] + Y0[0, 1]), rel=1e-12)
    with pytest.raises(WheelsetError, match="opposite = 'both'"):
        creepage_gain(WS, V, L, N, "both")


def _time_stepped(ws, speed, period, force_law, creepage0, periods=14, opposite_slope=0.0):
    """The wheelset stepped in time through ``periods`` passages of the period with the tangential force
    ``force_law(x, xi)`` on wheel 1 (x = V t along the period), wheel 2 on a smooth rail (its force a creep
    damper of slope ``opposite_slope``), the drive's torque holding the mean creepage (adjusted until the
    last passage's mean creepage fluctuation vanishes).  Returns wheel 1's creepage fluctuation at the grid
    points of the last passage."""
    M, C, K = ws.matrices()
    n = M.shape[0]
    R = ws.radius_m
    c2 = R * R * abs(opposite_slope) / speed
    Minv = np.linalg.inv(M)
    T = period / speed

    def run(drive):
        def rhs(t, y):
            th, om = y[:n], y[n:]
            xi = creepage0 - R * om[0] / speed
            torque = np.zeros(n)
            torque[0] = -R * force_law((speed * t) % period, xi) + drive
            torque[1] = -c2 * om[1]
            return np.concatenate([om, Minv @ (torque - C @ om - K @ th)])

        sol = solve_ivp(rhs, (0.0, periods * T), np.zeros(2 * n), method="LSODA", rtol=1e-10, atol=1e-14,
                        dense_output=True, max_step=T / 200)
        return sol

    drive = R * force_law(np.array([0.0]), creepage0)[0]
    points = 120
    x = np.arange(points) * period / points
    for _ in range(6):
        sol = run(drive)
        om = sol.sol((periods - 1) * T + x / speed)[n]
        dxi = -R * om / speed
        mean = dxi.mean()
        if abs(mean) < 1e-10:
            break
        # the mean creepage moves by the mean torque over the wheels' creep damping
        slope = (force_law(x, creepage0 + 1e-7) - force_law(x, creepage0)).mean() / 1e-7
        drive -= mean * (slope * R - c2 * speed / R)  # the mean torques balance at the mean creepage
    return x, dxi


def _carter_law(mu=0.3, radius=0.46, e_star=1.15e11, width=0.01):
    """Carter's line contact: F = -sgn(xi) mu N (1 - (1 - |xi| / xi_s)^2), xi_s = mu a / R (closed form)."""
    def law(N):
        def force(x, xi):
            Nx = N(x)
            a = np.sqrt(4 * (Nx / width) * radius / (math.pi * e_star))
            xs = mu * a / radius
            u = np.clip(np.abs(xi) / xs, 0.0, 1.0)
            return -np.sign(xi) * mu * Nx * (1 - (1 - u) ** 2)
        return force
    return law


@pytest.mark.slow
def test_the_closed_loop_is_the_time_stepped_wheelset_s_steady_passage():
    """A normal force varying along the passage (two harmonics, 60 kN +- 25 %), a mean traction creepage of
    0.2 % (Carter's force law, saturation 0.44 %): the loop's creepage fluctuation is the one an ODE solver
    finds after the transient (measured: 1.4e-8 of its peak; asserted 1e-5), and not the open loop's (61 %
    off: the creep force damps the wheelset)."""
    V, L, xi0 = 30.0, 0.6, -0.002
    N0 = 6.0e4

    def normal(x):
        return N0 * (1 + 0.2 * np.sin(2 * np.pi * 3 * x / L + 0.4) + 0.05 * np.cos(2 * np.pi * 11 * x / L))

    law = _carter_law()(normal)
    points = 120
    x = np.arange(points) * L / points
    static = _carter_law()(lambda x: np.full_like(x, N0))  # wheel 2 on its smooth rail at the mean load
    slope2 = (static(np.zeros(1), xi0 + 1e-7)[0] - static(np.zeros(1), xi0)[0]) / 1e-7
    G = creepage_gain(WS, V, L, points, "smooth", opposite_slope=slope2)
    loop = closed_loop(lambda xi: law(x, xi), G, xi0, points, tol=1e-13)
    assert 2 <= loop.iterations <= 30
    xs, stepped = _time_stepped(WS, V, L, law, xi0, opposite_slope=slope2)
    dxi = loop.creepage - xi0
    assert np.max(np.abs(dxi)) > 1e-5  # a real fluctuation: 0.5 % of the creepage or more
    assert np.max(np.abs(dxi - stepped)) <= 1e-5 * np.max(np.abs(stepped))
    open_loop = creepage_fluctuation(G, law(x, np.full(points, xi0)))
    assert np.max(np.abs(open_loop - stepped)) > 0.3 * np.max(np.abs(stepped))


def test_an_infinitely_heavy_wheelset_keeps_the_creepage_constant():
    heavy = Wheelset(wheel_inertia_kg_m2=1e30, axle_stiffness_N_m_rad=1e30)
    G = creepage_gain(heavy, 40.0, 0.6, 64, "smooth")
    x = np.arange(64) * 0.6 / 64
    law = _carter_law()(lambda x: 5e4 * (1 + 0.3 * np.sin(2 * np.pi * 5 * x / 0.6)))
    loop = closed_loop(lambda xi: law(x, xi), G, 0.003, 64)
    assert np.max(np.abs(loop.creepage - 0.003)) < 1e-20
    np.testing.assert_array_equal(loop.force, law(x, np.full(64, 0.003)))


def test_a_prescribed_force_harmonic_gives_the_creepage_of_its_gain():
    V, L, N = 40.0, 0.6, 80
    G = creepage_gain(WS, V, L, N, "same")
    x = np.arange(N) * L / N
    force = 1200.0 * np.cos(2 * np.pi * 9 * x / L - 0.3) + 7.0e3  # the mean carries no fluctuation
    dxi = creepage_fluctuation(G, force)
    expected = (1200.0 * np.abs(G[9]) * np.cos(2 * np.pi * 9 * x / L - 0.3 + np.angle(G[9])))
    np.testing.assert_allclose(dxi, expected, atol=1e-12 * np.abs(G[9]) * 1200)


@pytest.mark.parametrize("model", ["steady2d", "carter"])
def test_on_an_infinitely_heavy_wheelset_the_passage_wears_as_with_constant_creepage(model):
    """A rough rail (a random profile 10 dB under the ISO 3095 limit) under the track's forces for it, two
    wheels of unequal loads: the loop keeps each wheel's creepage, and the wear is today's to round-off."""
    from railrough.components.config.scenario import load_parameters
    from railrough.components.contact.wear import passage_wear
    from railrough.components.roughness import band_of_harmonics, iso3095_limit_for_bands, random_profile
    from railrough.components.vehicle.wheelset import wheelset_passage

    params = load_parameters(None, {"numerics.grid_points": 300})
    N, L = params.period_points, params.period_m
    held = sorted(set(band_of_harmonics(np.arange(1, N // 2), L).tolist()) & set(range(5, 22)))
    r = random_profile(N, L, dict(zip(held, (iso3095_limit_for_bands(np.array(held)) - 10).tolist())), seed=4)
    x = np.arange(N) * L / N
    force = np.array([[9.1e4], [1.13e5]]) * (1 + 0.1 * np.sin(2 * np.pi * 4 * x / L + np.array([[0.2], [1.9]])))
    heavy = Wheelset(wheel_inertia_kg_m2=1e30, axle_stiffness_N_m_rad=1e30)
    res = wheelset_passage(params, force, r, [0.0017, -0.0023], [0.0, 0.0], [0.0, 0.0], heavy, model=model,
                           static_load=[9.1e4, 1.13e5])
    np.testing.assert_allclose(res.creepage, np.array([[0.0017], [-0.0023]]) * np.ones(N), rtol=0, atol=1e-20)
    const = passage_wear(params, force, r, [0.0017, -0.0023], [0.0, 0.0], [0.0, 0.0], model=model,
                         static_load=[9.1e4, 1.13e5])
    np.testing.assert_allclose(res.wear, const, rtol=1e-13, atol=1e-13 * const.max())


def test_a_real_wheelset_moves_the_creepage_along_the_passage():
    """Table 1's track and a wheelset of the module's defaults at 40 m/s, 0.3 % of creepage, the opposite rail
    the same: the creepage fluctuates by per cents along the passage, the loop closes in a few contact
    evaluations, and its creepage is the wheelset's response to its own force (the loop's equation)."""
    from railrough.components.config.scenario import load_parameters
    from railrough.components.vehicle.wheelset import wheelset_passage

    params = load_parameters(None, {"numerics.grid_points": 300})
    N, L = params.period_points, params.period_m
    x = np.arange(N) * L / N
    r = 2e-6 * np.sin(2 * np.pi * 15 * x / L) + 1e-6 * np.cos(2 * np.pi * 7 * x / L + 0.3)
    force = 1e5 * (1 + 0.2 * np.sin(2 * np.pi * 15 * x / L + 1.0))
    res = wheelset_passage(params, force, r, [0.003], [0.0], [0.0], Wheelset(), opposite="same")
    assert 2 <= res.iterations[0] <= 20
    assert 0.005 < np.max(np.abs(res.creepage[0] / 0.003 - 1)) < 0.5
    assert res.traction.shape == (1, N) and np.all(res.traction < 0)
    gain = creepage_gain(Wheelset(), params.operation.speed_m_s, L, N, "same")
    np.testing.assert_allclose(res.creepage[0] - 0.003, creepage_fluctuation(gain, res.traction[0]), rtol=0,
                               atol=1e-8 * 0.003)


def test_the_loop_converges_where_the_patch_saturates_at_some_positions():
    """0.4 % of creepage on a normal force swinging from 12 to 108 kN once along the passage, a driven wheelset
    at 30 m/s: where the patch slides (Carter's saturation creepage below the creepage) the force stops
    answering the creepage and its slope jumps to 0.  With the slopes of the operating point alone the loop
    does not close in 40 steps; taken again where a step stalls, it closes, and its creepage satisfies the
    loop's equation."""
    V, L, N, xi0 = 30.0, 0.6, 96, 0.004
    x = np.arange(N) * L / N
    normal = 6e4 * (1 + 0.8 * np.sin(2 * np.pi * x / L))
    law = _carter_law()(lambda x: 6e4 * (1 + 0.8 * np.sin(2 * np.pi * x / L)))
    xs = 0.3 * np.sqrt(4 * (normal / 0.01) * 0.46 / (np.pi * 1.15e11)) / 0.46  # Carter: mu a / R
    assert 0.1 < (xi0 >= xs).mean() < 0.6  # some positions slide, others do not
    driven = Wheelset(radius_m=0.46, wheel_inertia_kg_m2=110.0, axle_stiffness_N_m_rad=5.5e6,
                      axle_damping_ratio=0.02, drive_inertia_kg_m2=338.0, drive_stiffness_N_m_rad=2e6,
                      drive_damping_ratio=0.05)
    G = creepage_gain(driven, V, L, N, "smooth", opposite_slope=-2e6)
    loop = closed_loop(lambda xi: law(x, xi), G, xi0, N)
    np.testing.assert_allclose(loop.creepage - xi0, creepage_fluctuation(G, loop.force), rtol=0, atol=1e-8)
    assert loop.iterations <= 30


def test_the_loop_s_linear_step_is_the_dense_solution_where_the_slope_varies_far_more_than_its_mean():
    """s - G (k s) = r with k 0 at nine positions in ten (sliding) and -3e8 N at the others: the step equals the
    dense matrix solution (numpy), where a fixed-point iteration on the mean slope diverges."""
    from railrough.components.vehicle.wheelset import _chord_step

    N = 64
    G = creepage_gain(WS, 40.0, 0.6, N, "same")
    k = np.where(np.arange(N) % 10 == 0, -3e8, 0.0)
    r = np.random.default_rng(5).normal(size=N) * 1e-4
    conv = np.array([np.fft.irfft(G * np.fft.rfft(np.eye(N)[j]), n=N) for j in range(N)]).T  # the matrix of G*
    dense = np.linalg.solve(np.eye(N) - conv * k[None, :], r)
    s = _chord_step(G, k, r)
    np.testing.assert_allclose(s, dense, rtol=1e-8, atol=1e-12 * np.abs(dense).max())
    # the fixed point s <- P^-1 (r + G ((k - mean) s)) grows without bound here
    P = 1.0 - G * k.mean()
    f = np.fft.irfft(np.fft.rfft(r) / P, n=N)
    for _ in range(50):
        f = np.fft.irfft((np.fft.rfft(r) + G * np.fft.rfft((k - k.mean()) * f)) / P, n=N)
    assert np.max(np.abs(f)) > 1e3 * np.max(np.abs(dense))


def test_a_force_that_is_not_smooth_in_the_creepage_stops_the_loop_at_its_noise():
    """A force with steps of 0.5 N in the creepage (as the panels' counts of stick and slip): the Newton steps
    stall at its noise, and the loop is taken as closed there, with the change it reached."""
    from railrough.components.vehicle import wheelset as W

    V, L, N, xi0 = 40.0, 0.6, 64, 0.003
    x = np.arange(N) * L / N
    law = _carter_law()(lambda x: 8e4 * (1 + 0.3 * np.sin(2 * np.pi * 3 * x / L)))
    G = creepage_gain(WS, V, L, N, "same")
    loop = closed_loop(lambda xi: law(x, xi) + 0.5 * (np.floor(xi * 1e7) % 2), G, xi0, N, max_iterations=15)
    assert 1e-9 < loop.change <= W.STALL * xi0
    smooth = closed_loop(lambda xi: law(x, xi), G, xi0, N)
    assert np.max(np.abs(loop.creepage - smooth.creepage)) < 10 * W.STALL * xi0


def test_each_wheel_s_gains_are_those_of_its_own_load_and_creepage():
    """Two wheels of unequal loads and creepages, the opposite rail smooth: each row of wheel_gains is the
    mobility with the other wheel damped by Carter's creep slope at that wheel's own load and creepage."""
    from railrough.components.config.scenario import load_parameters
    from railrough.components.contact.wear import creep_slope
    from railrough.components.vehicle.wheelset import wheel_gains

    params = load_parameters()
    V, N, loads, xi = 37.0, 96, np.array([7.1e4, 1.24e5]), np.array([0.0017, -0.0026])
    G = wheel_gains(params, WS, "smooth", V, loads, xi, N)
    assert G.shape == (2, N // 2 + 1) and np.all(G[:, 0] == 0)
    n = 5
    omega = 2 * math.pi * n * V / params.period_m
    for w in range(2):
        damper = WS.radius_m**2 * abs(float(creep_slope(params, loads[w], xi[w]))) / V
        Y = WS.mobility(np.array([omega]), (0.0, damper))[0]
        assert G[w, n] == pytest.approx(WS.radius_m**2 / V * Y[0, 0], rel=1e-12)
    assert abs(G[0, n] - G[1, n]) > 1e-9 * abs(G[0, n])  # the wheels' own (beyond round-off), not one for both
    same = wheel_gains(params, WS, "same", V, loads, xi, N)
    np.testing.assert_array_equal(same[0], same[1])  # no damper: the same wheelset's gains for both


def test_a_loop_whose_steps_overshoot_the_contacts_creepages_never_hands_them_to_the_contact():
    """Gains ten thousand times a wheelset's on a sliding patch (no damping): the loop's steps leave the
    creepages a contact takes (|xi| <= 1: one of -4.3 in the first step); the contact gets the force at the
    range's end there, and the loop says in one line that it did not converge, not a contact refusing an
    input (that was the torsion study's failure on a very rough rail, a creepage of -1.13)."""
    from railrough.components.config.scenario import load_parameters
    from railrough.components.vehicle.wheelset import WheelsetError, loop_passage

    params = load_parameters(None, {"numerics.grid_points": 300})
    N, L = params.period_points, params.period_m
    x = np.arange(N) * L / N
    r = 3e-6 * np.sin(2 * np.pi * 9 * x / L)
    force = 1e5 * (1 + 0.5 * np.sin(2 * np.pi * 3 * x / L + 0.4))
    gains = np.zeros((1, N // 2 + 1), dtype=complex)
    gains[0, 1:6] = 3e-4 * np.exp(1j * np.linspace(0.3, 1.5, 5))
    with pytest.raises(WheelsetError, match="did not converge"):
        loop_passage(params, force[None, :], r, [0.01], [0.0], [0.0], gains)  # 1 %: the patch slides
    # the same loop on a wheelset a hundred times stiffer converges, inside the range
    res = loop_passage(params, force[None, :], r, [0.01], [0.0], [0.0], gains / 100)
    assert np.all(np.abs(res.creepage) <= 1.0) and np.abs(res.creepage - 0.01).max() > 1e-3
    assert np.all(np.isfinite(res.wear)) and res.wear.max() > 0
