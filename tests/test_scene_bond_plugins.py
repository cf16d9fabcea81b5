"""Scene files name any registered bond law ("parallel_bond"), a user's class by module
path ("module:Class"), or a law a --plugin module registers; an unknown name lists the
registered ones. Duplicate pairs in a scene are refused."""

import subprocess
import sys
from pathlib import Path

import pytest

import dem
from dem.io.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "user_parallel_bond.py"

SCENE = """
title = "parallel-bond chain"
[simulation]
damping = 0.3
[particles]
radius = 0.05
density = 7850
[particles.line]
n = 5
length = 0.4
direction = [1, 0, 0]
[[bonds]]
{bonds}
[[supports]]
nodes = "start"
dofs = "all"
[run]
steps = 10
"""


def scene(tmp_path, bonds: str) -> Path:
    p = tmp_path / "chain.toml"
    p.write_text(SCENE.format(bonds=bonds))
    return p


def test_scene_names_the_parallel_bond(tmp_path):
    s = load_scene(scene(tmp_path, 'group = "line"\nlaw = "parallel_bond"\n'
                                   'normal_stiffness = 2e13\nshear_stiffness = 8e12\n'
                                   'radius = 0.05'))
    law = s.sim.bond_laws[0]
    assert isinstance(law, dem.contacts.ParallelBond) and law.n_bonds == 4


def test_scene_names_a_class_by_module_path(tmp_path):
    s = load_scene(scene(tmp_path, 'group = "line"\n'
                                   'law = "dem.contacts.parallel_bond:ParallelBond"\n'
                                   'normal_stiffness = 2e13\nshear_stiffness = 8e12'))
    assert type(s.sim.bond_laws[0]).__name__ == "ParallelBond"


def test_unknown_law_lists_the_registered_ones(tmp_path):
    with pytest.raises(dem.InputError, match="parallel_bond"):
        load_scene(scene(tmp_path, 'group = "line"\nlaw = "paralel_bond"'))


def test_duplicate_pairs_in_a_scene_are_refused(tmp_path):
    with pytest.raises(dem.InputError, match="both join particles 0 and 1"):
        load_scene(scene(tmp_path, 'pairs = [[0, 1], [1, 0]]\nlaw = "timoshenko"\n'
                                   'E = 2e11\nnu = 0.3'))


def test_dem_run_plugin_registers_a_user_law(tmp_path):
    path = scene(tmp_path, 'group = "line"\nlaw = "my_parallel_bond"\nkn = 2e13\n'
                           'ks = 8e12\nradius = 0.05')
    cmd = [sys.executable, "-m", "dem.cli", "run", str(path), "--check"]
    bare = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert bare.returncode == 2 and "my_parallel_bond" in bare.stderr
    assert "Traceback" not in bare.stderr
    p = subprocess.run(cmd[:4] + ["--plugin", str(EXAMPLE)] + cmd[4:], capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "bonds: my_parallel_bond (4)" in p.stdout


def test_scene_contacts_name_a_plugin_contact_law(tmp_path):
    """``[contacts] law = "linear_spring_dashpot"`` from examples/user_contact_law.py
    (registered when --plugin imports it) builds the contact stage from its parameters."""
    path = tmp_path / "pair.toml"
    path.write_text("""
title = "two spheres, a user contact law"
[simulation]
dt = 2e-7
[particles]
radius = 0.01
density = 2500
[particles.points]
positions = [[0.0, 0.0, 0.0], [0.0199, 0.0, 0.0]]
[contacts]
law = "linear_spring_dashpot"
kn = 1e5
restitution = 0.8
mu = 0.0
[run]
steps = 10
""")
    cmd = [sys.executable, "-m", "dem.cli", "run", "--plugin",
           str(ROOT / "examples" / "user_contact_law.py"), str(path), "--check"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "contacts: linear_spring_dashpot" in p.stdout
