"""hexflow.improve(): the same points and report as the CLI, bit for bit; progress; the GIL."""

import json
import threading
import time

import numpy as np
import pytest

import hexflow
from conftest import run_cli

MESH = "pave2.e.vtk"  # 2,704 hexes, 4 inverted, 1 degenerate (Mesquite tangled mesh)


@pytest.mark.parametrize("mode,flags,kwargs", [
    ("combined", [], {}),
    ("combined", ["--free-boundary", "--denoise", "--tangent-steps", "5"],
     {"free_boundary": True, "denoise": True, "tangent_steps": 5}),
    ("flow", ["--no-tangent", "--interior-steps", "7"], {"no_tangent": True, "interior_steps": 7}),
    ("optimize", ["--min-scaled-jacobian", "0.3", "--max-condition", "5", "--fixed-boundary"],
     {"min_scaled_jacobian": 0.3, "max_condition": 5.0, "fixed_boundary": True}),
])
def test_improve_points_equal_the_cli_output_bit_for_bit(data, tmp_path, mode, flags, kwargs):
    # The arrays carry no point field `fixed`, which the CLI would honour: the CLI runs on the
    # same points and hexes without fields.
    plain = tmp_path / MESH
    hexflow.write(plain, hexflow.read(data / MESH), fields=False)
    out = tmp_path / "out.vtu"
    report_file = tmp_path / "report.json"
    run_cli("improve", plain, out, "--mode", mode, "--quiet", "--binary",
            "--report", report_file, *flags)
    cli = hexflow.read(out)
    cli_report = json.loads(report_file.read_text())
    mesh = hexflow.read(data / MESH)
    before = mesh.points.copy()
    points, report = hexflow.improve(mesh.points, mesh.cells, mode=mode, **kwargs)
    assert np.array_equal(mesh.points, before)  # the input is not modified
    assert points.shape == before.shape and points.dtype == np.float64
    assert np.array_equal(points, cli.points)
    assert not np.array_equal(points, before)
    d = report.to_dict()
    assert d["quality_after"] == cli_report["quality_after"]
    assert d["quality_before"] == cli_report["quality_before"]
    assert d.get("selected") == cli_report.get("selected")
    for key, value in cli_report["options"].items():
        if key in d["options"]:
            assert d["options"][key] == value, key
    assert report.after.inverted <= report.before.inverted == 4


def test_progress_callback_sees_every_stage_and_its_exception_stops_the_run(data):
    mesh = hexflow.read(data / MESH)
    seen = []
    # Boundary held: the run is shorter (a quarter of the time on pave2.e), its stages the same.
    hexflow.improve(mesh.points, mesh.cells, fixed_boundary=True,
                    progress=lambda *a: seen.append(a))
    stages = {s for s, _, _ in seen}
    assert {"flow", "optimize", "smart"} <= stages
    assert all(isinstance(step, int) and isinstance(total, int) for _, step, total in seen)

    class Stop(Exception):
        pass

    def stop(stage, step, total):
        if stage == "optimize":
            raise Stop("stopped at " + stage)

    with pytest.raises(Stop, match="stopped at optimize"):
        hexflow.improve(mesh.points, mesh.cells, fixed_boundary=True, progress=stop)


def test_the_gil_is_released_so_another_thread_runs_100_times_during_improve(data):
    mesh = hexflow.read(data / MESH)
    done = threading.Event()
    result = {}

    def work():
        result["out"] = hexflow.improve(mesh.points, mesh.cells, fixed_boundary=True)
        done.set()

    ticks = 0
    t = threading.Thread(target=work)
    start = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    elapsed = time.perf_counter() - start
    assert elapsed > 0.3  # the run is long enough for the count to mean something
    assert ticks >= 100, (ticks, elapsed)
    assert result["out"][1].after.inverted == 0
