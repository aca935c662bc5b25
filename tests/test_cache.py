"""The disk cache of continuum solutions: a hit gives the solve's numbers, a scaled load or another
modulus reuses the stored solution exactly as a new solve would give it, anything that shapes the
part misses, a damaged or half-written entry is a miss, two processes writing at once leave a
whole entry, and --no-cache neither reads nor writes."""

import os
import pickle
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from linkfinger.fea.continuum import IsotropicMaterial, solve_plane_stress
from linkfinger.pipeline import cache
from linkfinger.pipeline.config.loader import load_config
from linkfinger.pipeline.continuum import plane
from linkfinger.pipeline.continuum.loads import PartLoads, PointLoad, frame_state, part_material

POSE = (40.0, 39.5)
H = 2.0  # mm: a coarse plane model keeps the test quick


@pytest.fixture
def own_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.DIR_ENV, str(tmp_path / "cache"))
    monkeypatch.delenv(cache.OFF_ENV, raising=False)
    return tmp_path / "cache"


@pytest.fixture(scope="module")
def proximal():
    config = load_config()
    _, _, loads = frame_state(config, POSE)
    return config, plane.plane_geometry(config.design, "proximal"), loads["proximal"]


def _direct(config, geometry, loads, material):
    """The plane model solved with fea alone, no cache in the path: the independent reference."""
    return solve_plane_stress(plane.mesh_part(geometry, H), material, geometry.thickness,
                              plane.part_supports(geometry, config.design), plane.part_model_loads(geometry, loads))


def _entries(folder):
    return sorted(p for p in folder.rglob("*.pickle") if not p.name.startswith(".tmp-"))


def _close(a, b, rtol=1e-7):  # the stored pattern is rounded to 9 digits (solutions.DIGITS)
    return np.allclose(a, b, rtol=0.0, atol=rtol * float(np.abs(b).max()))


def test_a_hit_gives_the_direct_solution(own_cache, proximal):
    config, geometry, loads = proximal
    material = part_material(config)
    first = plane.solve_part(config.design, geometry, loads, material, H)
    assert first.solver_info["cache"] == "miss" and len(_entries(own_cache)) == 1
    second = plane.solve_part(config.design, geometry, loads, material, H)
    assert second.solver_info["cache"] == "hit"
    direct = _direct(config, geometry, loads, material)
    for result in (first, second):
        assert np.array_equal(result.mesh.t, direct.mesh.t)
        assert _close(result.u, direct.u)
        assert _close(result.von_mises_at(np.array([[20.0], [0.0]])), direct.von_mises_at(np.array([[20.0], [0.0]])))
        largest = max(p.magnitude for p in loads.loads)  # reactions are compared on the loads' scale
        for name, reaction in direct.reactions.items():
            assert np.allclose(result.reactions[name], reaction, rtol=0.0, atol=1e-7 * largest)


def test_scaled_loads_and_another_modulus_reuse_the_stored_solution(own_cache, proximal):
    """Linear elasticity: loads x 1.7 and E x 2.5 read the same entry, and the scaled solution is the
    one a new solve of that problem gives (displacement x 1.7 / 2.5, stress x 1.7)."""
    config, geometry, loads = proximal
    material = part_material(config)
    plane.solve_part(config.design, geometry, loads, material, H)
    bigger = PartLoads(loads.part, tuple(PointLoad(p.name, p.point, (1.7 * p.force[0], 1.7 * p.force[1]),
                                                   1.7 * p.moment) for p in loads.loads),
                       None if loads.reference is None else 1.7 * loads.reference)
    stiffer = IsotropicMaterial(2.5 * material.E, material.nu)
    reused = plane.solve_part(config.design, geometry, bigger, stiffer, H)
    assert reused.solver_info["cache"] == "hit" and len(_entries(own_cache)) == 1
    direct = _direct(config, geometry, bigger, stiffer)
    assert _close(reused.u, direct.u)
    probe = np.array([[15.0, 25.0], [0.0, 2.0]])
    assert _close(reused.von_mises_at(probe), direct.von_mises_at(probe))
    assert reused.material == stiffer


def test_what_shapes_the_part_or_the_load_pattern_misses(own_cache, proximal):
    config, geometry, loads = proximal
    material = part_material(config)
    plane.solve_part(config.design, geometry, loads, material, H)
    wider = load_config(overrides=["parts.lug_radius=4.2"])
    plane.solve_part(wider.design, plane.plane_geometry(wider.design, "proximal"), loads, material, H)
    other_nu = IsotropicMaterial(material.E, 0.3)
    plane.solve_part(config.design, geometry, loads, other_nu, H)
    turned = PartLoads(loads.part, tuple(PointLoad(p.name, p.point, (p.force[1], -p.force[0]), p.moment)
                                         for p in loads.loads), loads.reference)
    assert plane.solve_part(config.design, geometry, turned, material, H).solver_info["cache"] == "miss"
    assert len(_entries(own_cache)) == 4


def test_a_damaged_entry_is_a_miss_and_is_replaced(own_cache, proximal):
    config, geometry, loads = proximal
    material = part_material(config)
    plane.solve_part(config.design, geometry, loads, material, H)
    (entry,) = _entries(own_cache)
    entry.write_bytes(entry.read_bytes()[:100])  # a run killed by a full disk, or a torn copy
    again = plane.solve_part(config.design, geometry, loads, material, H)
    assert again.solver_info["cache"] == "miss"
    assert _close(again.u, _direct(config, geometry, loads, material).u)
    with open(entry, "rb") as handle:
        assert pickle.load(handle)["u"].size == again.u.size


def test_a_killed_run_leaves_no_entry_and_its_temporary_file_is_cleared(own_cache, proximal, monkeypatch):
    config, geometry, loads = proximal
    material = part_material(config)

    def killed(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(pickle, "dump", killed)
    with pytest.raises(KeyboardInterrupt):
        plane.solve_part(config.design, geometry, loads, material, H)
    assert _entries(own_cache) == [] and list(own_cache.rglob(".tmp-*")) == []
    monkeypatch.undo()
    os.environ[cache.DIR_ENV] = str(own_cache)
    stale = own_cache / "plane" / "00" / ".tmp-left-by-a-kill.pickle"
    stale.parent.mkdir(parents=True, exist_ok=True)
    stale.write_bytes(b"half")
    os.utime(stale, (0, 0))
    name = cache.key("plane", "x")
    cache.store("plane", name[:0] + "00" + name[2:], {"value": 1})
    assert not stale.exists()


def test_two_processes_writing_one_entry_leave_a_whole_entry(own_cache):
    script = textwrap.dedent("""
        import numpy as np
        from linkfinger.pipeline import cache
        for _ in range(40):
            cache.store("race", cache.key("race", "one input"), {"u": np.arange(200_000.0)})
        """)
    runs = [subprocess.Popen([sys.executable, "-c", script]) for _ in range(2)]
    assert [r.wait(timeout=120) for r in runs] == [0, 0]
    value = cache.load("race", cache.key("race", "one input"))
    assert np.array_equal(value["u"], np.arange(200_000.0))
    assert list(own_cache.rglob(".tmp-*")) == []


def test_no_cache_neither_reads_nor_writes(own_cache, proximal, monkeypatch):
    config, geometry, loads = proximal
    material = part_material(config)
    monkeypatch.setenv(cache.OFF_ENV, "1")
    result = plane.solve_part(config.design, geometry, loads, material, H)
    assert result.solver_info["cache"] == "miss" and not own_cache.exists()


def test_the_cli_flag_turns_the_cache_off_for_the_run_only(own_cache):
    from linkfinger.pipeline.cli.main import main

    args = ["check", "--set", 'check.cases=["pinch"]', "--json"]
    assert main(args + ["--set", "fea.sweep_grid=4", "--no-cache"]) in (0, 1)
    assert not own_cache.exists() and cache.OFF_ENV not in os.environ
    # another grid: this process's in-memory caches of the first run's models do not answer
    assert main(args + ["--set", "fea.sweep_grid=5"]) in (0, 1)
    assert _entries(own_cache)



def test_a_finger_with_every_load_scaled_reuses_every_plane_model(own_cache):
    """The paper's 20 / 10 / 5 N made 24 / 12 / 6 N: the frame is linear there, so every part's load
    pattern is the same and its gate model is read from the cache, scaled; the hole Kt (a ratio)
    is the same and the peak stress is 1.2 times the first design's. The loops are taken at constant
    force (stiffness 0) in both: their pull at a flexed pose is rubber_N plus the stiffness times their
    stretch, a term that a larger rubber_N does not scale (and a larger stiffness also stiffens)."""
    from linkfinger.pipeline.continuum.gate_models import gate_models

    base = load_config(overrides=["loads.rubber_stiffness=0"])
    scaled = load_config(overrides=["loads.tip_N=24", "loads.string_N=12", "loads.rubber_N=6",
                                    "loads.rubber_stiffness=0"])
    first = gate_models(base, POSE)["parts"]
    entries = _entries(own_cache)
    second = gate_models(scaled, POSE)["parts"]
    # the only new entry is the frame at the pose (its loads are the design's); no plane model
    added = sorted(set(_entries(own_cache)) - set(entries))
    assert [path.parent.parent.name for path in added] == ["frame-state"] and set(entries) <= set(_entries(own_cache))
    for part, (geometry, _, result) in second.items():
        assert result.solver_info["cache"] == "hit", part
        hole = geometry.holes[0]
        ring = hole.radius + plane.PEAK_RING
        peak = result.peak_von_mises(hole.center, ring).value
        assert peak == pytest.approx(1.2 * first[part][2].peak_von_mises(hole.center, ring).value, rel=1e-8), part


def test_the_gate_on_an_unchanged_design_is_read_back_whole(own_cache, monkeypatch):
    """evaluate() again on the same configuration in a new process (the in-memory caches emptied)
    reads the sweep, the strength inputs and the print readiness from the disk: the same verdict,
    no analysis run (each is made to fail if called)."""
    from linkfinger.pipeline import verdict as gate

    config = load_config(overrides=['check.cases=["pinch"]', "fea.sweep_grid=5"])
    first = gate.evaluate(config).to_dict()

    def must_not_run(*args, **kwargs):
        raise AssertionError("an analysis ran although its result is cached")

    for name in ("run_fea", "strength_inputs", "readiness"):
        monkeypatch.setattr(gate, name, must_not_run)
    assert gate.evaluate(config).to_dict() == first
    other = load_config(overrides=['check.cases=["pinch"]', "fea.sweep_grid=6"])
    with pytest.raises(AssertionError, match="cached"):
        gate.evaluate(other)


def test_the_cache_keeps_the_most_recently_used_entries_within_its_limit(own_cache):
    names = [cache.key("prune", str(i)) for i in range(4)]
    for i, name in enumerate(names):
        cache.store("prune", name, {"u": np.zeros(1000)})
        os.utime(next(own_cache.rglob(f"{name}.pickle")), (1000 + i, 1000 + i))
    assert cache.load("prune", names[0]) is not None  # read: now the most recently used
    size = next(own_cache.rglob(f"{names[0]}.pickle")).stat().st_size
    cache.prune(limit=2 * size)
    kept = [name for name in names if cache.load("prune", name) is not None]
    assert kept == [names[0], names[3]]
