"""aerolink.sweep: a 16-point study gives the same rows, point by point, on the local process
pool and on a local Ray instance (num_cpus=2); a worker killed with SIGKILL (local and Ray)
loses no point; a driver killed mid-study leaves a readable Parquet file of the points done,
and a resumed study runs only the missing points (calls counted with marker files); failing
points are retried, then reported; bad studies and bad study files raise / exit 2 naming the
key, with nothing written.

The point functions live here at module level: the local workers (spawn) and the Ray workers
import this module by name (the sweep hands its sys.path to a local Ray instance).
"""

import math
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import uuid

import numpy as np
import pytest

from aerolink import dragon, sim, sweep

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

GRID = {"a": [0.0, 1.0, 2.0, 3.0], "b": [-1.0, 1.0]}  # x samples=2 -> 16 points


def _mark(marker_dir, kind, a, b):
    if marker_dir:
        path = pathlib.Path(marker_dir) / kind
        path.mkdir(parents=True, exist_ok=True)
        (path / f"{a}_{b}_{uuid.uuid4().hex}").touch()


def point(a, b, seed, marker_dir="", kill_at=None, kill="worker"):
    """A cheap point: the quad's allocation of a wrench made of (a, b) and seeded noise.

    Every call leaves a marker in marker_dir/calls. With kill_at == [a, b] the first call
    (marker_dir/killed absent) SIGKILLs its worker (kill="worker") or the driver ("driver")."""
    if kill_at is not None and [a, b] == list(kill_at):
        flag = pathlib.Path(marker_dir) / f"killed-{kill}"
        if not flag.exists():
            flag.touch()
            os.kill(os.getpid() if kill == "worker" else os.getppid(), signal.SIGKILL)
    _mark(marker_dir, "calls", a, b)
    noise = np.random.default_rng(seed).normal(size=3)
    r = sweep.allocate(fz=62.0 + 2.0 * a + noise[0], tx=0.2 * b, ty=0.05 * noise[1], tz=0.05 * noise[2])
    return {"max_thrust": r["max_thrust"], "lambda": r["lambda"], "status": r["status"], "noise0": float(noise[0])}


def hanging(a, marker_dir):
    """Hangs (60 s) on the first call with a == 2, then returns a."""
    flag = pathlib.Path(marker_dir) / "hung"
    if a == 2 and not flag.exists():
        flag.touch()
        import time

        time.sleep(60)
    _mark(marker_dir, "calls", a, 0)
    return float(a)


def failing(a, marker_dir):
    """Fails on every call when a == 1 (marker per call)."""
    _mark(marker_dir, "calls", a, 0)
    if a == 1:
        raise RuntimeError("point a=1 always fails")
    return a * 2.0


def study(tmp, **fixed):
    return sweep.Study(point, grid=GRID, samples=2, fixed={"marker_dir": str(tmp), **fixed}, seed=7)


def calls(tmp):
    d = pathlib.Path(tmp) / "calls"
    return sorted(p.name.rsplit("_", 1)[0] for p in d.iterdir()) if d.exists() else []


def strip(rows):
    """Rows without the test-only parameters (marker_dir, kill_at, kill), for comparisons."""
    return [{k: v for k, v in r.items() if k not in ("marker_dir", "kill_at", "kill")} for r in rows]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("reference")
    return sweep.run(study(tmp), workers=2, out=tmp / "ref.parquet", progress=False)


def test_points_are_seeded_by_the_study_seed_and_their_index(tmp_path):
    pts = study(tmp_path).points()
    assert len(pts) == 16 and [p.index for p in pts] == list(range(16))
    seeds = [p.params["seed"] for p in pts]
    assert len(set(seeds)) == 16  # every point its own seed, also the two samples of a grid point
    expected = int(np.random.SeedSequence(7, spawn_key=(5, 1)).generate_state(1, np.uint32)[0])
    assert seeds[5] == expected
    assert pts[5].params["a"] == 1.0 and pts[5].params["b"] == -1.0  # index 5 = combo 2, sample 1
    assert [p.params for p in study(tmp_path).points()] == [p.params for p in pts]
    other = sweep.Study(point, grid=GRID, samples=2, fixed={"marker_dir": str(tmp_path)}, seed=8).points()
    assert other[5].params["seed"] != seeds[5]
    mc = sweep.Study(point, grid={"b": [1.0]}, sample={"a": sweep.Uniform(0.2, 1.2)}, samples=8, seed=3).points()
    a = [p.params["a"] for p in mc]
    assert all(0.2 <= x < 1.2 for x in a) and len(set(a)) == 8
    assert a == [p.params["a"] for p in sweep.Study(point, grid={"b": [1.0]}, sample={"a": sweep.Uniform(0.2, 1.2)}, samples=8, seed=3).points()]


def test_local_run_writes_every_point_once(reference, tmp_path):
    assert len(reference) == 16 and reference.ran == 16 and reference.skipped == 0
    assert [r["index"] for r in reference.rows] == list(range(16))
    assert all(r["status"] in ("converged", "saturated") and r["attempts"] == 1 for r in reference.rows)
    table = pq.read_table(reference.path)
    assert table.num_rows == 16
    assert strip(table.to_pylist()) == strip(reference.rows)
    # Results depend on the seed: the two samples of each grid point differ.
    thrust = reference.column("max_thrust")
    assert np.all(np.isfinite(thrust)) and np.all(thrust[0::2] != thrust[1::2])


def test_a_killed_local_worker_loses_no_point(reference, tmp_path):
    r = sweep.run(study(tmp_path, kill_at=[2.0, 1.0]), workers=2, out=tmp_path / "k.parquet", progress=False)
    assert (tmp_path / "killed-worker").exists()  # the kill happened
    assert len(r) == 16 and r.retried >= 1
    killed = [row["attempts"] for row in r.rows if row["a"] == 2.0 and row["b"] == 1.0]
    # The grid point's two samples: the killed one ran twice; its sibling once, or twice when it
    # was in flight in the worker pool the kill broke (a race of the scheduling, seen in CI).
    assert len(killed) == 2 and 2 in killed and set(killed) <= {1, 2}
    assert strip(r.results()) == strip(reference.results())
    assert pq.read_table(tmp_path / "k.parquet").num_rows == 16


@pytest.fixture(scope="module")
def ray_instance():
    ray = pytest.importorskip("ray")
    sweep.init_ray(workers=2)
    assert ray.cluster_resources().get("CPU") == 2.0
    yield ray
    ray.shutdown()


def test_ray_gives_the_local_results_point_by_point(reference, ray_instance, tmp_path):
    r = sweep.run(study(tmp_path), backend="ray", out=tmp_path / "ray.parquet", progress=False)
    assert r.backend == "ray" and r.workers == 2
    assert all(row["worker"].startswith("ray:") for row in r.rows)
    assert strip(r.results()) == strip(reference.results())
    assert strip(pq.read_table(tmp_path / "ray.parquet").to_pylist())[3]["max_thrust"] == reference.rows[3]["max_thrust"]


def test_a_killed_ray_worker_loses_no_point(reference, ray_instance, tmp_path):
    r = sweep.run(study(tmp_path, kill_at=[1.0, -1.0]), backend="ray", out=tmp_path / "k.parquet", progress=False)
    assert (tmp_path / "killed-worker").exists()
    assert len(r) == 16 and r.retried >= 1
    assert strip(r.results()) == strip(reference.results())


def test_resume_runs_only_the_missing_points(reference, tmp_path):
    out = tmp_path / "partial.parquet"
    s = study(tmp_path)
    full = sweep.run(s, workers=2, out=out, progress=False)
    assert len(calls(tmp_path)) == 16
    table = pq.read_table(out)
    keep = [i for i in range(16) if i % 3 != 0]  # drop 6 rows: 0, 3, 6, 9, 12, 15
    pq.write_table(table.take(keep).replace_schema_metadata(table.schema.metadata), out)
    before = len(calls(tmp_path))
    resumed = sweep.run(s, workers=2, out=out, progress=False)
    assert resumed.skipped == 10 and resumed.ran == 6
    assert len(calls(tmp_path)) - before == 6
    assert strip(resumed.results()) == strip(full.results()) == strip(reference.results())
    assert pq.read_table(out).num_rows == 16
    again = sweep.run(s, workers=2, out=out, progress=False)
    assert again.ran == 0 and len(calls(tmp_path)) - before == 6


def test_a_killed_driver_leaves_a_readable_file_and_the_rest_resumes(reference, tmp_path):
    out = tmp_path / "interrupted.parquet"
    script = textwrap.dedent(
        f"""
        import sys
        sys.path.insert(0, {str(pathlib.Path(__file__).parent)!r})
        import test_sweep
        from aerolink import sweep
        if __name__ == "__main__":
            s = test_sweep.study({str(tmp_path)!r}, kill_at=[3.0, -1.0], kill="driver")
            sweep.run(s, workers=2, out={str(out)!r}, flush_interval=0.0, progress=False)
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    done = pq.read_table(out).to_pylist()  # a complete Parquet file
    assert 1 <= len(done) < 16
    ref = {r["index"]: r for r in strip(reference.results())}
    assert all(row == ref[row["index"]] for row in strip(sweep.Results(done).results()))
    before = len(calls(tmp_path))
    resumed = sweep.run(study(tmp_path, kill_at=[3.0, -1.0], kill="driver"), workers=2, out=out, progress=False)
    assert resumed.skipped == len(done) and resumed.ran == 16 - len(done)
    assert len(calls(tmp_path)) - before == 16 - len(done)
    assert strip(resumed.results()) == strip(reference.results())


def test_failing_points_are_retried_then_reported_and_the_rest_kept(tmp_path):
    s = sweep.Study(failing, grid={"a": [0, 1, 2]}, fixed={"marker_dir": str(tmp_path)})
    out = tmp_path / "f.parquet"
    with pytest.raises(sweep.SweepError) as e:
        sweep.run(s, workers=2, out=out, retries=2, progress=False)
    assert list(e.value.failed) == [1] and "always fails" in e.value.failed[1]
    assert calls(tmp_path).count("1_0") == 3  # 1 + 2 retries
    table = pq.read_table(out).to_pylist()
    assert [r["index"] for r in table] == [0, 2] and [r["value"] for r in table] == [0.0, 4.0]


def test_a_hanging_point_is_stopped_at_the_timeout_and_retried(tmp_path):
    import time

    s = sweep.Study(hanging, grid={"a": [0, 1, 2, 3]}, fixed={"marker_dir": str(tmp_path)})
    started = time.monotonic()
    r = sweep.run(s, workers=2, timeout=1.5, progress=False)
    assert time.monotonic() - started < 20  # not the 60 s of the hang
    assert (tmp_path / "hung").exists() and r.retried == 1
    assert [row["value"] for row in r.rows] == [0.0, 1.0, 2.0, 3.0]
    assert [row["attempts"] for row in r.rows] == [1, 1, 2, 1]


def test_a_hanging_ray_task_is_cancelled_at_the_timeout_and_retried(ray_instance, tmp_path):
    import time

    s = sweep.Study(hanging, grid={"a": [0, 1, 2, 3]}, fixed={"marker_dir": str(tmp_path)})
    started = time.monotonic()
    r = sweep.run(s, backend="ray", timeout=1.5, progress=False)
    assert time.monotonic() - started < 30
    assert (tmp_path / "hung").exists() and r.retried == 1
    assert [row["value"] for row in r.rows] == [0.0, 1.0, 2.0, 3.0]


@pytest.mark.parametrize(
    "kwargs, key",
    [
        ({"function": sweep.allocate, "grid": {"fq": [1.0]}}, "fq"),  # a parameter it does not take
        ({"function": sweep.allocate, "grid": {"fz": []}}, "fz"),  # empty range
        ({"function": sweep.allocate, "grid": {"fz": [60.0, math.nan]}}, "fz"),  # NaN
        ({"function": sweep.allocate, "fixed": {"tx": float("nan")}}, "tx"),
        ({"function": sweep.allocate, "sample": {"tx": sweep.Uniform(1.0, 1.0)}}, "tx"),
        ({"function": sweep.allocate, "sample": {"ty": sweep.Normal(0.0, math.nan)}}, "ty"),
        ({"function": sweep.oscillation, "grid": {"omega_n": [10.0]}}, "zeta"),  # missing
        ({"function": "no-such-study"}, "function"),
        ({"function": sweep.allocate, "grid": {"fz": [60.0]}, "fixed": {"fz": 1.0}}, "fz"),  # twice
        ({"function": sweep.allocate, "samples": 0}, "samples"),
        ({"function": "flight", "grid": {"scenario": ["hover", "hovering"]}}, "scenario"),  # unknown scenario
        ({"function": "grasp", "fixed": {"scenario": "push-plate-side"}}, "scenario"),
        ({"function": "oscillation", "fixed": {"omega_n": 25.0, "zeta": 0.7}, "sample": {"controller": sweep.Choice(("pid",))}}, "controller"),
        # Values the oscillation built-in refuses, before anything runs (issue 16: the I_phi axis).
        ({"function": "oscillation", "fixed": {"omega_n": 25.0, "zeta": 0.7}, "grid": {"roll_inertia": [0.01, -1.0]}}, "roll_inertia"),
        ({"function": "oscillation", "fixed": {"omega_n": 25.0, "zeta": 0.7, "roll_inertia": 5e-4}}, "roll_inertia"),
        ({"function": "oscillation", "fixed": {"omega_n": 25.0, "zeta": 0.7, "roll_inertia": 2.0}}, "roll_inertia"),
        ({"function": "oscillation", "fixed": {"omega_n": 25.0, "zeta": 0.7}, "sample": {"roll_inertia": sweep.Uniform(0.0, 0.01)}}, "roll_inertia"),
        ({"function": "oscillation", "fixed": {"omega_n": 25.0, "zeta": 0.7}, "sample": {"roll_inertia": sweep.Normal(-1.0, 0.1)}}, "roll_inertia"),  # checked as drawn
        ({"function": "oscillation", "fixed": {"omega_n": 0.0, "zeta": 0.7}}, "omega_n"),
        ({"function": "oscillation", "fixed": {"omega_n": 25.0, "zeta": -0.1}}, "zeta"),
        ({"function": "oscillation", "fixed": {"omega_n": 25.0, "zeta": 0.7, "physics_dt": 0.1}}, "physics_dt"),
        # The other simulation built-ins' values, also before anything runs.
        ({"function": "grasp", "grid": {"object_mass": [0.5, 7.0]}}, "object_mass"),
        ({"function": "grasp", "sample": {"object_mass": sweep.Uniform(-0.5, 0.5)}}, "object_mass"),
        ({"function": "grasp", "fixed": {"duration": 0.0}}, "duration"),
        ({"function": "manipulation", "fixed": {"duration": -1.0}}, "duration"),
        ({"function": "flight", "fixed": {"servo_kp": 0.0}}, "servo_kp"),
        ({"function": "flight", "grid": {"duration": [1.0, math.inf]}}, "duration"),
    ],
)
def test_bad_studies_raise_naming_the_key_and_write_nothing(kwargs, key, tmp_path):
    out = tmp_path / "bad.parquet"
    with pytest.raises(sweep.StudyError) as e:
        sweep.run(sweep.Study(**kwargs), out=out, progress=False)
    assert isinstance(e.value, ValueError) and e.value.key == key and str(e.value).startswith(key)
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_resume_refuses_the_file_of_another_study(reference, tmp_path):
    other = tmp_path / "other.parquet"
    other.write_bytes(pathlib.Path(reference.path).read_bytes())
    marker_dir = reference.rows[0]["marker_dir"]
    changed = sweep.Study(point, grid=GRID, samples=2, fixed={"marker_dir": marker_dir}, seed=8)
    with pytest.raises(sweep.StudyError) as e:
        sweep.run(changed, out=other, progress=False)
    assert e.value.key == "out" and "row 0 has seed = " in str(e.value)
    assert other.read_bytes() == pathlib.Path(reference.path).read_bytes()
    assert len(calls(marker_dir)) == 16  # the reference's calls, none more


def test_the_ray_backend_without_ray_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    with pytest.raises(ImportError, match=r"pip install '\./crates/py\[ray\]'"):
        sweep.run(sweep.Study(sweep.allocate), backend="ray", progress=False)


def test_the_module_and_the_local_pool_work_without_ray_and_pyarrow(tmp_path):
    script = textwrap.dedent(
        f"""
        import sys
        sys.modules["ray"] = None        # import ray / pyarrow -> ImportError
        sys.modules["pyarrow"] = None
        from aerolink import sweep
        if __name__ == "__main__":
            r = sweep.run(sweep.Study("allocate", grid={{"fz": [60.0, 70.0]}}), workers=1, progress=False)
            print(len(r), r.rows[1]["status"])
            try:
                sweep.run(sweep.Study("allocate"), workers=1, out={str(tmp_path / "x.parquet")!r}, progress=False)
            except ImportError as e:
                print("ImportError:", e)
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0] in ("2 converged", "2 saturated")
    assert lines[1].startswith("ImportError: writing results (out=...) needs pyarrow: pip install")
    assert not (tmp_path / "x.parquet").exists()


GOOD_TOML = """
function = "allocate"
seed = 1
[fixed]
tx = 0.1
[grid]
fz = { start = 60.0, stop = 70.0, num = 3 }
method = ["two-stage", "conventional"]
"""


@pytest.mark.parametrize(
    "text, key",
    [
        ('function = "nope"\n', "function"),  # unknown scenario
        ('function = "flight"\n[grid]\nscenario = ["hover", "nope"]\n', "scenario"),
        ('function = "allocate"\n[grid]\nfz = { start = 60.0, stop = 70.0, num = 0 }\n', "fz.num"),
        ('function = "allocate"\n[grid]\nfz = { start = 70.0, stop = 60.0, step = 1.0 }\n', "fz"),
        ('function = "allocate"\n[grid]\nfz = [60.0, nan]\n', "fz"),
        ('function = "allocate"\n[grid]\nservo_kp = [1.0]\n', "servo_kp"),  # not a parameter of allocate
        ('function = "allocate"\ngrids = {}\n', "grids"),  # unknown study key
        ('function = "allocate"\n[sample]\ntx = { gaussian = [0, 1] }\n', "tx.gaussian"),
        ('function = "allocate"\n[grid\n', "file"),  # not TOML
        ('function = "oscillation"\n[fixed]\nomega_n = 25.0\nzeta = 0.7\n[grid]\nroll_inertia = [0.01, 0.0]\n', "roll_inertia"),
        ('function = "oscillation"\n[fixed]\nomega_n = 25.0\nzeta = 0.7\nroll_inertia = "heavy"\n', "roll_inertia"),
    ],
)
def test_bad_study_files_exit_2_naming_the_key(text, key, tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert sweep.main([str(path), "--out", str(tmp_path / "r.parquet"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f": {key}: " in err
    assert not (tmp_path / "r.parquet").exists()


def test_the_entry_point_runs_a_study_file_and_exits_2_on_a_bad_one(tmp_path):
    good = tmp_path / "good.toml"
    good.write_text(GOOD_TOML)
    out = tmp_path / "good.parquet"
    cmd = [sys.executable, "-m", "aerolink.sweep", str(good), "--workers", "2", "--out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "6/6 points" in proc.stderr
    rows = pq.read_table(out).to_pylist()
    assert [(r["fz"], r["method"]) for r in rows] == [(f, m) for f in (60.0, 65.0, 70.0) for m in ("two-stage", "conventional")]
    assert all(r["tx"] == 0.1 and r["residual"] < 1e-6 for r in rows)
    bad = tmp_path / "bad.toml"
    bad.write_text(GOOD_TOML.replace("tx = 0.1", "tx = nan"))
    proc = subprocess.run(cmd[:3] + [str(bad), "--out", str(tmp_path / "bad.parquet")], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "tx: must be finite" in proc.stderr
    assert not (tmp_path / "bad.parquet").exists()


def _aerolink_binary():
    """The `aerolink` binary `cargo test` built (the test command runs it before pytest)."""
    root = pathlib.Path(__file__).resolve().parents[3]
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", root / "target"))
    binary = target / "debug" / "aerolink"
    assert binary.is_file(), f"no {binary}: build it first (cargo build --bin aerolink, or cargo test)"
    return binary


def test_the_cli_sweep_hands_over_to_the_entry_point(tmp_path):
    # `aerolink sweep STUDY.toml` runs the same study through this interpreter's package, with
    # its exit codes: 0 and the rows; 2 naming the key for a bad file; 2 for its own options.
    binary = _aerolink_binary()
    env = dict(os.environ, AEROLINK_PYTHON=sys.executable)
    good = tmp_path / "good.toml"
    good.write_text(GOOD_TOML)
    out = tmp_path / "cli.parquet"
    proc = subprocess.run([str(binary), "sweep", str(good), "--workers", "2", "--out", str(out)],
                          capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr
    rows = pq.read_table(out).to_pylist()
    assert len(rows) == 6 and all(r["residual"] < 1e-6 for r in rows)
    # A rerun resumes: nothing left to run, the file keeps its 6 rows.
    proc = subprocess.run([str(binary), "sweep", str(good), "--out", str(out)],
                          capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr
    assert len(pq.read_table(out).to_pylist()) == 6
    bad = tmp_path / "bad.toml"
    bad.write_text(GOOD_TOML.replace("tx = 0.1", "tx = nan"))
    proc = subprocess.run([str(binary), "sweep", str(bad), "--out", str(tmp_path / "bad.parquet")],
                          capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 2 and "tx: must be finite" in proc.stderr
    assert not (tmp_path / "bad.parquet").exists()
    # The oscillation study's I_phi key: a value below the quad's smallest exits 2 naming it.
    heavy = tmp_path / "heavy.toml"
    heavy.write_text('function = "oscillation"\n[fixed]\nomega_n = 25.0\nzeta = 0.7\n[grid]\nroll_inertia = [0.0057, 1e-4]\n')
    proc = subprocess.run([str(binary), "sweep", str(heavy), "--out", str(tmp_path / "heavy.parquet")],
                          capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 2 and ": roll_inertia: must be a gimbal roll inertia in" in proc.stderr, proc.stderr
    assert not (tmp_path / "heavy.parquet").exists()
    for args, message in [
        ([str(tmp_path / "missing.toml")], "STUDY: no study file"),
        ([str(good), "--workers", "0"], "--workers"),
        ([str(good), "--address", "x:1"], "--address: only with --backend ray"),
        ([str(good), "--python", str(tmp_path / "no-python")], "--python"),
    ]:
        proc = subprocess.run([str(binary), "sweep", *args], capture_output=True, text=True, timeout=60, env=env)
        assert proc.returncode == 2 and message in proc.stderr, (args, proc.returncode, proc.stderr)


def test_the_oscillation_builtin_reports_a_divergence_without_metrics():
    # A fast, lightly damped conventional servo diverges before the simulator's metric window:
    # the verdict is "D" and the windowed figures are None (not 0), as the summary reports them.
    row = sweep.oscillation(omega_n=94.0, zeta=0.02, controller="conventional", duration=3.0, seed=0)
    assert row["verdict"] == "D" and row["diverged"] and row["diverged_at"] < 1.0
    assert row["gyro_power_above_1hz"] is None and row["rms_e_R"] is None
    steady = sweep.oscillation(omega_n=94.0, zeta=0.7, controller="conventional", duration=3.0, seed=0)
    assert steady["verdict"] == "." and steady["gyro_power_above_1hz"] > 0.0
    assert steady["simulated_roll_inertia"] == pytest.approx(sim.roll_inertia_range()[2], rel=1e-12)


def test_the_oscillation_builtin_takes_the_roll_inertia_and_the_analysis_boundary_moves_with_it():
    # The same well-damped conventional servo (94 rad/s, zeta 0.7): stable at the quad's own
    # I_phi (5.68e-3), diverged at 10 x (0.0568) within a second at a converged 0.1 ms step
    # (docs/src/sweep.md). The analysis moves its boundary with I_phi, from below 0.06 to
    # 0.3-0.35, but still calls zeta 0.7 stable there: one of the cells it misses.
    own = sim.roll_inertia_range()[2]
    heavy = sweep.oscillation(omega_n=94.0, zeta=0.7, controller="conventional", duration=3.0, roll_inertia=10 * own, physics_dt=1e-4)
    assert heavy["simulated_roll_inertia"] == pytest.approx(10 * own, rel=1e-12)
    assert heavy["verdict"] == "D" and heavy["diverged_at"] < 1.0
    robot = dragon.Robot.quad()
    q, attitude = dragon.normal_form(), dragon.fig6c_attitude()
    for i_phi, (low, high) in [(own, (0.0, 0.06)), (10 * own, (0.3, 0.35))]:
        a = robot.servo_region(q, [94.0], i_phi, attitude)
        assert low <= a["eq38"][0] <= high and low <= a["d_conv"][0] <= high, a
