"""``railrough contact`` and the paper figures 3 and 4."""

import csv
import json

import numpy as np
import pytest

from railrough.components.config.scenario import load_parameters
from railrough.orchestrator.cli import main

KEYS = {"a_m", "b_m", "p0_Pa", "Fx_N", "Fy_N", "adhesion_fraction", "wear_per_passage_m"}


@pytest.mark.parametrize("model", ["carter", "fastsim", "transient2d"])
def test_contact_command_prints_json(model, capsys):
    rc = main(["contact", "--model", model, "--normal-force", "1e5", "--creepage-long", "0.001"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert KEYS <= set(out)
    assert 0.0 < out["adhesion_fraction"] < 1.0
    assert out["Fx_N"] < 0.0  # force on the wheel opposes positive creepage
    assert 2e-10 < out["wear_per_passage_m"] < 5e-10
    if model == "fastsim":
        # 3D patch: a along the rail shorter than b across it (R_wheel < R_transverse)
        assert out["a_m"] < out["b_m"]
    else:
        assert out["b_m"] == pytest.approx(0.008)


def test_contact_command_set_and_lateral(capsys):
    rc = main(["contact", "--model", "fastsim", "--normal-force", "8e4", "--creepage-lat", "5e-4",
               "--spin", "0.1", "--set", "contact.transverse_radius_m=0.5"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["Fy_N"] < 0.0


@pytest.mark.parametrize("argv, words", [
    (["--normal-force", "-5"], ["--normal-force", "allowed range"]),
    (["--normal-force", "1e5", "--creepage-long", "3"], ["--creepage-long", "[-1, 1]"]),
    (["--normal-force", "1e5", "--set", "contact.friction_coefficient=5"],
     ["contact.friction_coefficient", "allowed range"]),
    (["--normal-force", "1e5", "--set", "nonsense"], ["SECTION.KEY=VALUE"]),
])
def test_contact_command_rejects_bad_input(argv, words, capsys):
    rc = main(["contact", "--model", "carter", *argv])
    assert rc != 0
    text = capsys.readouterr().out
    for w in words:
        assert w in text


def _read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return rows


@pytest.mark.slow
def test_fig3(tmp_path, monkeypatch):
    from railrough.orchestrator.app.paper import fig3

    figures, save = [], fig3.save_png
    monkeypatch.setattr(fig3, "save_png", lambda fig, path: (figures.append(fig), save(fig, path))[1])
    paths = fig3.make(tmp_path, load_parameters())
    for ax in figures[0].axes:  # five times, two of them on one curve: each drawn its own way
        looks = [(line.get_color(), line.get_linestyle(), line.get_marker()) for line in ax.lines]
        assert len(looks) == 5 and len(set(looks)) == 5
    assert {p.name for p in paths} == {"fig3.csv", "fig3.png"}
    rows = _read(tmp_path / "fig3.csv")
    assert list(rows[0]) == ["t_ms", "x_mm", "traction_Pa", "slip_velocity_m_s"]
    t = np.array([float(r["t_ms"]) for r in rows])
    assert sorted(set(t)) == [0.0, 0.25, 0.5, 0.75, 1.0]
    x = np.array([float(r["x_mm"]) for r in rows])
    s = np.array([float(r["slip_velocity_m_s"]) for r in rows])
    q = np.array([float(r["traction_Pa"]) for r in rows])
    # the patch length varies over the roughness cycle
    lengths = [np.ptp(x[t == ti]) for ti in (0.0, 0.25, 0.5, 0.75)]
    assert max(lengths) / min(lengths) > 1.08
    # local slip up to several times the creep velocity 0.04 m/s, at the trailing edge
    assert s.max() > 2.5 * 0.04
    assert np.all(q >= -1.0)
    # one full wavelength later (t = 1 ms) the state repeats that of t = 0
    assert np.allclose(q[t == 1.0], q[t == 0.0], rtol=1e-3, atol=1e3)


@pytest.mark.slow
def test_fig4_with_a_given_force(tmp_path):
    from railrough.orchestrator.app.paper import fig4

    params = load_parameters()
    N = params.numerics.grid_points
    x = np.arange(N) * params.sleeper.spacing_m / N
    force = (1e5 * (1 + 0.1 * np.cos(2 * np.pi * (x - 0.55) / 0.6)))[None, :]
    data = fig4.compute(params, x, force)
    paths = fig4.make(tmp_path, params, data=data)
    assert {p.name for p in paths} == {"fig4a.csv", "fig4a.png", "fig4b.csv", "fig4b.png"}
    a = _read(tmp_path / "fig4a.csv")
    assert list(a[0]) == ["x_mm", "y_mm", "wear_rate_m_s"]
    rate = np.array([float(r["wear_rate_m_s"]) for r in a])
    xa = np.array([float(r["x_mm"]) for r in a])
    assert np.all(rate >= 0) and np.any(rate == 0) and rate.max() > 0
    # zero wear in adhesion (leading part), wear in the trailing slip zone
    assert rate[xa > 0.5 * xa.max()].max() == 0.0
    b = _read(tmp_path / "fig4b.csv")
    assert list(b[0]) == ["x_m", "wear_2d_m", "wear_fastsim_m"]
    w2 = np.array([float(r["wear_2d_m"]) for r in b])
    wf = np.array([float(r["wear_fastsim_m"]) for r in b])
    assert len(b) == N
    # the two models agree within ~25 % and follow the force
    assert 0.75 < wf.mean() / w2.mean() < 1.35
    assert np.corrcoef(wf, force[0])[0, 1] > 0.98 and np.corrcoef(w2, force[0])[0, 1] > 0.98


@pytest.mark.slow
def test_fig4_from_the_track_model(tmp_path):
    rc = main(["paper", "fig4", "--out", str(tmp_path)])
    assert rc == 0
    b = _read(tmp_path / "fig4b.csv")
    w2 = np.array([float(r["wear_2d_m"]) for r in b])
    wf = np.array([float(r["wear_fastsim_m"]) for r in b])
    assert np.all(w2 > 0) and np.all(wf > 0)
    assert 0.7 < wf.mean() / w2.mean() < 1.4
