"""Moving loads on a track whose period is a cell of several bays (components/track/cell_moving_load.py).

Each check is against something computed another way: the lattice sums of one support
(TrackModel.lattice_sum, lattice_remainder), the free rail's Green's function summed along the lattice,
the single-bay moving-load matrices (moving_load_reference) for a cell of equal bays, and the support
reactions of a truncated lattice solved directly (components/track/lattice.py) for the c -> 0 limit and the
receptances of a cell with unequal bays and pads.
"""

import numpy as np
import pytest

from railrough.components.config.cell import Cell
from railrough.components.config.scenario import load_parameters
from railrough.components.track import cell_moving_load as cm
from railrough.components.track.lattice import free_rail_receptance, lattice_receptances
from railrough.components.track.model import TrackModel
from railrough.components.track.quadrature import initial_panels

import moving_load_reference as ref

#: A cell that is nothing special: unequal bays, unequal pads.
UNEQUAL = Cell((0.55, 0.62, 0.58), pad_factors=(1.0, 1.6, 0.7))


@pytest.fixture(scope="module")
def model():
    return TrackModel.from_parameters(load_parameters())


def test_one_support_reduces_to_the_lattice_sum_and_its_remainder(model):
    one = Cell((model.spacing,))
    gp = np.array([1e-6, 1e-4, 1e-2, 0.3, 2.0, -5.0])
    omega = np.array([-4e-5, 3.0, -0.4, 2 * np.pi * 300, 2 * np.pi * 1100, -2 * np.pi * 50])
    moving = np.abs(omega) >= 1.0  # where the closed form of lattice_sum keeps its digits
    np.testing.assert_allclose(cm.bloch_support_matrix(model, one, gp[moving], omega[moving])[:, 0, 0],
                               model.lattice_sum(gp[moving], omega[moving]), rtol=1e-12)
    near = np.abs(gp) <= np.pi / model.spacing
    np.testing.assert_allclose(cm.bloch_support_remainder(model, one, gp[near], omega[near])[:, 0, 0],
                               model.lattice_remainder(gp[near], omega[near]), rtol=1e-9)


@pytest.mark.parametrize("gp, f_hz", [(0.3, 300.0), (17.0, -2000.0), (-5.0, 1100.0)])
def test_the_bloch_matrix_is_the_free_rails_response_summed_along_the_lattice(model, gp, f_hz):
    """Gamma_jj' = sum_p G(Delta - p Lc) exp(-i g' (Delta - p Lc)), summed over 4,000 cells (the waves decay)."""
    omega = 2 * np.pi * f_hz
    x, Lc = UNEQUAL.supports, UNEQUAL.length
    p = np.arange(-4000, 4001)
    want = np.empty((3, 3), dtype=complex)
    for j in range(3):
        for k in range(3):
            r = x[j] - x[k] - p * Lc
            want[j, k] = (free_rail_receptance(model, omega, r)[0] * np.exp(-1j * gp * r)).sum()
    got = cm.bloch_support_matrix(model, UNEQUAL, np.array([gp]), np.array([omega]))[0]
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())


@pytest.mark.parametrize("bays", [2, 3])
def test_a_cell_of_equal_bays_is_the_single_bay_track(model, bays):
    """Harmonic r + n m' of the cell at Omega0 is harmonic m' of one bay at Omega0 + r omega_c; harmonics of
    different residues do not couple.  Two wheels 1.37 m apart (not a multiple of half a bay), 40 m/s."""
    L, c, per_bay = model.spacing, 40.0, 6
    M = bays * per_bay
    offsets = (0.0, -1.37)
    A = cm.moving_receptance_matrices(model, Cell.uniform(bays, L), c, M, offsets, tol=1e-9)
    scale = np.abs(A).max()
    h = np.arange(-M, M + 1)
    for r in range(bays):
        single = ref.moving_receptance_matrices(model, c, per_bay, offsets, omega0=r * 2 * np.pi * c / (bays * L),
                                                tol=1e-10)
        rows = [(r + bays * q + M, q + per_bay) for q in range(-per_bay, per_bay + 1) if 0 <= r + bays * q + M <= 2 * M]
        cell_rows, bay_rows = (np.array(v) for v in zip(*rows))
        np.testing.assert_allclose(A[:, :, cell_rows[:, None], cell_rows[None, :]],
                                   single[:, :, bay_rows[:, None], bay_rows[None, :]], rtol=0, atol=1e-9 * scale)
    other = (h[:, None] - h[None, :]) % bays != 0
    assert np.abs(A[:, :, other]).max() < 1e-12 * scale


def _lattice(model, cell, omega, cells=30):
    xs = (cell.supports[None, :] + cell.length * np.arange(-cells, cells + 1)[:, None]).ravel()
    k = np.tile(model.cell_support_stiffness(cell, np.array([omega]))[:, 0], 2 * cells + 1)[:, None]
    return lambda x_load, x_resp: lattice_receptances(model, np.array([omega]), xs, k, x_load, [x_resp])[0, 0]


@pytest.mark.slow
def test_a_slow_load_tends_to_the_stationary_receptance_over_the_cell(model):
    """c -> 0: alpha_n -> the Fourier coefficients over the cell of the stationary transfer receptance
    R(X + a, X + b), from the lattice; first order in c."""
    omega, a, b, M = 2 * np.pi * 300.0, 0.13, 0.50, 12
    R = _lattice(model, UNEQUAL, omega)
    X = np.arange(256) * UNEQUAL.length / 256
    coeff = np.fft.fft([R(x + a, x + b) for x in X]) / 256
    want = coeff[np.arange(-M, M + 1) % 256]
    errors = [np.abs(cm.alpha(model, UNEQUAL, c, omega, a, b, M, tol=1e-10) - want).max() / np.abs(want).max()
              for c in (0.2, 0.05)]
    assert errors[1] < 5e-4 and errors[0] / errors[1] == pytest.approx(4.0, rel=0.2)


@pytest.mark.slow
@pytest.mark.parametrize("f_hz", [50.0, 300.0, 1069.0, 3000.0])
def test_point_and_transfer_receptances_of_an_unequal_cell_agree_with_the_lattice(model, f_hz):
    """Within 0.5 % from 50 Hz to 3 kHz (pinned-pinned included): sum_n alpha_n at 0.05 m/s against the support
    reactions of 81 cells solved directly."""
    omega = 2 * np.pi * f_hz
    R = _lattice(model, UNEQUAL, omega, cells=40)
    for a, b in ((0.21, 0.21), (0.21, 1.04)):
        got = cm.alpha(model, UNEQUAL, 0.05, omega, a, b, 12, tol=1e-9).sum()
        assert abs(got - R(a, b)) < 5e-3 * abs(R(a, b)), (a, b)


#: The second sleeper hangs (ballast factor 0): a support whose stiffness vanishes as the frequency does.
HANGING = Cell((0.55, 0.62, 0.58), (), (1.0, 0.0, 1.0))


@pytest.mark.slow
@pytest.mark.parametrize("f_hz", [50.0, 1069.0])
def test_receptances_over_a_hanging_sleeper_agree_with_the_lattice(model, f_hz):
    """Beside the hanging sleeper (at 0.55 m; 2 cm on, off the support's kink that 12 harmonics resolve slowly)
    and from there to mid-bay: sum_n alpha_n at 0.05 m/s against the support reactions solved directly, within
    0.5 %; there the rail is more compliant than beside the others at 50 Hz."""
    omega = 2 * np.pi * f_hz
    R = _lattice(model, HANGING, omega, cells=40)
    for a, b in ((0.57, 0.57), (0.57, 0.86)):
        got = cm.alpha(model, HANGING, 0.05, omega, a, b, 12, tol=1e-9).sum()
        assert abs(got - R(a, b)) < 5e-3 * abs(R(a, b)), (a, b)
    if f_hz == 50.0:
        assert abs(R(0.57, 0.57)) > 1.3 * abs(R(0.02, 0.02))


SMALL = {"numerics.grid_points": 64, "numerics.min_wavelength_m": 0.06,  # 10 harmonics per bay
         "numerics.quadrature_tol": 1e-10}  # both quadratures well within the 1e-8 compared


@pytest.mark.parametrize("bays", [1, 2, pytest.param(5, marks=pytest.mark.slow)])
def test_equal_bays_give_the_single_bay_forces_and_growth(bays):
    """Forces on a rough rail and 3 blocks of growth: the cell's, over its n bays, are the single bay's
    repeated (two wheels 1.37 m apart, a random profile: nothing special)."""
    from railrough.components.track.interaction import WheelTrackInteraction
    from railrough.orchestrator.app.studies import _loop as loop

    params = load_parameters().replace(**SMALL, **{"operation.wheel_offsets_m": [0.0, 1.37]})
    bay = WheelTrackInteraction(params)
    cell = WheelTrackInteraction(params, cell=Cell.uniform(bays, params.sleeper.spacing_m))
    assert (cell.N, cell.M) == (bays * bay.N, bays * bay.M)
    r = 1e-6 * np.random.default_rng(5).normal(size=bay.N)
    f_bay, f_cell = bay.solve(r).force, cell.solve(np.tile(r, bays)).force
    fluctuation = np.ptp(f_bay)
    np.testing.assert_allclose(f_cell, np.tile(f_bay, bays), rtol=0, atol=1e-8 * fluctuation)
    grown_bay = loop.grow(params, bay, 30_000, 3, initial=r)
    grown_cell = loop.grow(params, cell, 30_000, 3, initial=np.tile(r, bays))
    np.testing.assert_allclose(grown_cell, np.tile(grown_bay, bays), rtol=0, atol=1e-8 * np.ptp(grown_bay))


def test_the_half_line_rule_of_the_periodic_interaction_equals_the_whole_line(model):
    """Omega0 = 0 integrates g' >= 0 and adds the conjugates of the mirrored entries; Omega0 = 1e-6 rad/s, a
    whole-line rule, gives the same matrices (unequal cell, two separations, 40 m/s)."""
    half, rule = cm.separation_blocks(model, UNEQUAL, 40.0, 15, (0.0, -1.37), 0.0, tol=1e-9)
    whole, rule_whole = cm.separation_blocks(model, UNEQUAL, 40.0, 15, (0.0, -1.37), 1e-6, tol=1e-9)
    assert rule.mirrored and not rule_whole.mirrored and rule.nodes.min() >= 0.0
    scale = np.abs(whole[0.0]).max()
    for d in (0.0, -1.37):
        np.testing.assert_allclose(half[d], whole[d], rtol=0, atol=1e-8 * scale)


def test_the_far_harmonics_interpolated_give_the_node_by_node_matrices(model, monkeypatch):
    """The assembly interpolates the far harmonics of each interval of nodes (components/track/far_harmonics.py);
    with every node summed one by one the matrices agree to 1e-9 of the largest entry and each entry to
    1e-7 of its size or 1e-9 of the largest (unequal cell, 60 harmonics, two wheels 1.37 m apart, 40 m/s).
    The near harmonics of the intervals are not empty: both paths are taken."""
    rule = cm.build_rule(model, UNEQUAL, 40.0, 60, 0.0, (0.0, -1.37, 1.37), tol=1e-7)
    near = []
    split = cm.far_harmonics.split
    monkeypatch.setattr(cm.far_harmonics, "split", lambda *a: near.append(len((s := split(*a)).near)) or s)
    monkeypatch.setattr(cm, "_INTERVAL_HARMONICS", 16)  # intervals narrow enough for far harmonics at M = 60
    fast, _ = cm.separation_blocks(model, UNEQUAL, 40.0, 60, (0.0, -1.37, 1.37), rule=rule, tol=1e-7)
    assert len(near) >= 3 and any(0 < k < 2 * 60 + 1 for k in near)
    monkeypatch.setattr(cm, "_POINTS", 10**9)
    slow, _ = cm.separation_blocks(model, UNEQUAL, 40.0, 60, (0.0, -1.37, 1.37), rule=rule, tol=1e-7)
    scale = np.abs(slow[0.0]).max()
    for d in slow:
        np.testing.assert_allclose(fast[d], slow[d], rtol=1e-7, atol=1e-9 * scale)


def test_each_panel_holds_exactly_the_entries_of_its_window():
    """The compact columns of the cell's bisection (_window_columns): a panel holds every proxy whose harmonic
    lies in its window, once, and none other; a slot's position among a chunk's proxies is the column of
    the same entry in the layout of _proxy (per separation the diagonals, then the off-diagonals; last the
    point diagonals)."""
    harmonics, nseps = 42, 3  # m = 42 checked: one off-diagonal fewer than diagonals
    dg, od = cm._checked(harmonics, 3)
    ncheck = (len(dg) + len(od)) * nseps
    ncols = ncheck + len(dg)
    col_m = np.concatenate([np.concatenate([dg, od]) for _ in range(nseps)] + [dg])
    rng = np.random.default_rng(5)
    a = rng.integers(0, 2 * harmonics - 25, 30)
    b = a + rng.integers(0, 25, 30)
    slots = cm._window_columns(a, b, dg, od, nseps, ncols, (9, 9))
    for i in range(len(a)):
        used = slots.cols[i][slots.cols[i] < ncols]
        np.testing.assert_array_equal(np.sort(used), np.flatnonzero((col_m >= a[i]) & (col_m <= b[i])))
    # a chunk's proxies: those of dg and od within [lo, hi]
    lo, hi = a.min(), b.max()
    sub = [(dg >= lo) & (dg <= hi), (od >= lo) & (od <= hi)]
    chunk = np.concatenate([np.concatenate([dg[sub[0]], od[sub[1]] + 10_000]) + 100_000 * s
                            for s in range(nseps)] + [dg[sub[0]] + 100_000 * nseps])
    entry = col_m + 10_000 * np.concatenate([np.r_[np.zeros(len(dg)), np.ones(len(od))]] * nseps
                                            + [np.zeros(len(dg))]).astype(int) \
        + 100_000 * np.repeat(np.arange(nseps + 1), [len(dg) + len(od)] * nseps + [len(dg)])
    pos = slots.positions(slice(None), (int(np.argmax(sub[0])), int(np.argmax(sub[1]))),
                          (int(sub[0].sum()), int(sub[1].sum())))
    used = slots.cols < ncols
    np.testing.assert_array_equal(chunk[pos[used]], entry[slots.cols[used]])
    with pytest.raises(ValueError, match="slots"):
        cm._window_columns(a, b, dg, od, nseps, ncols, (3, 9))


def test_the_cells_system_built_in_place_is_that_of_its_receptances():
    """The interaction integrates a cell's separation blocks into its system matrix (system_blocks), each
    block once, the pairs sharing a separation phased from it; the system and the static load's columns
    agree with those made from the receptance matrices (matrices_and_rule), and the in-place factors solve
    it.  Three wheels 0.83 m apart (two pairs share each of +-0.83 m), an unequal cell; a cached system is
    not factorised in the cache."""
    from railrough.components.track.interaction import WheelTrackInteraction, receptance_system
    from railrough.components.track.operator_cache import OperatorCache

    params = load_parameters().replace(**{**SMALL, "numerics.quadrature_tol": 1e-8,
                                                   "operation.wheel_offsets_m": [0.0, 0.83, 1.66]})
    cache = OperatorCache()
    built = WheelTrackInteraction(params, cell=UNEQUAL, cache=cache)
    A, _ = cm.matrices_and_rule(built.model, UNEQUAL, built.speed, built.M, tuple(built.offsets), tol=1e-8)
    keep = built._keep
    S = built.system_matrix()
    own = S - receptance_system(A, keep)
    scale = np.abs(A).max()
    np.testing.assert_allclose(own - np.diag(np.diag(own)), 0, atol=1e-12 * scale)
    nw, n = 3, int(keep.sum())
    ref_rhs = -A[:, :, keep, built.M].transpose(1, 0, 2).reshape(nw, nw * n)
    np.testing.assert_allclose(built._rhs_unit_load, ref_rhs, rtol=0, atol=1e-12 * scale)
    r = 1e-6 * np.random.default_rng(8).normal(size=built.N)
    f = built.solve(r).force
    np.testing.assert_allclose(f, built.solve_unfactorised(r).force, rtol=0, atol=1e-9 * np.ptp(f))
    again = WheelTrackInteraction(params, cell=UNEQUAL, cache=cache)
    assert cache.hits == 1
    np.testing.assert_array_equal(again.solve(r).force, f)


def test_a_panels_window_keeps_its_width_inside_the_harmonics():
    """_Roots: each initial panel's window of checked harmonics spans the harmonics within 16 bay harmonics
    of g' = 0 on it, and near the ends of the harmonics (or beyond them, on the mapped tail) it keeps that
    width inside them rather than shrinking; the mapped tail's is that of a panel one spacing wide."""
    cell = Cell.scattered(4, 0.6, 0.05, seed=2)
    harmonics = 70  # fewer than the 2 x 16 x 4 of a full window: the ends matter
    # the whole line, as for Omega0 != 0 (at Omega0 = 0 the rule keeps g' >= 0)
    lo, hi, kind, tails = initial_panels(cell.length, harmonics, 1e-3, (0.0,), cm._cross_reach(cell, harmonics), 1)
    roots = cm._Roots(lo, hi, kind, tails, 2 * np.pi / cell.length, cm._WINDOW * cell.bays, harmonics)
    a, b = roots.window(lo, hi, kind)
    assert np.all(a >= 0) and np.all(b <= 2 * harmonics)
    width = np.minimum(2 * harmonics, 2 * cm._WINDOW * cell.bays)
    assert np.all(b - a >= width)  # never narrower than a full window (or all the harmonics)
    assert np.all(b[kind != 0] - a[kind != 0] <= 2 * cm._WINDOW * cell.bays + 2)
    # the panel at g' = 3.2 spacings holds at least the harmonics m with |3.2 + m| <= 64: m from -67 to 60
    i = np.flatnonzero((kind == 0) & (lo <= 3.2 * 2 * np.pi / cell.length) & (hi > 3.2 * 2 * np.pi / cell.length))[0]
    assert a[i] <= harmonics - 67 and b[i] >= harmonics + 60
