"""Vehicles over the passages: constant, timetable, traffic mix (railrough.components.vehicle.traffic)."""

import pytest

from railrough.components.vehicle.traffic import Timetable, TrafficMix, Vehicle, mix_from_entries

BASE = dict(speed_m_s=40.0, static_load_N=1e5, creepage_long=0.001, creepage_lat=0.0, spin=0.0)


def test_vehicle_broadcasts_and_names_what_is_out_of_range():
    v = Vehicle.of(2, **BASE)
    assert v.static_load_N.tolist() == [1e5, 1e5] and v.speed_m_s == 40.0
    with pytest.raises(ValueError) as err:
        Vehicle.of(2, **{**BASE, "speed_m_s": 400.0, "creepage_long": [0.001, 3.0], "static_load_N": [1, 2, 3]})
    text = str(err.value)
    assert "speed_m_s = 400.0: outside the allowed range [1, 150]" in text
    assert "creepage_long[2] = 3.0: outside the allowed range [-1, 1]" in text
    assert "static_load_N: 3 values for 2 wheel(s)" in text


def test_timetable_previous_and_linear(tmp_path):
    base = Vehicle.of(1, **BASE)
    f = tmp_path / "t.csv"
    f.write_text("# a timetable\npassages,speed_m_s,creepage_long[1]\n0,40,0.001\n1000,20,0.003\n")
    prev = Timetable.from_csv(f, base)
    assert prev.at(999.0).speed_m_s == 40.0 and prev.at(1000.0).speed_m_s == 20.0
    assert prev.at(-5.0).creepage_long[0] == 0.001 and prev.at(1e9).creepage_long[0] == 0.003
    assert prev.at(500.0).static_load_N[0] == 1e5  # a missing column keeps the base value
    lin = Timetable.from_csv(f, base, "linear")
    assert lin.at(250.0).speed_m_s == pytest.approx(35.0, rel=1e-15)
    assert lin.at(750.0).creepage_long[0] == pytest.approx(0.0025, rel=1e-12)


@pytest.mark.parametrize("text, needle", [
    ("passages,speed_m_s\n0,40\n10,400\n", "line 3, column 2: speed_m_s = 400.0: outside the allowed range"),
    ("passages,creepage_long[1]\n0,0.001\n", "creepage_long[2] missing"),
    ("passages,speed\n0,40\n", "unknown column(s) speed"),
    ("time,speed_m_s\n0,40\n", "the first column must be 'passages'"),
    ("passages,speed_m_s\n0,40\n0,30\n", "line 3, column 1: passages 0 does not increase"),
    ("passages,speed_m_s\n0,fast\n", "line 2"),
    ("passages,speed_m_s\n0,40,1\n", "line 2 has 3 values"),
])
def test_timetable_errors_name_the_file_and_the_place(tmp_path, text, needle):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    wheels = 2 if "creepage_long[1]" in text else 1
    with pytest.raises(ValueError) as err:
        Timetable.from_csv(f, Vehicle.of(wheels, **BASE))
    assert str(err.value).startswith(str(f)) and needle in str(err.value), str(err.value)


def _run_mix(mix: TrafficMix, blocks) -> list[int]:
    chosen = []
    for h in blocks:
        chosen.append(mix.choose())
        mix.advance(h)
    return chosen


def test_each_block_runs_the_type_furthest_behind_its_share():
    slow, fast = Vehicle.of(1, **{**BASE, "speed_m_s": 20.0}), Vehicle.of(1, **BASE)
    assert _run_mix(TrafficMix([slow, fast], [0.5, 0.5]), [1000.0] * 6) == [0, 1, 0, 1, 0, 1]
    # 30/70 over 100 blocks of 7 passages: the passages of each type follow the share within one block
    mix = TrafficMix([slow, fast], [0.3, 0.7])
    _run_mix(mix, [7.0] * 100)
    assert abs(mix.done[0] - 0.3 * 700) <= 7.0 and sum(mix.done) == 700.0
    # resumed from its counts, it continues the same sequence
    a = TrafficMix([slow, fast], [0.3, 0.7])
    first = _run_mix(a, [7.0] * 13)
    b = TrafficMix([slow, fast], [0.3, 0.7], done=a.done)
    assert first + _run_mix(b, [7.0] * 7) == _run_mix(TrafficMix([slow, fast], [0.3, 0.7]), [7.0] * 20)


def test_mix_from_scenario_tables():
    base = Vehicle.of(2, **BASE)
    mix = mix_from_entries([{"share": 0.25, "speed_m_s": 20.0, "static_load_N": [8e4, 9e4]},
                            {"share": 0.75, "spin": 0.2}], base)
    assert mix.vehicles[0].static_load_N.tolist() == [8e4, 9e4] and mix.vehicles[0].creepage_long[1] == 0.001
    assert mix.vehicles[1].speed_m_s == 40.0 and mix.vehicles[1].spin.tolist() == [0.2, 0.2]
    with pytest.raises(ValueError, match="shares"):
        mix_from_entries([{"share": 0.5}], base)
    with pytest.raises(ValueError, match="entry 2: speed_m_s = -1"):
        mix_from_entries([{"share": 0.5}, {"share": 0.5, "speed_m_s": -1.0}], base)
