"""The command line prints the documented JSON."""
import json
import subprocess
import sys

import numpy as np

import gravalign as ga


def cli_json(*args):
    r = subprocess.run([sys.executable, "-m", "gravalign", *args], capture_output=True, text=True, check=True)
    return json.loads(r.stdout)


def test_model_json_matches_library():
    out = cli_json("model", "--latitude", "30", "--variant", "derived", "--dims", "3", "--json",
                   "--radius", "6378137", "--earth-rate", "7.2921151467e-5")
    e = ga.Experiment.paper(latitude=30, variant="derived", radius=6378137, earth_rate=7.2921151467e-5)
    m = ga.continuous_model(e)
    assert set(out) >= {"F", "H", "R", "state_names"}
    assert out["state_names"] == list(ga.state_names(3))
    np.testing.assert_array_equal(np.array(out["F"]), m.F)
    np.testing.assert_array_equal(np.array(out["H"]), m.H)
    np.testing.assert_array_equal(np.array(out["R"]), m.R)


def test_model_json_2d():
    out = cli_json("model", "--dims", "2", "--json")
    assert np.array(out["F"]).shape == (14, 14)
    assert np.array(out["H"]).shape == (4, 14)


def test_variants_json_lists_every_variant():
    out = cli_json("variants", "--json")
    assert [v["name"] for v in out] == list(ga.VARIANTS)
    assert all(v["description"] for v in out)
