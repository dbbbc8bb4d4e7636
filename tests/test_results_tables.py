"""Results in xarray and pandas (Results.to_xarray, to_dataframe) and the readers by name
(body, sensor, wheel, driver, spring, input): every time series of a run with a body, a wheel,
a driver, a spring, sensors and an input, against the raw h5py datasets, bit for bit."""

import sys

import h5py
import numpy as np
import pytest

from flexsat import Results, load_model, loads_model, simulate
from flexsat.results import UnknownName

from helpers import EXAMPLES, flying_beam, section

pytest.importorskip("xarray")
pytest.importorskip("pandas")

# a hub body carrying a wheel (its motor torque a history) and a boom, torqued by input
# "slew"; apart, an arm turned by a driver at D, tied to the boom's tip by a spring
CRAFT = '[model]\nname = "xr-craft"\n' + section("tube", 1e6, 1e6, 6e3, 5e3, 0.8, 1e-4) + """
[points]
P1 = [0.5, 0.0, 0.0]
T1 = [3.5, 0.0, 0.0]
D = [0.0, 5.0, 0.0]
E = [2.0, 5.0, 0.0]
[[beams]]
name = "boom"
from = "P1"
to = "T1"
section = "tube"
elements = 3
[[beams]]
name = "arm"
from = "D"
to = "E"
section = "tube"
elements = 2
[[masses]]
at = "E"
mass = 1.0
[[bodies]]
name = "hub"
center = [0.0, 0.0, 0.0]
mass = 50.0
inertia = [[40.0, 0.0, 0.0], [0.0, 40.0, 0.0], [0.0, 0.0, 30.0]]
attach = ["P1"]
[[loads]]
at = "hub"
moment = [0.0, 0.0, 10.0]
input = "slew"
[[wheels]]
name = "w1"
at = "hub"
axis = [0.0, 0.0, 1.0]
inertia = 0.05
speed = 10.0
torque = "motor"
[[springs]]
name = "tie"
between = ["T1", "E"]
stiffness = 100.0
[[drivers]]
name = "motor"
at = "D"
axis = [0.0, 0.0, 1.0]
angle = "spin"
[histories.spin]
t = [0.0, 1.0]
value = [0.0, 0.5]
[histories.motor]
t = [0.0, 1.0]
value = [0.0, 0.1]
[[sensors]]
name = "attitude"
at = "hub"
quantity = "rotation"
[[sensors]]
name = "tip"
at = "T1"
quantity = "position"
[analysis]
type = "dynamic"
t_end = 0.1
dt = 0.02
"""


@pytest.fixture(scope="module")
def craft(tmp_path_factory):
    """The craft's results file (6 written steps) and its time series read with h5py."""
    out = tmp_path_factory.mktemp("craft") / "craft.h5"
    simulate(loads_model(CRAFT), output=out)
    raw = {}
    with h5py.File(out, "r") as f:
        f.visititems(lambda name, obj: raw.__setitem__(name, obj[()])
                     if isinstance(obj, h5py.Dataset) and obj.maxshape[:1] == (None,)
                     and name.split("/")[0] not in ("checkpoint", "time") else None)
        time = f["time"][()]
    return out, raw, time


def test_to_xarray_holds_every_time_series_of_the_file_bit_for_bit(craft):
    """Each of the file's 45 time series (checkpoint aside) is a variable of its path with the
    same values, the beams' on node_BEAM / element_BEAM, the components labelled; the wheel's
    speed at t = 0 is its given 10 rad/s and the driver's angle its history 0.5 t."""
    path, raw, time = craft
    with Results(path) as r:
        ds = r.to_xarray()
    assert set(ds.data_vars) == set(raw) and len(raw) == 45
    for name, values in raw.items():
        assert np.array_equal(ds[name].values, values), name
    assert np.array_equal(ds["time"].values, time) and len(time) == 6
    assert ds["beams/boom/position"].dims == ("time", "node_boom", "component")
    assert ds["beams/boom/rotation"].dims == ("time", "node_boom", "quaternion")
    assert ds["beams/arm/strain"].dims == ("time", "element_arm", "strain_component")
    assert ds["beams/arm/stress"].dims == ("time", "element_arm", "stress_component")
    assert ds["sensors/attitude"].dims == ("time", "quaternion")
    assert ds["sensors/tip"].dims == ("time", "component")
    assert list(ds["quaternion"].values) == ["x", "y", "z", "w"]
    assert ds["wheels/w1/speed"].values[0] == 10.0
    assert np.abs(ds["drivers/motor/angle"].values - 0.5 * time).max() < 1e-15
    # components by label: the hub's quaternion w and the tip sensor's x
    assert np.array_equal(ds["bodies/hub/rotation"].sel(quaternion="w").values,
                          raw["bodies/hub/rotation"][:, 3])
    assert np.array_equal(ds["sensors/tip"].sel(component="x").values, raw["sensors/tip"][:, 0])


def test_to_xarray_coordinates_units_and_settings(craft):
    """The nodes' reference positions and arc lengths (3 equal elements of the 3 m boom:
    s = 0, 1, 2, 3 m to round-off), the element midpoints, SI units by quantity (the sensors'
    by their model quantity) and the model's resolved settings (dt, the default integrator)."""
    path, _, _ = craft
    with Results(path) as r:
        ds = r.to_xarray()
        with h5py.File(path, "r") as f:
            reference = f["beams/boom/reference"][()]
    assert np.array_equal(ds["beams/boom/reference"].values, reference)
    assert np.abs(ds["s_boom"].values - [0.0, 1.0, 2.0, 3.0]).max() < 1e-15
    assert np.abs(ds["s_element_boom"].values - [0.5, 1.5, 2.5]).max() < 1e-15
    assert ds["beams/boom/position"].coords["s_boom"].dims == ("node_boom",)
    units = {name: ds[name].attrs["units"] for name in ds.data_vars}
    assert units["beams/boom/position"] == "m" and units["bodies/hub/velocity"] == "m/s"
    assert units["sensors/tip"] == "m" and units["sensors/attitude"] == "1"
    assert units["wheels/w1/speed"] == "rad/s" and units["drivers/motor/moment"] == "N m"
    assert units["energy/kinetic"] == "J" and units["springs/tie/force"] == "N"
    assert ds["time"].attrs["units"] == "s"
    assert ds.attrs["status"] == "complete" and ds.attrs["analysis"] == "dynamic"
    assert ds.attrs["model.name"] == "xr-craft" and ds.attrs["analysis.dt"] == 0.02
    assert ds.attrs["analysis.integrator"] == "energy-decaying"  # the default, resolved


def test_to_dataframe_columns_are_the_raw_components(craft):
    """One row per time (and node), one column per series and component (PATH.x, ...); None
    gives every series of time only (the beams' left out)."""
    path, raw, time = craft
    with Results(path) as r:
        hub = r.to_dataframe("bodies/hub/rotation")
        boom = r.to_dataframe(["beams/boom/position", "beams/boom/velocity"])
        every = r.to_dataframe()
        strain = r.to_dataframe("beams/arm/strain")
    assert list(hub.columns) == [f"bodies/hub/rotation.{c}" for c in "xyzw"]
    assert np.array_equal(hub.index.values, time)
    assert np.array_equal(hub.values, raw["bodies/hub/rotation"])
    assert boom.index.names == ["time", "node_boom"] and boom.shape == (6 * 4, 6)
    assert np.array_equal(boom["beams/boom/velocity.y"].values,
                          raw["beams/boom/velocity"][:, :, 1].reshape(-1))
    assert np.array_equal(boom.loc[time[3], "beams/boom/position.x"].values,
                          raw["beams/boom/position"][3, :, 0])
    assert np.array_equal(strain["beams/arm/strain.K3"].values,
                          raw["beams/arm/strain"][:, :, 5].reshape(-1))
    assert np.array_equal(every["wheels/w1/speed"].values, raw["wheels/w1/speed"])
    assert np.array_equal(every["inputs/slew"].values, raw["inputs/slew"])
    assert not any(c.startswith("beams/") for c in every.columns)


def test_to_dataframe_refuses_unknown_names_and_mixed_rows(craft):
    path, _, _ = craft
    with Results(path) as r:
        with pytest.raises(KeyError, match="no series 'bodies/hub/spin'.*bodies/hub/rotation"):
            r.to_dataframe("bodies/hub/spin")
        with pytest.raises(ValueError, match="do not share their rows"):
            r.to_dataframe(["beams/boom/position", "energy/kinetic"])


def test_readers_by_name_give_the_raw_series(craft):
    """body, sensor, wheel, driver, spring, point, input: the datasets of that name."""
    path, raw, _ = craft
    with Results(path) as r:
        assert r.bodies == ["hub"] and r.wheels == ["w1"] and r.drivers == ["motor"]
        assert r.sensors == ["attitude", "tip"] and r.inputs == ["slew"]
        assert np.array_equal(r.body("hub").quaternion, raw["bodies/hub/rotation"])
        assert np.array_equal(r.body("hub").rotation.as_quat(), raw["bodies/hub/rotation"])
        assert np.array_equal(r.body("hub").angular_velocity, raw["bodies/hub/angular_velocity"])
        assert np.array_equal(r.sensor("attitude"), raw["sensors/attitude"])
        assert np.array_equal(r.sensor("tip"), raw["sensors/tip"])
        assert np.array_equal(r.wheel("w1").speed, raw["wheels/w1/speed"])
        assert np.array_equal(r.wheel("w1").momentum, raw["wheels/w1/momentum"])
        assert np.array_equal(r.driver("motor").moment, raw["drivers/motor/moment"])
        assert np.array_equal(r.spring("tie").force, raw["springs/tie/force"])
        assert np.array_equal(r.input("slew"), raw["inputs/slew"])
        assert np.array_equal(r.frame["velocity"], raw["frame/velocity"])


@pytest.mark.parametrize("reader, name, names", [
    ("body", "hu", "bodies: hub"), ("sensor", "rate", "sensors: attitude, tip"),
    ("wheel", "w2", "wheels: w1"), ("driver", "m", "drivers: motor"),
    ("beam", "AB", "beams: arm, boom"), ("point", "Q", "points: D, E, P1, T1"),
    ("spring", "s", "springs: tie"), ("input", "u", "inputs: slew")])
def test_an_unknown_name_is_a_key_error_naming_those_of_the_file(craft, reader, name, names):
    path, _, _ = craft
    with Results(path) as r, pytest.raises(UnknownName) as err:
        getattr(r, reader)(name)
    assert isinstance(err.value, KeyError)
    assert str(err.value) == f"no {reader} {name!r} in {path} ({names})"


def test_a_file_without_the_group_says_so(tmp_path):
    """The flying beam (no bodies, wheels, sensors): the reader says the file has none, and
    its Dataset holds its beam, energy, momentum, frame and solver series."""
    out = tmp_path / "fly.h5"
    simulate(loads_model(flying_beam(t_end=0.2)), output=out)
    with Results(out) as r:
        with pytest.raises(KeyError, match=r"no body 'hub' in .* \(it has no bodies\)"):
            r.body("hub")
        with pytest.raises(KeyError, match=r"\(it has no wheels\)"):
            r.wheel("w1")
        ds = r.to_xarray()
        assert np.array_equal(ds["energy/kinetic"].values, r.energy["kinetic"])
        (beam,) = r.beams
        assert np.array_equal(ds[f"beams/{beam}/angular_velocity"].values,
                              r.beam(beam).angular_velocity)


def test_a_static_run_is_labelled_by_its_load_factor(tmp_path):
    """bend45 (12 load steps, a 45° arc of radius 100 in 8 elements): time is the load factor
    (units "1"), 1/12 ... 1; s_bend sums the chords, 16 R sin(π/64) = 78.50828 m to round-off
    (the arc R π/4 is 0.031537 m longer: R θ³/(24 n²) = 0.031541 m at leading order); the
    settings as the model file gives them (steps 12, interpolation "incremental")."""
    simulate(load_model(EXAMPLES / "bend45.toml"), output=tmp_path / "bend45.h5")
    with Results(tmp_path / "bend45.h5") as r:
        ds = r.to_xarray()
        tip = r.to_dataframe("points/tip/position")
    assert ds["time"].attrs["units"] == "1" and "load factor" in ds["time"].attrs["description"]
    assert np.abs(ds["time"].values - np.arange(13) / 12).max() < 1e-15
    s = ds["s_bend"].values
    assert abs(s[-1] - 1600 * np.sin(np.pi / 64)) < 1e-12
    assert 0 < 25 * np.pi - s[-1] < 100 * (np.pi / 4) ** 3 / (24 * 64)
    assert ds.attrs["analysis.steps"] == 12 and ds.attrs["analysis.interpolation"] == "incremental"
    assert np.array_equal(tip.values[-1], ds["points/tip/position"].values[-1])


def test_without_xarray_the_message_names_the_extra(craft, monkeypatch):
    path, _, _ = craft
    monkeypatch.setitem(sys.modules, "xarray", None)
    monkeypatch.setitem(sys.modules, "pandas", None)
    with Results(path) as r:
        with pytest.raises(ImportError, match=r"pip install 'flexsat\[xarray\]'"):
            r.to_xarray()
        with pytest.raises(ImportError, match=r"pip install 'flexsat\[xarray\]'"):
            r.to_dataframe("energy/kinetic")
