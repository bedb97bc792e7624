"""Physics limits are reported, not hidden: each warning says what was reached and what to change."""

import json
import math

import numpy as np
import xarray as xr

from railrough.components.config.scenario import load_scenario
from railrough.orchestrator.app.runner import run

SMALL = {"numerics": {"grid_points": 64, "min_wavelength_m": 0.6 / 31}}


def _hertz_half_length(W=1e5, width=0.016, R=0.575, E=2.1e11, G=8.1e10):
    """Johnson (1985) eq. 4.45, equal bodies: a^2 = 4 P R / (pi E*), 1/E* = 2 (1 - nu^2) / E."""
    nu = E / (2 * G) - 1
    e_star = E / (2 * (1 - nu**2))
    return math.sqrt(4 * (W / width) * R / (math.pi * e_star))


def test_a_grid_too_coarse_for_the_patch_is_named_with_the_points_it_needs():
    a = _hertz_half_length()
    assert 6.0e-3 < a < 6.6e-3  # the Table 1 line contact: 6.3 mm
    need = math.ceil(2 * 0.6 / a)
    (warning,) = load_scenario(SMALL).warnings
    assert warning.startswith("numerics.grid_points = 64:") and f">= {need}" in warning
    assert load_scenario({"numerics": {"grid_points": need + 1, "min_wavelength_m": 0.6 / (need // 2)}}).warnings == ()
    assert load_scenario(None).warnings == ()  # Table 1 on 600 points: a = 6.3 grid points


def test_creepage_beyond_saturation_is_named():
    xi_sat = 0.3 * _hertz_half_length() / 0.575  # Carter: full sliding at mu a / R (Johnson 1985, eq. 8.44)
    assert load_scenario({"contact": {"creepage_long": 0.98 * xi_sat}}).warnings == ()
    (warning,) = load_scenario({"contact": {"creepage_long": -1.02 * xi_sat}}).warnings
    assert "beyond saturation" in warning and f"{xi_sat:.2g}" in warning


def test_a_speed_near_the_critical_speed_of_a_soft_track_is_named():
    kp, kb, L = 1e6, 1e5, 0.6
    k = kp * kb / ((kp + kb) * L)  # supports smeared along the rail [N/m^2]
    c_cr = (4 * k * 2.1e11 * 3.055e-5 / (7850 * 7.69e-3) ** 2) ** 0.25  # Fryba: beam on a Winkler bed
    soft = {"pad": {"stiffness_N_m": kp}, "ballast": {"stiffness_N_m": kb}}
    assert load_scenario({**soft, "operation": {"speed_m_s": 0.45 * c_cr}}).warnings == ()
    (warning,) = load_scenario({**soft, "operation": {"speed_m_s": 0.6 * c_cr}}).warnings
    assert f"about {c_cr:.0f} m/s" in warning and "60%" in warning
    mix = {**soft, "run": {"traffic": {"mix": [{"share": 0.5}, {"share": 0.5, "speed_m_s": 0.7 * c_cr}]}}}
    assert "70%" in load_scenario(mix).warnings[0]
    assert load_scenario(None).warnings == () and c_cr < 200  # Table 1: about 850 m/s


def _run(tmp_path, name, extra: str, passages=20000, block=10000):
    scen = tmp_path / f"{name}.toml"
    scen.write_text(f"[numerics]\ngrid_points = 64\nmin_wavelength_m = {0.6 / 31!r}\n"
                    f"[run]\npassages = {passages}\nblock = {block}\n" + extra)
    result = run(scen, tmp_path / name, backend="local", quiet=True, plots=False)
    assert result.finished
    return result


def test_loss_of_contact_is_reported_once_and_the_run_goes_on(tmp_path):
    x = np.arange(64) * 0.6 / 64  # 50 um at 3.75 cm: about 1.07 kHz at 40 m/s, the pinned-pinned resonance
    (tmp_path / "rough.csv").write_text("\n".join(repr(float(v)) for v in 50e-6 * np.sin(2 * np.pi * x / 0.0375)))
    result = _run(tmp_path, "lift", '[run.initial]\nkind = "csv"\nfile = "rough.csv"\n')
    lost = [n for n in result.notices if n.startswith("loss of contact")]
    assert len(lost) == 1 and "in block 1" in lost[0] and "lower the speed or the roughness" in lost[0]
    with xr.open_dataset(tmp_path / "lift" / "results.nc") as ds:
        assert ds["loss_of_contact"].values.tolist() == [1, 1, 1]
        assert np.all(ds["wear"].values[1:] >= 0)  # no contact: no wear, never a negative one


def test_saturation_is_reported_from_the_contact(tmp_path):
    result = _run(tmp_path, "slide", "[contact]\ncreepage_long = 0.005\n")
    assert sum(n.startswith("creepage beyond saturation") for n in result.notices) == 1
    quiet = _run(tmp_path, "stick", "[contact]\ncreepage_long = 0.002\n")
    assert not any("saturation" in n for n in quiet.notices)


def test_a_block_too_long_for_the_growth_is_reported(tmp_path):
    rough = '[run.initial]\nkind = "random"\nseed = 3\nlevel_offset_dB = 0.0\n'
    long_blocks = _run(tmp_path, "long", rough, passages=600_000, block=200_000)
    (said,) = [n for n in long_blocks.notices if n.startswith("the wear per passage changed")]
    assert "use shorter blocks (run.block)" in said
    short = _run(tmp_path, "short", rough, passages=20_000, block=5_000)
    assert not any(n.startswith("the wear per passage changed") for n in short.notices)
    info = json.loads((tmp_path / "long" / "run.json").read_text())
    assert said in info["notices"]


def test_a_change_of_vehicle_is_not_taken_for_a_block_too_long(tmp_path):
    """Two speeds in turn: the wear changes with the vehicle every block, and says nothing of the block length."""
    rough = '[run.initial]\nkind = "random"\nseed = 3\nlevel_offset_dB = 0.0\n'
    mix = '[[run.traffic.mix]]\nshare = 0.5\nspeed_m_s = 20.0\n[[run.traffic.mix]]\nshare = 0.5\nspeed_m_s = 40.0\n'
    result = _run(tmp_path, "mix", rough + mix, passages=20_000, block=2_500)
    assert not any(n.startswith("the wear per passage changed") for n in result.notices), result.notices
    explicit = '[contact]\nmodel = "carter"\n'  # blocks the explicit Carter wear outgrows within 1.2e6 passages
    long_blocks = _run(tmp_path, "long_mix", rough + mix + explicit, passages=1_200_000, block=200_000)
    (said,) = [n for n in long_blocks.notices if n.startswith("the wear per passage changed")]
    assert "use shorter blocks (run.block)" in said  # between blocks of one speed, two blocks apart: still said
