"""Figures 5-7 (Sec. 4 of the paper) through the co-simulation: what the paper reports."""

import numpy as np
import pytest

from railrough.components.config.scenario import load_parameters
from railrough.components.track.interaction import WheelTrackInteraction
from railrough.orchestrator.cli import main

pytestmark = pytest.mark.slow  # seconds per test: left out by -m "not slow"


def _load(path):
    return np.loadtxt(path, delimiter=",", skiprows=1)


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return tmp_path_factory.mktemp("growth")


def test_fig5_profiles_follow_the_normal_load(out):
    assert main(["paper", "fig5", "--out", str(out)]) == 0
    data = _load(out / "fig5.csv")
    params = load_parameters()
    for c in (20.0, 40.0):
        d = data[data[:, 0] == c]
        passages = np.unique(d[:, 1])
        assert len(passages) == 10 and passages[-1] == 100_000
        prof = np.array([d[d[:, 1] == n, 3] for n in passages])
        assert np.allclose(prof.mean(axis=1), 0.0, atol=1e-12)  # mean wear removed
        rms = np.sqrt((prof**2).mean(axis=1))
        # Parametric excitation dominates the force from the new roughness:
        # growth nearly linear in the passages (paper Sec. 4.1).
        assert rms[-1] / rms[0] == pytest.approx(10.0, rel=0.05)
        # A higher force removes more material: the profile mirrors the load.
        force = WheelTrackInteraction(params, speed=c).solve(None).force[0]
        corr = np.corrcoef(prof[-1], force - force.mean())[0, 1]
        assert corr < -0.9
        # Roughness of order 0.1 um after 100,000 passages.
        assert 0.05e-6 < rms[-1] < 1e-6


def _figures(monkeypatch, module) -> list:
    """The figures ``module`` saves (saved as well)."""
    figures, save = [], module.save_png

    def keep(fig, path):
        figures.append(fig)
        fig.canvas.draw()  # laid out as saved, then closed by save_png (the artists stay readable)
        return save(fig, path)

    monkeypatch.setattr(module, "save_png", keep)
    return figures


def test_fig6_sleeper_wavelength_grows_with_speed(out, monkeypatch):
    from railrough.orchestrator.app.paper import fig6

    figures = _figures(monkeypatch, fig6)
    assert main(["paper", "fig6", "--out", str(out)]) == 0
    ax = figures[0].axes[0]
    lines = {line.get_label(): line.get_color() for line in ax.lines}
    assert list(lines) == ["20 m/s", "40 m/s", "60 m/s", "80 m/s"] and len(set(lines.values())) == 4  # told apart
    arrows = {a.get_text(): a.arrow_patch.get_edgecolor() for a in ax.texts}
    assert list(arrows) == list(lines)  # each arrow named with its speed, in its speed's colour
    from matplotlib.colors import to_rgba

    assert all(to_rgba(arrows[c]) == to_rgba(lines[c]) for c in lines)
    data = _load(out / "fig6.csv")
    level_10 = {c: data[(data[:, 0] == c)][0, 2] for c in (20.0, 40.0, 60.0, 80.0)}
    assert data[data[:, 0] == 20.0][0, 1] == pytest.approx(2 * np.pi / 0.6)
    # Paper: components at the sleeper-spacing wavelength increase with speed.
    assert level_10[20.0] < level_10[40.0] and level_10[20.0] < level_10[60.0] < level_10[80.0]
    # ... and the spectrum slopes down towards high wavenumbers.
    for c in (20.0, 40.0, 60.0, 80.0):
        d = data[data[:, 0] == c]
        lo = d[(d[:, 1] < 60), 2].mean()
        hi = d[(d[:, 1] > 300) & (d[:, 1] < 1000), 2].mean()
        assert hi < lo - 15


def test_fig7_soft_pad_reduces_roughness(out, monkeypatch):
    from railrough.orchestrator.app.paper import fig7

    figures = _figures(monkeypatch, fig7)
    assert main(["paper", "fig7", "--out", str(out)]) == 0
    spectrum = figures[0].axes[1]
    (mark,) = [line for line in spectrum.lines if line.get_label().startswith("pinned-pinned")]
    k_pp = mark.get_xdata()[0]
    lo, hi = spectrum.get_xlim()
    assert lo < k_pp < hi and mark.get_linewidth() > 0 and mark.get_color() != "k"  # visible among the black lines
    assert [t.get_text() for t in spectrum.get_legend().get_texts()] == [
        "rail pad stiffness 350 MN/m", "rail pad stiffness 70 MN/m", mark.get_label()]
    a = _load(out / "fig7a.csv")
    rms = {kp: np.sqrt((a[a[:, 0] == kp, 2] ** 2).mean()) for kp in (3.5e8, 0.7e8)}
    assert rms[0.7e8] < 0.8 * rms[3.5e8]
    b = _load(out / "fig7b.csv")
    stiff, soft = b[b[:, 0] == 3.5e8], b[b[:, 0] == 0.7e8]
    below = stiff[:, 1] < 150  # "for most of the wavelengths" (the long ones here)
    assert np.mean(soft[below, 2] < stiff[below, 2]) > 0.7


def test_fig8_four_wheels_grow_less_at_most_wavenumbers_but_only_a_little(out, capsys):
    """Paper Sec. 4.3: the four driving wheels of a Class 87 (two bogies, 3.3 m wheelbase, 10 m
    apart) grow less roughness than one wheel at most wavenumbers, with extra dips and peaks."""
    from railrough.orchestrator.app.paper.fig8 import compare

    assert main(["paper", "fig8", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    data = _load(out / "fig8.csv")
    for c in (20.0, 40.0):
        one = data[(data[:, 0] == c) & (data[:, 1] == 1)]
        four = data[(data[:, 0] == c) & (data[:, 1] == 4)]
        assert np.array_equal(one[:, 2], four[:, 2])
        r = compare(one[:, 2], one[:, 3], four[:, 3])
        assert r["harmonics"] == np.count_nonzero(one[:, 2] < 1300)
        assert r["lower_fraction"] > 0.5  # "at most wavenumbers"
        assert r["mean_dB"] < 0 and r["rms_dB"] > 0.5  # lower on average, with dips and peaks of its own
        assert abs(r["mean_dB"]) < 1.0  # and here only a little (docs/track.md, Fig. 8)
        assert f"{c:g} m/s, {r['harmonics']} harmonics below 1300 rad/m: four wheels lower at " \
               f"{r['lower_fraction']:.0%}" in printed
    # why the effect is small: the wheel 3.3 m behind feels a few per cent of the force at c/L
    assert "cross receptance 3.3 m away / point receptance at the sleeper-passing frequency 67 Hz: 3." in printed
