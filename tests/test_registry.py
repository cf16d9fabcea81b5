"""One registry for bond laws, contact laws and moulds: built-ins by name, module:Name
paths, a taken name refused for another class, an unknown name answered with the list."""

import pytest

import dem
from dem.registry import lookup, names, register


def test_builtins_and_paths():
    assert {"timoshenko", "tbbm", "edem", "edem_bond", "parallel_bond"} <= set(names("bond"))
    assert lookup("bond", "parallel_bond") is dem.contacts.ParallelBond
    assert lookup("contact", "hertz_mindlin") is dem.contacts.HertzMindlin
    assert lookup("bond", "dem.contacts.edem_bond:EdemBond") is dem.contacts.EdemBond
    assert set(names("mould")) >= {"box", "cylinder", "mesh"}


def test_taken_name_and_unknown_name():
    class First:
        def f(self):
            pass

    class Second:
        def f(self):
            pass

    register("bond", "registry_test_law", First)
    register("bond", "registry_test_law", First)  # the same class again: fine
    with pytest.raises(dem.InputError, match="is taken by"):
        register("bond", "registry_test_law", Second)
    with pytest.raises(dem.InputError, match=r"not a registered bond .*did you mean 'timoshenko'"):
        lookup("bond", "timoshenk")
    with pytest.raises(dem.InputError, match="cannot import module"):
        lookup("bond", "no_such_module_xyz:Law")
    with pytest.raises(dem.InputError, match="is not one of"):
        register("solver", "x", First)
