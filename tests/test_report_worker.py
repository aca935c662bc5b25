"""The report's worker process: its thread counts, what it imports, and the pieces of the continuum
verification rearranged for it (batched 3D probing, PARDISO from the upper triangle)."""

from __future__ import annotations

import importlib.util
import multiprocessing
import os
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
import scipy.sparse as sp

from linkfinger.fea.continuum.solve import _symmetric_product, _upper_with_diagonal, solve_constrained
from linkfinger.fea.errors import InputError
from linkfinger.pipeline.continuum.worker import THREAD_VARIABLES, worker_threads


def _environment(names):
    return {name: os.environ.get(name) for name in names}


def test_worker_gets_half_the_cores_and_the_parent_environment_is_restored(monkeypatch):
    monkeypatch.delenv("MKL_NUM_THREADS", raising=False)
    monkeypatch.setenv("OMP_NUM_THREADS", "7")  # the user's own setting wins
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    before = _environment(THREAD_VARIABLES)
    expected = str(max(1, (os.cpu_count() or 2) // 2))
    with ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn")) as pool:
        with worker_threads():
            seen = pool.submit(_environment, THREAD_VARIABLES)
        assert _environment(THREAD_VARIABLES) == before
        child = seen.result()
    assert child == {"MKL_NUM_THREADS": expected, "OMP_NUM_THREADS": "7", "OPENBLAS_NUM_THREADS": expected}


def test_the_report_process_gets_the_other_cores_while_its_worker_runs(monkeypatch):
    from threadpoolctl import threadpool_info

    from linkfinger.pipeline.continuum.worker import report_threads

    for name in THREAD_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    cores = os.cpu_count() or 2
    share = str(max(1, cores - max(1, cores // 2)))
    blas = lambda: {lib["internal_api"]: lib["num_threads"] for lib in threadpool_info()}  # noqa: E731
    before = blas()
    assert before  # NumPy's BLAS, loaded at import
    with report_threads():
        assert _environment(THREAD_VARIABLES) == dict.fromkeys(THREAD_VARIABLES, share)
        assert all(n == int(share) for n in blas().values())
    assert blas() == before and _environment(THREAD_VARIABLES) == dict.fromkeys(THREAD_VARIABLES)
    monkeypatch.setenv("OMP_NUM_THREADS", "3")  # the user's setting: this process is left as set
    with report_threads():
        assert blas() == before and os.environ.get("MKL_NUM_THREADS") is None


def test_the_worker_module_does_not_import_the_report():
    # the worker unpickles cached_verification from its module: importing the report (matplotlib,
    # the HTML) there would cost the worker ~0.3 s and ~30 MB
    code = ("import sys, linkfinger.pipeline.continuum.verification as v; "
            "assert v.cached_verification.__module__ == v.__name__; "
            "bad = [m for m in sys.modules if m.startswith(('matplotlib', 'linkfinger.pipeline.report'))]; "
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_symmetric_product_from_the_upper_triangle():
    rng = np.random.default_rng(3)
    M = sp.random(60, 60, density=0.1, random_state=4, format="csr")
    A = (M + M.T + sp.identity(60) * 5).tocsr()
    x = rng.normal(size=60)
    np.testing.assert_allclose(_symmetric_product(_upper_with_diagonal(A), x), A.toarray() @ x, rtol=1e-13)


SPRING_K, SPRING_F = 250.0, 3.0  # N/mm, N


def _spring_chain(n: int):
    """(K, f) of a 1D chain of n springs SPRING_K, pulled by SPRING_F at the far end: fixed at dof 0,
    u_i = i F / k."""
    k = SPRING_K
    main = np.full(n, 2 * k)
    main[-1] = k
    K = sp.diags([main, -k * np.ones(n - 1), -k * np.ones(n - 1)], [0, 1, -1], format="csr")
    f = np.zeros(n)
    f[-1] = SPRING_F
    return K, f


@pytest.mark.parametrize("solver", ["auto", "superlu"])
def test_constrained_solve_matches_a_dense_solve(solver):
    n, k, F = 40, SPRING_K, SPRING_F
    K, f = _spring_chain(n)
    u, info = solve_constrained(K, f, np.array([0]), solver=solver)
    np.testing.assert_allclose(u, np.arange(n) * F / k, rtol=1e-10)
    assert info["n_free"] == n - 1


@pytest.mark.skipif(importlib.util.find_spec("pypardiso") is None, reason="PARDISO (pypardiso) not installed")
@pytest.mark.parametrize("constrained", [False, True])
def test_pardiso_orderings_give_the_same_solution_and_leave_its_defaults(constrained):
    """Minimum degree (the plane models') and nested dissection (the default) solve the spring chain
    alike, with a multiplier constraint too (a saddle point: u_10 = u_20); PARDISO's shared solver is
    left with its default parameters."""
    from pypardiso.scipy_aliases import pypardiso_solver

    from linkfinger.fea.continuum.solve import reduce_system

    n, k, F = 60, SPRING_K, SPRING_F
    K, f = _spring_chain(n)
    C = sp.csr_matrix(([1.0, -1.0], ([0, 0], [10, 20])), shape=(1, n)) if constrained else None
    solutions = [reduce_system(K, f, np.array([0]), constraints=C, solver="pardiso", ordering=o).solve()[0]
                 for o in ("minimum degree", "nested dissection")]
    np.testing.assert_allclose(solutions[0], solutions[1], rtol=1e-10, atol=1e-14)
    expected = np.arange(n) * F / k
    if constrained:  # the springs 10..20 carry no force: u stays u_10 there, and beyond it shifts back
        expected = np.where(np.arange(n) <= 10, expected, expected - 10 * F / k)
        expected[10:21] = 10 * F / k
    np.testing.assert_allclose(solutions[0], expected, rtol=1e-10)
    assert not pypardiso_solver.iparm.any() and pypardiso_solver.mtype == 11
    with pytest.raises(InputError, match="ordering='amd' is invalid"):
        reduce_system(K, f, np.array([0]), ordering="amd")


def test_reactions_from_the_supported_rows_equal_the_full_residual():
    # the reduced system keeps K's rows at the supports only: their residual must be K u - f's there
    from skfem import MeshTri

    from linkfinger.fea.continuum.assembly import assemble_stiffness
    from linkfinger.fea.continuum.base import p2_basis, supported_system
    from linkfinger.fea.continuum.materials import IsotropicMaterial

    mesh = MeshTri.init_tensor(np.linspace(0, 10, 6), np.linspace(0, 2, 3))
    basis = p2_basis(mesh)
    K = assemble_stiffness(basis, IsotropicMaterial(1000.0, 0.3).plane_stress_matrix())
    f = np.zeros(K.shape[0])
    right = basis.get_dofs(lambda x: np.isclose(x[0], 10.0)).all()
    f[2 * right + 1] = -1.0 / right.size  # 1 N down, spread over the free end
    left = basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all()
    supports = [("wall x", 2 * left), ("wall y", 2 * left + 1)]
    u, reactions, _ = supported_system(basis, K, f, supports).solve()
    residual = K @ u - f
    assert reactions["wall y"] == pytest.approx((0.0, residual[2 * left + 1].sum()), abs=1e-12)
    assert reactions["wall y"][1] == pytest.approx(1.0, rel=1e-9)  # it carries the whole load
    assert reactions["wall x"] == pytest.approx((residual[2 * left].sum(), 0.0), abs=1e-12)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's malloc_trim")
def test_free_memory_is_returnable_on_linux():
    from linkfinger.fea.continuum.solve import _malloc_trim

    assert _malloc_trim() is not None


def test_a_report_failing_while_its_worker_works_ends_with_one_clean_line(tmp_path):
    # the worker is still preparing when the sweep fails: it is ended, and nothing else is printed
    # (no traceback, no warning of a semaphore left behind by the killed process)
    code = ("import sys\n"
            "from linkfinger.pipeline.errors import AnalysisError\n"
            "from linkfinger.pipeline.report import document\n"
            "def broken(config):\n"
            "    raise AnalysisError('the sweep broke')\n"
            "document.cached_pose_sweep = broken\n"
            "from linkfinger.pipeline.cli.main import main\n"
            "sys.exit(main(['report', '--out', sys.argv[1]]))\n")
    out = tmp_path / "report"
    env = {**os.environ, "LINKFINGER_CACHE_DIR": str(tmp_path / "cache")}
    run = subprocess.run([sys.executable, "-c", code, str(out)], capture_output=True, text=True, env=env,
                         timeout=300)
    assert run.returncode == 2
    assert run.stderr.strip() == "linkfinger: error: the sweep broke"
    assert list(out.rglob("*")) == []


def test_the_workers_error_is_raised_in_the_report_process():
    from linkfinger.pipeline.continuum.worker import verification_worker

    with pytest.raises(AttributeError, match="no attribute"):
        with verification_worker("not a configuration") as worker:
            worker.verify((40.0, 39.5))
            worker.result()


def test_a_worker_that_dies_is_an_analysis_error():
    from linkfinger.pipeline.continuum.worker import verification_worker
    from linkfinger.pipeline.errors import AnalysisError

    with pytest.raises(AnalysisError, match="ended without a result"):
        with verification_worker("not a configuration") as worker:
            worker._process.kill()
            worker.result()


def test_preparing_stops_once_the_pose_is_known():
    from linkfinger.pipeline.config.loader import load_config
    from linkfinger.pipeline.continuum import plane, solid
    from linkfinger.pipeline.continuum.corner_verification import step_study
    from linkfinger.pipeline.continuum.verification import prepare_verification
    from linkfinger.pipeline.finger.sections import corner_stations

    config = load_config(None, ["linkage.AB=41"])  # a design no other test meshed in this process
    # meshes made: the caches' misses (a new design misses every time)
    sizes = lambda: (plane.part_mesh.cache_info().misses, solid.mesh_solid.cache_info().misses)  # noqa: E731
    before = sizes()
    prepare_verification(config, stop=lambda: True)
    assert sizes() == before
    asked = []
    prepare_verification(config, stop=lambda: asked.append(1) and False)
    # 3 parts x 3 plane levels, the proximal's 3 solid levels, then each thickness step's study (the
    # default finger has a tongue shoulder and a fork's slot bottom)
    steps = [c for c in corner_stations(config.design) if c.step is not None]
    assert len(steps) >= 2
    assert len(asked) == 9 + 3 + len(steps)
    assert sizes() == (before[0] + 9, before[1] + 3)
    for corner in steps:  # in this process's memo now: no new study
        misses = step_study.cache_info().misses
        step_study(*corner.step, corner.geometry.fillet_radius)
        assert step_study.cache_info().misses == misses
    # printed with sparse infill, the sweep's sections are not the solid ones the continuum compares
    # with: the worker cuts those too, first
    printed = load_config(None, ["linkage.AB=41", "print.infill_fraction=0.4"])
    asked.clear()
    prepare_verification(printed, stop=lambda: asked.append(1) and False)
    assert len(asked) == 1 + 9 + 3 + len(steps)
