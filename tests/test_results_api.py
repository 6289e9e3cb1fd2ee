"""The notebook API: run_scene, load_result round trips, repr, tables, VTK, plots, animation."""

from __future__ import annotations

import importlib.util
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from ancf_runtime import (
    Joint,
    Model,
    RunFailedWarning,
    System,
    load_result,
    run_scene,
    run_static,
)
from ancf_runtime.core import serialize
from ancf_runtime.core.quantities import describe

SCENES = REPO / "scenes"
FAILING = ["solver.max_iterations=2", "solver.max_step_cuts=0", "solver.adaptive=false"]
needs = {
    name: pytest.mark.skipif(importlib.util.find_spec(name) is None, reason=f"no {name}")
    for name in ("matplotlib", "pandas", "xarray", "meshio")
}


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> tuple[object, Path]:
    """The paper pendulum for 0.2 s, with its files (and the VTK series) written."""
    out = tmp_path_factory.mktemp("pendulum")
    result = run_scene(SCENES / "paper_pendulum.toml", ["solver.end_time=0.2"], out=out, vtk=True)
    return result, out


@pytest.fixture(scope="module")
def failed() -> object:
    with pytest.warns(RunFailedWarning, match=r"the dynamic run failed \(kept to t = "):
        return run_scene(SCENES / "berzeri_pendulum.toml", FAILING)


def test_load_result_round_trips_every_array(written) -> None:
    result, out = written
    loaded = load_result(out)
    with np.load(out / "result.npz") as data:
        stored = {name: data[name] for name in data.files}
    again = loaded.arrays()
    assert set(again) == set(stored) == set(result.arrays())
    for name, values in stored.items():
        np.testing.assert_array_equal(again[name], values, err_msg=name)
    assert loaded.status == result.status and loaded.method == result.method
    assert loaded.title == result.title and loaded.title.startswith("Flexible pendulum")
    assert loaded.stats == result.stats
    assert [p.name for p in loaded.probe_specs] == [p.name for p in result.probe_specs]
    assert loaded.probe_specs == result.probe_specs
    assert loaded.system.model == result.system.model
    assert loaded.notes() == result.notes()
    # the rebuilt system gives the same probes from the same states
    from ancf_runtime.core.probes import evaluate_probe

    tip = evaluate_probe(loaded.system, loaded.probe_specs[0], loaded.q, loaded.qd)
    np.testing.assert_allclose(tip, result.probes["tip"], rtol=1e-12, atol=1e-12)


def test_summary_says_every_arrays_unit(written) -> None:
    _, out = written
    arrays = json.loads((out / "summary.json").read_text())["result"]["arrays"]
    assert arrays["t"]["unit"] == "s" and arrays["energy_kinetic"]["unit"] == "J"
    assert arrays["probe_tip"]["components"] == ["x", "y"] and arrays["probe_tip"]["unit"] == "m"
    assert arrays["gauss_bending_moment"]["unit"] == "N m"
    assert arrays["reaction_A"]["components"] == ["Fx", "Fy"]


def test_a_model_survives_serialization(paper_pendulum) -> None:
    system, _ = paper_pendulum
    data = json.loads(json.dumps(serialize.model_to_data(system.model)))
    assert serialize.model_from_data(data) == system.model
    with pytest.raises(ValueError, match="unknown class 'Spaceship'"):
        serialize.from_data({"class": "Spaceship"})


def test_reactions_are_labelled_by_joint_name_and_component() -> None:
    from conftest import SLENDER

    model = Model(gravity=(0.0, -9.81))
    beam = model.add_beam(SLENDER.beam("beam", (0.0, 0.0), (1.0, 0.0), 2))
    model.add_joint(Joint("clamp", beam.start_point, name="wall"))
    result = run_static(System(model), load_steps=1)
    assert list(result.reactions) == ["wall"]
    q = result.quantities()["reaction_wall"]
    assert q.components == ("Fx", "Fy", "M") and q.component_units == ("N", "N", "N m")
    weight = SLENDER.density * SLENDER.area * 9.81
    assert result.reactions["wall"][-1, 1] == pytest.approx(weight, rel=1e-9)
    with pytest.raises(ValueError, match="duplicate joint name"):
        model.add_joint(Joint("pin", beam.end_point, name="wall"))


def test_repr_is_short_and_says_what_the_result_holds(written, failed) -> None:
    result, _ = written
    text = repr(result)
    assert text.count("\n") < 12 and "array(" not in text and "object at" not in text
    for part in (
        "status: ok",
        "201 samples, t = 0 .. 0.2 s",
        "tip [x, y] m",
        "kinetic",
        "A [Fx, Fy] N",
    ):
        assert part in text, text
    html = result._repr_html_()
    assert html.startswith("<div>") and "tip_deflection [u1, u2] m" in html
    assert "FAILED at t = " in repr(failed) and "Newton did not converge" in repr(failed)
    assert "color:#b00020" in failed._repr_html_()


def test_new_arrays_appear_without_code_changes(written) -> None:
    """An array a future feature adds (here energy_dissipated and whirl_speeds) shows up
    with its unit in repr, arrays and the quantities, and round-trips through the files."""
    result, _ = written
    extra = type(result)(**{**result.__dict__, "stored_fields": None})
    extra.energy = {**result.energy, "dissipated": np.linspace(0, 1, len(result.time))}
    extra.extra = {**result.extra, "whirl_speeds": np.array([2.5, 7.1])}
    assert "dissipated" in repr(extra) and "whirl_speeds (2,)" in repr(extra)
    quantities = extra.quantities()
    assert quantities["energy_dissipated"].unit == "J"
    assert quantities["whirl_speeds"].dims == ("whirl_speeds_0",)
    back = type(result).from_arrays(extra.arrays(), extra.metadata())
    np.testing.assert_array_equal(back.energy["dissipated"], extra.energy["dissipated"])
    np.testing.assert_array_equal(back.extra["whirl_speeds"], [2.5, 7.1])


def test_unknown_arrays_get_generic_dimensions() -> None:
    q = describe("strange", np.zeros((5, 3)), samples=5)
    assert q.dims == ("sample", "strange_1") and q.unit == ""


@needs["pandas"]
def test_to_dataframe_has_labelled_columns_with_units(written) -> None:
    result, _ = written
    frame = result.to_dataframe()
    assert frame.index.name == "t" and len(frame) == len(result.time)
    np.testing.assert_array_equal(frame["tip.y"], result.probes["tip"][:, 1])
    np.testing.assert_array_equal(frame["reaction.A.Fy"], result.reactions["A"][:, 1])
    units = frame.attrs["units"]
    assert units["tip.x"] == "m" and units["energy.total"] == "J" and units["reaction.A.Fx"] == "N"
    table = result.fields_dataframe()
    assert list(table.columns[:3]) == ["sample", "beam", "arc_length [m]"]
    assert "bending_moment [N m]" in table.columns and len(table) == len(result.time) * 8


@needs["xarray"]
def test_to_xarray_has_time_and_component_dims_with_units(written) -> None:
    result, _ = written
    data = result.to_xarray()
    tip = data["probe_tip"]
    assert tip.dims == ("time", "probe_tip_component") and tip.attrs["units"] == "m"
    assert list(tip["probe_tip_component"].values) == ["x", "y"]
    np.testing.assert_array_equal(data["time"], result.time)
    moment = data["gauss_bending_moment"]
    assert moment.dims == ("time", "gauss") and moment.attrs["units"] == "N m"
    np.testing.assert_array_equal(data["gauss_arc_length"], result.fields.gauss_arc_length)
    assert data["reaction_A"].attrs["component_units"] == ["N", "N"]


@needs["meshio"]
def test_vtk_series_reads_back_with_the_same_points_and_fields(written) -> None:
    import meshio

    from ancf_runtime.core.geometry import centre_lines
    from ancf_runtime.core.vtk import read_series

    result, out = written
    frames = read_series(out / "vtk" / "result.pvd")
    assert len(frames) == len(result.time)
    np.testing.assert_array_equal([t for t, _ in frames], result.time)
    for k in (0, len(frames) // 2, len(frames) - 1):
        mesh = meshio.read(frames[k][1])
        line = centre_lines(result.system, result.q[k])[0][0]
        np.testing.assert_allclose(mesh.points[:, :2], line, rtol=0, atol=1e-15)
        assert mesh.cells[0].type == "line" and len(mesh.cells[0].data) == len(line) - 1
        nodes = mesh.point_data["arc_length"].ravel()[::8]  # every element's first point
        np.testing.assert_allclose(nodes, result.fields.nodal_arc_length)
        for name in ("bending_moment", "normal_force"):
            np.testing.assert_allclose(
                mesh.point_data[name].ravel()[::8], result.fields.nodal[name][k], rtol=1e-12
            )
        assert mesh.field_data["TimeValue"].ravel()[0] == result.time[k]
        velocity = mesh.point_data["velocity"]
        assert velocity.shape == (len(line), 3) and np.all(velocity[:, 2] == 0.0)


@needs["matplotlib"]
def test_every_figure_of_a_failed_run_says_failed(failed) -> None:
    t = f"{failed.reached:.4g}"
    figures = [failed.plot_probes(), failed.plot_energy(), failed.plot_shapes()]
    for figure in figures:
        texts = [figure.get_suptitle(), *(a.get_title() for a in figure.axes)]
        assert any(f"FAILED at t = {t} s" in text for text in texts), texts


@needs["matplotlib"]
def test_energy_figure_puts_the_elastic_energies_on_their_own_axis(written) -> None:
    result, _ = written
    top, middle, bottom = result.plot_energy().axes
    assert {line.get_label() for line in top.lines} >= {"kinetic", "gravity", "total"}
    assert {line.get_label() for line in middle.lines} == {"axial strain", "bending strain"}
    assert middle.get_ylabel() == "elastic energy [J]" and bottom.get_xlabel() == "t [s]"


@needs["matplotlib"]
def test_shapes_are_magnified_and_coloured_with_joints_and_names(written) -> None:
    result, _ = written
    plain, magnified = result.plot_shapes(), result.plot_shapes(scale=50.0, color_by="M")
    axes = magnified.axes[0]
    assert "deformation ×50" in axes.get_title()
    assert magnified.axes[1].get_ylabel() == "M = bending moment [N m]"  # the colour bar
    assert "arm" in [t.get_text() for t in axes.texts]
    assert "pin" in [line.get_label() for line in axes.lines]
    # the pin stays at the origin; the magnified tip moves away from the computed one
    computed = plain.axes[0].lines[len(plain.axes[0].lines) // 2]
    assert computed.get_xydata().shape[1] == 2
    segments = axes.collections[-1].get_segments()
    tip = result.probes["tip"][-1]
    assert np.hypot(*(segments[-1][-1] - tip)) > 1e-3


@needs["matplotlib"]
def test_mode_figure_labels_its_axes_and_states_the_normalization() -> None:
    result = run_scene(SCENES / "cantilever_modes.toml", ["solver.modes=2"])
    figure = result.plot_modes()
    assert "mass-normalized" in figure.get_suptitle()
    axes = [a for a in figure.axes if a.get_visible() and a.get_title()]
    assert [a.get_xlabel() for a in axes] == ["x [m]", "x [m]"]
    assert axes[0].get_title().startswith("mode 1: 8.9")


@needs["matplotlib"]
def test_animation_writes_a_gif_and_html_and_says_its_speed(written, tmp_path) -> None:
    from PIL import Image

    result, _ = written
    path = result.animate(tmp_path / "a.gif", frames=11, fps=10)
    with Image.open(path) as image:
        assert image.n_frames == 11 and image.info["duration"] == 100
    html = result.animate(frames=3)
    text = html if isinstance(html, str) else html.data
    assert "<script" in text
    from ancf_runtime.core.animation import frames_of

    assert frames_of(result, 11, 1.0, None, 10).speed == "0.2x real time at 10 frames/s"
    with pytest.raises(ValueError, match=r"\.gif, \.mp4 or \.html"):
        result.animate(tmp_path / "a.avi")


def test_run_scene_returns_failed_results_with_a_warning(failed) -> None:
    assert failed.status == "failed" and 0 < failed.reached < 1
    with warnings.catch_warnings():
        warnings.simplefilter("error", RunFailedWarning)
        run_scene(SCENES / "berzeri_pendulum.toml", ["solver.end_time=0.01"])  # ok: no warning


def test_without_stored_fields_load_result_computes_them(tmp_path) -> None:
    overrides = ["solver.end_time=0.02", "output.fields=false"]
    result = run_scene(SCENES / "paper_pendulum.toml", overrides, out=tmp_path, vtk=True)
    with np.load(tmp_path / "result.npz") as data:
        assert not any(name.startswith(("gauss_", "nodal_")) for name in data.files)
    info = json.loads((tmp_path / "summary.json").read_text())
    assert "gauss_bending_moment" not in info["result"]["arrays"]
    loaded = load_result(tmp_path)
    np.testing.assert_allclose(
        loaded.fields.gauss["normal_force"], result.fields.gauss["normal_force"]
    )
    assert len(list((tmp_path / "vtk").glob("result_*.vtu"))) == 21
    run_scene(SCENES / "paper_pendulum.toml", overrides, out=tmp_path)  # no VTK this time
    assert not list((tmp_path / "vtk").glob("result*"))  # the earlier series is gone


def test_load_result_says_what_is_missing(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match=r"no summary\.json"):
        load_result(tmp_path)
    (tmp_path / "summary.json").write_text(json.dumps({"status": "failed", "message": "boom"}))
    with pytest.raises(FileNotFoundError, match=r"no result\.npz .*boom"):
        load_result(tmp_path)
