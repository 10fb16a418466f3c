"""Scene checks name the offending item; scene files are schema-checked; examples run."""

import numpy as np
import pytest
import xarray as xr
import yaml

from wallfriction.cli import main
from wallfriction.engine import (
    AxisMotion,
    Grains,
    Plane,
    RigidWall,
    Scene,
    SceneError,
    Simulation,
    SolverSettings,
)
from wallfriction.scenes.scenefile import example_scenes, scene_from_dict


def test_bad_radius_names_the_grain():
    with pytest.raises(SceneError, match="grain 2: radius"):
        Grains([[0, 0, 0], [2, 0, 0], [4, 0, 0]], [0.5, 0.5, -0.1])


def test_negative_friction_names_the_plane():
    with pytest.raises(SceneError, match="plane 'side'.*>= 0"):
        Plane([0, 0, 0], [0, 1, 0], -0.2, "side")


def test_grain_outside_periodic_box():
    with pytest.raises(SceneError, match="grain 1: x = 12 is outside the periodic box"):
        Scene(Grains([[1, 1, 1], [12, 1, 1]], 0.5), periodic={"x": 10.0})


def test_overlapping_walls_are_refused():
    a = RigidWall("bottom", [[0, 0, 0]], 0.5, 0.5)
    b = RigidWall("top", [[0.5, 0, 0]], 0.5, 0.5)
    with pytest.raises(SceneError, match="walls 'bottom' and 'top' overlap"):
        Scene(Grains([[5, 5, 5]], 0.5), walls=[a, b])


def test_free_wall_needs_mass_and_grain_behind_plane():
    with pytest.raises(SceneError, match="wall 'top'.*mass"):
        RigidWall("top", [[0, 0, 0]], 0.5, 0.5, motion=(AxisMotion(), AxisMotion(), AxisMotion("free")))
    with pytest.raises(SceneError, match="grain 0: centre is behind plane 'floor'"):
        Scene(Grains([[0, 0, -1]], 0.5), planes=[Plane([0, 0, 0], [0, 0, 1], 0.3, "floor")])


def _minimal():
    return {"grains": {"positions": [[0, 0, 0.5]], "radii": 0.5},
            "planes": [{"name": "floor", "point": [0, 0, 0], "normal": [0, 0, 1], "friction": 0.3}]}


@pytest.mark.parametrize("edit,message", [
    (lambda d: d["planes"][0].update(friction=-0.1), r"planes\.0\.friction"),
    (lambda d: d.update(colour="red"), "colour"),
    (lambda d: d.update(solver={"tol": "1e-5"}), r"solver\.tol: '1e-5' is not of type 'number'"),
    (lambda d: d["grains"].update(radii=0), r"grains\.radii"),
])
def test_schema_errors_name_the_key(edit, message):
    data = _minimal()
    edit(data)
    with pytest.raises(SceneError, match=message):
        scene_from_dict(data)


def test_yaml_reads_1e_minus_5_as_a_string_and_the_schema_says_so():
    data = yaml.safe_load("tol: 1e-5")
    assert isinstance(data["tol"], str)  # the PyYAML pitfall the schema must catch
    d = _minimal()
    d["solver"] = data
    with pytest.raises(SceneError, match="solver.tol"):
        scene_from_dict(d)


@pytest.mark.parametrize("path", example_scenes(), ids=lambda p: p.stem)
def test_examples_run_from_the_command_line(path, tmp_path, capsys):
    out = tmp_path / "out.nc"
    assert main(["run-scene", str(path), "--steps", "20", "--dt", "1e-3", "--sample-every", "10",
                 "-o", str(out), "-q"]) == 0
    with xr.open_dataset(out, engine="netcdf4") as ds:
        assert ds.sizes["sample"] == 3 and ds.sizes["step"] == 20
        for name in ("position", "velocity", "angular_velocity", "wall_force", "plane_force",
                     "sweeps", "quad", "residual", "max_overlap", "converged"):
            assert name in ds
        assert "scene_yaml" in ds.attrs and "version_numba" in ds.attrs
        assert np.isfinite(ds["position"]).all()
    assert not list(tmp_path.glob(".*tmp*")), "temporary file left behind"


def test_cli_reports_bad_scene(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("grains: {positions: [[0, 0, 0]], radii: -1}\n")
    assert main(["run-scene", str(bad), "--steps", "1", "--dt", "1e-3", "-o", str(tmp_path / "o.nc")]) == 1
    assert "grains.radii" in capsys.readouterr().err
    assert not (tmp_path / "o.nc").exists()


@pytest.mark.parametrize("content,message", [
    ("grains: {positions: [[0, 0, 1], [2, 0, 1]], radii: [0.5, -0.5]}\n",
     r"bad\.yaml: grains\.radii\.1: -0\.5 is less than or equal to the minimum of 0"),
    ("grains: {positions: [[0, 0, 1], [0, 0, 1]], radii: 0.5}\n",
     r"bad\.yaml: grains 0 and 1: same centre \[0\.0, 0\.0, 1\.0\] \(coincident grains\)"),
    ("grains: {positions: [[0, 0, 1]], radii: 0.5\nwalls: [\n", r"bad\.yaml: not valid YAML at line 2"),
    (b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe", r"bad\.yaml: not a text file"),
    ("- 1\n- 2\n", r"bad\.yaml: a scene file is a YAML mapping"),
    ("grains: {positions: [[0, 0, 1]], radii: 0.5}\nsolver: {omega: 1.5}\n",
     r"bad\.yaml: solver: .*'omega' was unexpected\) \(omega: retired: .* tag solver-variants-2026-12-24"),
    ("grains: {positions: [[0, 0, 1]], radii: 0.5}\nsolver: {momentum: 1.0}\n",
     r"bad\.yaml: solver\.momentum: 1\.0 is greater than or equal to the maximum of 1"),
])
def test_scene_file_errors_are_one_line_naming_file_and_item(tmp_path, capsys, content, message):
    """Each error is one line naming the file, the key or index and the value; no traceback."""
    bad = tmp_path / "bad.yaml"
    (bad.write_bytes if isinstance(content, bytes) else bad.write_text)(content)
    assert main(["run-scene", str(bad), "--steps", "1", "--dt", "1e-3", "-o", str(tmp_path / "o.nc")]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert __import__("re").search(message, err), err


def test_a_plane_normal_of_huge_components_is_unit_not_zero():
    """The norm of [1e308, 1e308, 0] overflows to inf: dividing by it gave a zero normal, a
    plane that touches nothing, accepted without a word (found by tests/test_fuzz.py)."""
    plane = Plane([0, 0, 0], [1e308, 1e308, 0.0], 0.3)
    assert np.allclose(plane.normal, [2**-0.5, 2**-0.5, 0.0], rtol=1e-15)
    with pytest.raises(SceneError, match="normal must not be zero"):
        Plane([0, 0, 0], [0.0, 0.0, 0.0], 0.3)


# A body placed into another is never pushed out (restitution 0, velocity-level contacts): the
# grain 0.3 d into the floor and the pair 0.5 d apart stay stuck for a whole run, so the scene
# is refused before it starts, naming the pair and the depth.
@pytest.mark.parametrize("grains,planes,message", [
    ([[0, 0, 0.2]], True, r"grain 0 and plane 'floor' overlap by 0\.3 d"),
    ([[0, 0, 3], [0, 0, 3.5]], False, r"grains 0 and 1 overlap by 0\.5 d"),
])
def test_a_scene_whose_bodies_overlap_is_refused(grains, planes, message):
    floor = [Plane([0, 0, 0], [0, 0, 1], 0.3, "floor")] if planes else []
    with pytest.raises(SceneError, match=message):
        Scene(Grains(grains, 0.5), planes=floor)
    Scene(Grains(grains, 0.5), planes=floor, overlap_tolerance=None)  # asked for: it builds


def test_overlaps_across_the_periodic_box_and_with_wall_spheres_are_found():
    grains = Grains([[0.2, 5, 5], [9.6, 5, 5], [5, 5, 1.4]], 0.5)
    wall = RigidWall("bottom", [[5, 5, 0.5]], 0.5, 0.3)
    scene = Scene(grains, periodic={"x": 10.0}, walls=[wall], overlap_tolerance=None)
    found = scene.interpenetrations()
    assert [(a, b) for a, b, _ in found] == [("grains 0", "1"), ("grain 2", "wall 'bottom' sphere 0")]
    assert np.allclose([x for _, _, x in found], [0.4, 0.1])
    with pytest.raises(SceneError, match=r"grains 0 and 1 overlap by 0\.4 d, .*\(2 pair"):
        Scene(grains, periodic={"x": 10.0}, walls=[wall])


def test_the_scene_file_sets_the_overlap_tolerance():
    data = _minimal()
    data["grains"]["positions"] = [[0, 0, 0.45]]
    with pytest.raises(SceneError, match="overlap by 0.05 d"):
        scene_from_dict(data)
    data["overlap_tolerance"] = 0.1
    scene_from_dict(data)


def test_max_overlap_reports_an_unloaded_overlap():
    # two grains 0.02 d into each other, at rest, no gravity: no contact is loaded, yet the
    # step must report the interpenetration (it read 0.0 when only loaded contacts counted)
    scene = Scene(Grains([[0, 0, 0], [0.98, 0, 0]], 0.5), gravity=[0, 0, 0], overlap_tolerance=0.05)
    report = Simulation(scene, SolverSettings()).step(1e-3)
    assert report.max_overlap == pytest.approx(0.02, abs=1e-12)


def test_run_scene_refuses_an_unwritable_output_before_the_first_step(tmp_path, capsys):
    # the output's folder is a file: the run used to do every step and then fail to write
    (tmp_path / "a_file").write_text("")
    scene = tmp_path / "scene.yaml"
    scene.write_text(yaml.safe_dump(_minimal()))
    out = tmp_path / "a_file" / "out.nc"
    assert main(["run-scene", str(scene), "--steps", "50", "--dt", "1e-3", "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "cannot write there" in err and str(out) in err
    assert "step " not in err  # no step ran
