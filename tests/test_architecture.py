"""The layout the README describes holds: dependencies point one way, no import cycles, analysis
never imports a report, and every package folder is installed under the linkfinger name."""

import ast
import tomllib
from pathlib import Path

import networkx as nx

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = ("cad", "fea", "pipeline")
# pipeline sub-packages that present results; nothing outside them (but the CLI) may import them
PRESENTATION = ("linkfinger.pipeline.report", "linkfinger.pipeline.cli")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(["linkfinger", *parts])


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for folder in FOLDERS for p in sorted((ROOT / folder).rglob("*.py"))}


def _imports(name: str, path: Path, known) -> set[str]:
    """Every linkfinger module ``name`` imports, at the top or inside a function."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        targets = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[: len(anchor) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            targets = [base] + [f"{base}.{alias.name}" for alias in node.names]
        for target in targets:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def _graph() -> nx.DiGraph:
    modules = _modules()
    graph = nx.DiGraph()
    graph.add_nodes_from(modules)
    for name, path in modules.items():
        graph.add_edges_from((name, target) for target in _imports(name, path, modules))
    return graph


def _package_of(module: str) -> str:
    return ".".join(module.split(".")[:2])


def test_no_import_cycles():
    graph = _graph()
    # a package's __init__ re-exporting its modules is not a cycle of logic
    logic = graph.subgraph(n for n in graph if not _modules()[n].name == "__init__.py")
    cycles = list(nx.simple_cycles(logic))
    assert not cycles, f"import cycles: {cycles[:5]}"


def test_dependencies_point_from_pipeline_to_cad_and_fea():
    allowed = {"linkfinger.cad": {"linkfinger.cad"}, "linkfinger.fea": {"linkfinger.fea"},
               "linkfinger.pipeline": {"linkfinger.cad", "linkfinger.fea", "linkfinger.pipeline"}}
    wrong = [(a, b) for a, b in _graph().edges if _package_of(b) not in allowed[_package_of(a)]]
    assert not wrong, f"imports against the layout: {wrong}"


def test_analysis_never_imports_a_report():
    def presenting(module):
        return any(module == p or module.startswith(p + ".") for p in PRESENTATION)

    wrong = [(a, b) for a, b in _graph().edges
             if a.startswith("linkfinger.pipeline") and not presenting(a) and presenting(b)]
    assert not wrong, f"analysis modules importing presentation: {wrong}"


def test_every_package_folder_is_installed_under_the_linkfinger_name():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    folders = {_module_name(p.parent / "__init__.py") for f in FOLDERS for p in (ROOT / f).rglob("__init__.py")}
    assert set(config["packages"]) == folders
    assert config["package-dir"] == {f"linkfinger.{f}": f for f in FOLDERS}


def test_pipeline_is_grouped_into_sub_packages():
    loose = sorted(p.stem for p in (ROOT / "pipeline").glob("*.py") if p.name != "__init__.py")
    assert len(loose) <= 5, f"pipeline/ has {len(loose)} loose modules: {loose}"
