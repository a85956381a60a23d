"""The configuration loader (grid_bus.schema) on small schemas defined here.

Every problem must stop loading with a ConfigError that says where (file, field path), what
(value), the unit and what is allowed; a valid file loads into the
frozen dataclass with the declared types and defaults. The expected texts below are the message
formats stated in the loader's module docstring; the ranges are
the ones declared in the example schemas of this file.
"""
import dataclasses
import re

import pytest
import yaml

from grid_bus.schema import ConfigError, describe, from_dict, load_yaml, param

from conftest import raises_at

MODELS = ("two_inertia", "one_inertia")
frozen_dataclass = dataclasses.dataclass(frozen=True)


@frozen_dataclass
class Limits:
    """Optional nested section."""
    v_min_pu: float = param("pu", "lowest voltage", (0.5, 1.0))
    v_max_pu: float = param("pu", "highest voltage", (1.0, 1.5), default=1.1)

    def validate(self):
        if self.v_min_pu >= self.v_max_pu:
            raise ConfigError(f"v_min_pu = {self.v_min_pu:g} must be below v_max_pu = {self.v_max_pu:g}")


@frozen_dataclass
class Tap:
    """Item of a tuple of nested dataclasses."""
    name: str = param("", "tap name")
    ratio: float = param("", "turns ratio", (0.5, 1.5), open_low=True)


@frozen_dataclass
class Machine:
    """The example schema: a closed-range float, an open-interval float, an int, a str with
    choices, an optional nested dataclass and a tuple of nested dataclasses."""
    name: str = param("", "machine name")
    rs_pu: float = param("pu", "stator resistance R_s", (0.0, 0.2))
    break_fraction: float = param("", "break point", (0.0, 1.0), open_low=True, open_high=True)
    pole_pairs: int = param("-", "pole pairs p", (1, 50))
    model: str = param("", "turbine model", choices=MODELS, default="two_inertia")
    limits: Limits | None = param(doc="voltage limits", default=None)
    taps: tuple[Tap, ...] = param(doc="transformer taps", default=())


GOOD = dict(name="g1", rs_pu=0.0048, break_fraction=0.5, pole_pairs=2, model="one_inertia",
            limits=dict(v_min_pu=0.9, v_max_pu=1.2),
            taps=[dict(name="a", ratio=1.0), dict(name="b", ratio=1.05)])


def write(tmp_path, body, section="machine", name="machine.yaml"):
    """Write {section: body} as YAML; returns the path."""
    path = tmp_path / name
    path.write_text(yaml.safe_dump({section: body}, sort_keys=False))
    return path


def changed(**kv):
    """A copy of GOOD with some fields replaced (value None: field removed)."""
    data = {k: (list(v) if isinstance(v, list) else v) for k, v in GOOD.items()}
    for k, v in kv.items():
        if v is None:
            data.pop(k)
        else:
            data[k] = v
    return data


# ------------------------------------------------------------------------------------- valid file
def test_valid_file_loads_into_frozen_dataclass(tmp_path):
    path = write(tmp_path, GOOD)
    m = load_yaml(Machine, path, section="machine")
    assert isinstance(m, Machine)
    assert m.name == "g1" and m.rs_pu == 0.0048 and m.break_fraction == 0.5
    assert m.pole_pairs == 2 and isinstance(m.pole_pairs, int)
    assert m.model == "one_inertia"
    assert m.limits == Limits(0.9, 1.2)
    assert m.taps == (Tap("a", 1.0), Tap("b", 1.05)) and isinstance(m.taps, tuple)
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.rs_pu = 0.1


def test_defaults_and_closed_bounds(tmp_path):
    # optional fields omitted -> their declared defaults; the closed bounds 0 and 0.2 of rs_pu
    # are allowed; an int written as 3.0 is a whole number and becomes int 3
    data = changed(model=None, limits=None, taps=None, rs_pu=0.2, pole_pairs=3.0)
    m = load_yaml(Machine, write(tmp_path, data), section="machine")
    assert (m.model, m.limits, m.taps, m.rs_pu) == ("two_inertia", None, (), 0.2)
    assert m.pole_pairs == 3 and isinstance(m.pole_pairs, int)
    assert load_yaml(Machine, write(tmp_path, changed(rs_pu=0)), section="machine").rs_pu == 0.0
    # nested default: v_max_pu = 1.1 when only v_min_pu is given
    m = load_yaml(Machine, write(tmp_path, changed(limits=dict(v_min_pu=0.95))), section="machine")
    assert m.limits == Limits(0.95, 1.1)
    # inside the open interval (0, 1), close to both ends
    for bf in (1e-9, 0.999999):
        assert load_yaml(Machine, write(tmp_path, changed(break_fraction=bf)), section="machine").break_fraction == bf


def test_from_dict_without_file():
    m = from_dict(Machine, GOOD)
    assert m.taps[1].ratio == 1.05
    with pytest.raises(ConfigError, match=re.escape("<dict>: rs_pu = 0.3 is outside [0, 0.2] pu (stator resistance R_s)")):
        from_dict(Machine, changed(rs_pu=0.3))
    with pytest.raises(ConfigError, match=re.escape("cfg.yaml: machine.rs_pu = 0.3 is outside [0, 0.2] pu")):
        from_dict(Machine, changed(rs_pu=0.3), "cfg.yaml", "machine")


# ------------------------------------------------------------------------------------- missing
def test_missing_field(tmp_path):
    path = write(tmp_path, changed(rs_pu=None))
    with raises_at(path, "machine.rs_pu is missing (stator resistance R_s) [pu]; allowed [0, 0.2] pu"):
        load_yaml(Machine, path, section="machine")


def test_missing_open_interval_field_states_open_range(tmp_path):
    path = write(tmp_path, changed(break_fraction=None))
    with raises_at(path, "machine.break_fraction is missing (break point); allowed (0, 1)"):
        load_yaml(Machine, path, section="machine")


def test_missing_nested_field(tmp_path):
    path = write(tmp_path, changed(limits=dict(v_max_pu=1.2)))
    with raises_at(path, "machine.limits.v_min_pu is missing (lowest voltage) [pu]; allowed [0.5, 1] pu"):
        load_yaml(Machine, path, section="machine")


def test_missing_field_in_tuple_item(tmp_path):
    path = write(tmp_path, changed(taps=[dict(name="a", ratio=1.0), dict(name="b")]))
    with raises_at(path, "machine.taps[1].ratio is missing (turns ratio); allowed (0.5, 1.5]"):
        load_yaml(Machine, path, section="machine")


# ------------------------------------------------------------------------------------- unknown keys
def test_unknown_key_suggests_closest(tmp_path):
    data = changed(rs_pu=None)
    data["rs_p"] = 0.01
    path = write(tmp_path, data)
    # "FILE: machine unknown key ..." (the loader writes no colon after the section name)
    with pytest.raises(ConfigError, match=re.escape(f"{path}: machine") + ":? " + re.escape(
            "unknown key 'rs_p'; did you mean 'rs_pu'? (valid keys: name, rs_pu, break_fraction, "
            "pole_pairs, model, limits, taps)")):
        load_yaml(Machine, path, section="machine")


def test_unknown_key_without_close_match_lists_valid_keys(tmp_path):
    data = changed()
    data["zzzz"] = 1
    path = write(tmp_path, data)
    with pytest.raises(ConfigError) as err:
        load_yaml(Machine, path, section="machine")
    msg = str(err.value)
    assert "unknown key 'zzzz'" in msg and "did you mean" not in msg
    assert "(valid keys: name, rs_pu, break_fraction, pole_pairs, model, limits, taps)" in msg
    assert msg.startswith(f"{path}: machine")


def test_unknown_key_in_nested_section(tmp_path):
    path = write(tmp_path, changed(limits=dict(v_min_pu=0.9, v_mx_pu=1.2)))
    with pytest.raises(ConfigError, match=re.escape(f"{path}: machine.limits") + ":? " + re.escape(
            "unknown key 'v_mx_pu'; did you mean 'v_max_pu'? (valid keys: v_min_pu, v_max_pu)")):
        load_yaml(Machine, path, section="machine")


def test_unknown_key_in_tuple_item(tmp_path):
    path = write(tmp_path, changed(taps=[dict(name="a", ratoi=1.0)]))
    with pytest.raises(ConfigError, match=re.escape(f"{path}: machine.taps[0]") + ":? " + re.escape(
            "unknown key 'ratoi'; did you mean 'ratio'? (valid keys: name, ratio)")):
        load_yaml(Machine, path, section="machine")


# ------------------------------------------------------------------------------------- wrong type
@pytest.mark.parametrize("bad", ["abc", True, [0.1]])
def test_wrong_type_for_number(tmp_path, bad):
    path = write(tmp_path, changed(rs_pu=bad))
    with raises_at(path, f"machine.rs_pu = {bad!r} should be a number [pu], allowed [0, 0.2] pu "
                         "(stator resistance R_s)"):
        load_yaml(Machine, path, section="machine")


def test_int_field_rejects_fraction(tmp_path):
    path = write(tmp_path, changed(pole_pairs=2.5))
    with raises_at(path, "machine.pole_pairs = 2.5 should be a whole number (pole pairs p)"):
        load_yaml(Machine, path, section="machine")


def test_nan_is_not_a_number_value(tmp_path):
    path = tmp_path / "machine.yaml"
    path.write_text(yaml.safe_dump({"machine": changed()}, sort_keys=False).replace("rs_pu: 0.0048", "rs_pu: .nan"))
    with raises_at(path, "machine.rs_pu = nan is not a finite number (stator resistance R_s)"):
        load_yaml(Machine, path, section="machine")


def test_wrong_type_for_text_list_and_section(tmp_path):
    path = write(tmp_path, changed(name=["g1"]))
    with raises_at(path, "machine.name = ['g1'] should be text (machine name)"):
        load_yaml(Machine, path, section="machine")
    path = write(tmp_path, changed(taps=dict(name="a", ratio=1.0)))
    with raises_at(path, "machine.taps = {'name': 'a', 'ratio': 1.0} should be a list (transformer taps)"):
        load_yaml(Machine, path, section="machine")
    path = write(tmp_path, changed(limits=5))
    with raises_at(path, "machine.limits should be a mapping of Limits fields, got 5"):
        load_yaml(Machine, path, section="machine")
    path = write(tmp_path, [1, 2])
    with raises_at(path, "machine should be a mapping of Machine fields, got [1, 2]"):
        load_yaml(Machine, path, section="machine")


# ------------------------------------------------------------------------------------- out of range
@pytest.mark.parametrize("value, text", [
    (0.25, "0.25"),       # above the closed upper bound 0.2
    (-0.01, "-0.01"),     # below the closed lower bound 0
])
def test_out_of_closed_range(tmp_path, value, text):
    path = write(tmp_path, changed(rs_pu=value))
    with raises_at(path, f"machine.rs_pu = {text} is outside [0, 0.2] pu (stator resistance R_s)"):
        load_yaml(Machine, path, section="machine")


@pytest.mark.parametrize("value, text", [
    (0.0, "0"),           # the open lower bound itself
    (1.0, "1"),           # the open upper bound itself
    (1.2, "1.2"),         # beyond
    (-0.5, "-0.5"),
])
def test_out_of_open_interval(tmp_path, value, text):
    path = write(tmp_path, changed(break_fraction=value))
    with raises_at(path, f"machine.break_fraction = {text} is outside (0, 1) (break point)"):
        load_yaml(Machine, path, section="machine")


def test_int_out_of_range(tmp_path):
    path = write(tmp_path, changed(pole_pairs=0))
    with raises_at(path, "machine.pole_pairs = 0 is outside [1, 50] (pole pairs p)"):
        load_yaml(Machine, path, section="machine")


def test_out_of_range_in_nested_and_tuple_item(tmp_path):
    path = write(tmp_path, changed(limits=dict(v_min_pu=0.3)))
    with raises_at(path, "machine.limits.v_min_pu = 0.3 is outside [0.5, 1] pu (lowest voltage)"):
        load_yaml(Machine, path, section="machine")
    # the open lower bound 0.5 of a tuple item's field
    path = write(tmp_path, changed(taps=[dict(name="a", ratio=1.0), dict(name="b", ratio=0.5)]))
    with raises_at(path, "machine.taps[1].ratio = 0.5 is outside (0.5, 1.5] (turns ratio)"):
        load_yaml(Machine, path, section="machine")


def test_validate_hook_gets_the_source(tmp_path):
    path = tmp_path / "limits.yaml"
    path.write_text("limits: {v_min_pu: 1.0, v_max_pu: 1.0}\n")
    with raises_at(path, "limits: v_min_pu = 1 must be below v_max_pu = 1"):
        load_yaml(Limits, path, section="limits")


def test_nested_error_names_the_file_once(tmp_path):
    path = write(tmp_path, changed(limits=dict(v_min_pu=0.3)))
    with pytest.raises(ConfigError) as err:
        load_yaml(Machine, path, section="machine")
    # the message format: 'FILE: section.field = VALUE is outside [lo, hi] unit (doc)'
    assert str(err.value) == f"{path}: machine.limits.v_min_pu = 0.3 is outside [0.5, 1] pu (lowest voltage)"


# ------------------------------------------------------------------------------------- choices
def test_bad_choice_suggests_closest(tmp_path):
    path = write(tmp_path, changed(model="two_inertai"))
    with raises_at(path, "machine.model = 'two_inertai' is not one of 'two_inertia', 'one_inertia'; "
                         "did you mean 'two_inertia'?"):
        load_yaml(Machine, path, section="machine")


def test_bad_choice_without_close_match(tmp_path):
    path = write(tmp_path, changed(model="dfig"))
    with pytest.raises(ConfigError) as err:
        load_yaml(Machine, path, section="machine")
    assert str(err.value) == f"{path}: machine.model = 'dfig' is not one of 'two_inertia', 'one_inertia'"


# ------------------------------------------------------------------------------------- file level
def test_invalid_yaml(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("machine:\n  name: g1\n  rs_pu: [0.1\n")
    with raises_at(path, "not valid YAML ("):
        load_yaml(Machine, path, section="machine")


def test_missing_top_level_section(tmp_path):
    path = write(tmp_path, GOOD, section="generator")
    with raises_at(path, "the top-level key 'machine' is missing (found: generator)"):
        load_yaml(Machine, path, section="machine")
    empty = tmp_path / "empty.yaml"
    empty.write_text("# nothing\n")
    with raises_at(empty, "the top-level key 'machine' is missing (found: none)"):
        load_yaml(Machine, empty, section="machine")


def test_unknown_top_level_key(tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text(yaml.safe_dump({"machine": GOOD, "machnie": {}}, sort_keys=False))
    with raises_at(path, "unknown top-level key 'machnie' (valid: 'machine'"):
        load_yaml(Machine, path, section="machine")


def test_unreadable_file(tmp_path):
    missing = tmp_path / "nope.yaml"
    with raises_at(missing, "cannot read (No such file or directory)"):
        load_yaml(Machine, missing, section="machine")
    with raises_at(tmp_path, "cannot read (Is a directory)"):
        load_yaml(Machine, tmp_path, section="machine")


# ------------------------------------------------------------------------------------- describe
def test_describe_rows():
    rows = {r["name"]: r for r in describe(Machine)}
    assert list(rows) == ["name", "rs_pu", "break_fraction", "pole_pairs", "model", "limits", "taps"]
    assert rows["rs_pu"] == dict(name="rs_pu", type="float", unit="pu", range="[0, 0.2] pu",
                                 default="required", doc="stator resistance R_s")
    assert rows["break_fraction"]["range"] == "(0, 1)"
    assert rows["pole_pairs"]["type"] == "int" and rows["pole_pairs"]["range"] == "[1, 50]"
    assert rows["model"]["range"] == "one of 'two_inertia', 'one_inertia'"
    assert rows["model"]["default"] == "two_inertia"
    assert rows["name"]["range"] == "any value" and rows["name"]["type"] == "str"
    assert rows["limits"]["default"] is None and rows["limits"]["doc"] == "voltage limits"
    assert rows["taps"]["default"] == () and rows["taps"]["doc"] == "transformer taps"
    lim = {r["name"]: r for r in describe(Limits)}
    assert lim["v_max_pu"]["default"] == 1.1 and lim["v_max_pu"]["range"] == "[1, 1.5] pu"
    tap = {r["name"]: r for r in describe(Tap)}
    assert tap["ratio"]["range"] == "(0.5, 1.5]"
