"""Rotor file reader: every bad input refused with one line naming the key, its range and unit."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from hydrobearing.errors import InvalidParameterError
from hydrobearing.rotor.spec import load_rotor, parse_speeds, rotor_from_dict

STEEL = {"density": 7850.0, "youngs_modulus": 2.05e11, "poisson_ratio": 0.29}


def _data(**over):
    data = {
        "name": "t",
        "shaft": {
            "material": dict(STEEL),
            "elements": [{"length": 0.1, "outer_diameter": 0.03}, {"length": 0.1, "outer_diameter": 0.03}],
        },
        "disks": [{"node": 1, "mass": 5.0, "polar_inertia": 0.01, "diametral_inertia": 0.005}],
        "bearings": [{"node": 0, "kxx": 1e7, "kyy": 1e7, "cxx": 1e3}, {"node": 2, "kxx": 1e7}],
        "analysis": {"speeds": "10:100:10", "modes": 2},
    }
    data.update(over)
    return data


def test_valid_file_and_defaults():
    spec = rotor_from_dict(_data())
    assert spec.n_nodes == 3
    np.testing.assert_allclose(spec.node_positions, [0.0, 0.1, 0.2])
    np.testing.assert_allclose(spec.analysis.speeds, np.linspace(10, 100, 10))
    assert spec.analysis.running_speed == 100.0  # default: the top speed
    assert spec.elements[0].inner_diameter == 0.0
    b = spec.bearings[1]
    # Missing coefficients are 0; kyy is not copied from kxx.
    np.testing.assert_array_equal(b.stiffness, [[1e7, 0.0], [0.0, 0.0]])
    np.testing.assert_array_equal(spec.bearings[0].damping, [[1e3, 0.0], [0.0, 0.0]])


def test_speeds_list_and_range_string():
    np.testing.assert_array_equal(parse_speeds([1, 2.5]), [1.0, 2.5])
    np.testing.assert_allclose(parse_speeds("50:550:3"), [50.0, 300.0, 550.0])


def _with(path, value):
    data = _data()
    node = data
    for key in path[:-1]:
        node = node[key]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


_DELETE = object()

BAD = [
    (("shaft", "material", "density"), -1.0, r"shaft\.material\.density must be in \(0, inf\) kg/m³; got -1"),
    (("shaft", "material", "youngs_modulus"), 0.0, r"shaft\.material\.youngs_modulus must be in \(0, inf\) Pa"),
    (("shaft", "material", "poisson_ratio"), 0.5, r"shaft\.material\.poisson_ratio must be in \(-1, 0\.5\)"),
    (("shaft", "material", "density"), "7850", r"shaft\.material\.density must be a finite number"),
    (("shaft", "material", "colour"), 1, r"unknown key\(s\) in shaft\.material: colour"),
    (("shaft", "elements", 0, "length"), 0.0, r"shaft\.elements\[0\]\.length must be in \(0, inf\) m"),
    (
        ("shaft", "elements", 1, "inner_diameter"),
        0.04,
        r"shaft\.elements\[1\]\.inner_diameter must be in \[0, 0\.03\) m",
    ),
    (("shaft", "elements", 0, "od"), 0.1, r"unknown key\(s\) in shaft\.elements\[0\]: od"),
    (("disks", 0, "node"), 3, r"disks\[0\]\.node must be an integer in \[0, 2\]"),
    (("disks", 0, "mass"), -2.0, r"disks\[0\]\.mass must be in \(0, inf\) kg"),
    (("disks", 0, "polar_inertia"), -1.0, r"disks\[0\]\.polar_inertia must be in \[0, inf\) kg·m²"),
    (("disks", 0, "diametral_inertia"), _DELETE, r"disks\[0\]\.diametral_inertia is required"),
    (("bearings", 1, "node"), 0, r"bearings must sit at distinct nodes; got nodes \[0, 0\]"),
    (("bearings", 0, "kxx"), "1e7", r"bearings\[0\]\.kxx must be a finite number"),
    (("bearings", 0, "stiffness"), 1.0, r"unknown key\(s\) in \[\[bearings\]\] entry 0: stiffness"),
    (("bearings", 0, "case"), "missing.toml", r"bearings\[0\] gives case and fixed coefficients"),
    (("analysis", "modes"), 0, r"analysis\.modes must be an integer in \[1, 40\]"),
    (("analysis", "speeds"), [10.0], r"analysis\.speeds must hold at least 2 speeds \(rad/s\)"),
    (("analysis", "speeds"), [10.0, 5.0], r"analysis\.speeds must be strictly increasing \(rad/s\)"),
    (("analysis", "speeds"), [-1.0, 5.0], r"analysis\.speeds\[\] must be in \(0, inf\) rad/s"),
    (("analysis", "speeds"), "10:100", r'analysis\.speeds must be a list or "START:STOP:COUNT" \(rad/s\)'),
    (("analysis", "speeds"), "100:10:5", r"analysis\.speeds STOP must be in \(100, inf\) rad/s"),
    (("analysis", "speeds"), "10:100:1", r"analysis\.speeds COUNT must be an integer in \[2, inf\]"),
    (("analysis", "running_speed"), 150.0, r"analysis\.running_speed must be in \[10, 100\] rad/s; got 150"),
    (("analysis", "sweep"), 1, r"unknown key\(s\) in \[analysis\]: sweep"),
]


@pytest.mark.parametrize(("path", "value", "message"), BAD, ids=[".".join(map(str, b[0])) for b in BAD])
def test_bad_value_refused(path, value, message):
    with pytest.raises(InvalidParameterError, match=message):
        rotor_from_dict(_with(path, value if value is _DELETE else copy.deepcopy(value)))


def test_unknown_table_and_missing_tables():
    with pytest.raises(InvalidParameterError, match=r"unknown key\(s\) in the rotor file: seals"):
        rotor_from_dict(_data(seals=[]))
    data = _data()
    del data["analysis"]
    with pytest.raises(InvalidParameterError, match=r"needs an \[analysis\] table"):
        rotor_from_dict(data)
    with pytest.raises(InvalidParameterError, match=r"a rotor needs at least one \[\[bearings\]\] entry"):
        rotor_from_dict(_data(bearings=[]))


def test_bearing_needs_case_or_coefficients(tmp_path):
    with pytest.raises(InvalidParameterError, match=r"bearings\[0\] must give either case"):
        rotor_from_dict(_data(bearings=[{"node": 0}]))
    with pytest.raises(InvalidParameterError, match=r"bearings\[0\]\.case must be an existing case file"):
        rotor_from_dict(_data(bearings=[{"node": 0, "case": "nope.toml"}]), base_dir=tmp_path)
    with pytest.raises(InvalidParameterError, match=r"bearings\[0\]\.surrogate needs case"):
        rotor_from_dict(_data(bearings=[{"node": 0, "kxx": 1.0, "surrogate": "m"}]))
    (tmp_path / "b.toml").write_text("")
    spec = rotor_from_dict(_data(bearings=[{"node": 0, "case": "b.toml"}]), base_dir=tmp_path)
    assert spec.bearings[0].case == tmp_path / "b.toml"  # relative to the rotor file's folder


def test_file_errors(tmp_path):
    with pytest.raises(InvalidParameterError, match=r"rotor file must exist"):
        load_rotor(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[shaft\n")
    with pytest.raises(InvalidParameterError, match=r"is not valid TOML"):
        load_rotor(bad)
