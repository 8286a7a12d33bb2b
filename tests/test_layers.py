"""The layers, one way down (docs/conventions.md, "Layers"): every import of every module of
doors/, planning/, learning/ and bench/ is held against the graph of what each layer may import.

An import is any ``import`` or ``from ... import`` statement (at the top, inside a function or
under ``TYPE_CHECKING``), ``importlib.import_module`` of a literal name, and the values of a
package's ``_LAZY`` map (the modules its PEP 562 ``__getattr__`` imports on first use).
tests/ may import anything and is not checked.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("doors", "planning", "learning", "bench")

LIBRARY, PLANNING, PIPELINE, LEARNING, BENCH = (
    "the door library",
    "planning",
    "the data pipeline",
    "learning",
    "bench",
)
BELOW = {
    LIBRARY: set(),
    PLANNING: {LIBRARY},
    PIPELINE: {LIBRARY, PLANNING},
    LEARNING: {LIBRARY, PLANNING, PIPELINE},
    BENCH: {LIBRARY, PLANNING, PIPELINE, LEARNING},
}
"""Each layer and the layers it may import besides its own: those below it."""
PIPELINE_MODULES = ("doors.data", "doors.env", "doors.generate", "doors.inspect", "doors.show")
"""The pipeline's modules in ``doors``: the subpackage, and the CLIs that keep their names."""


def layer(module: str) -> str | None:
    """The layer of one of the project's modules; None for any other (stdlib, an extra's)."""
    top = module.partition(".")[0]
    if top == "doors":
        inside = any(module == m or module.startswith(m + ".") for m in PIPELINE_MODULES)
        return PIPELINE if inside else LIBRARY
    return {"planning": PLANNING, "learning": LEARNING, "bench": BENCH}.get(top)


def module_name(root: Path, path: Path) -> str:
    """``doors/data/store.py`` -> ``doors.data.store``; a package's ``__init__.py`` is the
    package."""
    parts = path.relative_to(root).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def is_module(root: Path, name: str) -> bool:
    """Whether ``name`` is a module or package of the checkout at ``root``."""
    path = root.joinpath(*name.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def imports(root: Path, path: Path) -> Iterator[tuple[int, str]]:
    """``(line, module)`` of every import of the module at ``path``; ``from a import b`` names
    ``a.b`` where that is a module, else ``a``."""
    module = module_name(root, path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text("utf-8"), str(path))):
        if isinstance(node, ast.Import):
            yield from ((node.lineno, alias.name) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: from the package, up level - 1 packages
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            for alias in node.names:
                name = f"{base}.{alias.name}"
                yield node.lineno, name if is_module(root, name) else base
        elif isinstance(node, ast.Call) and _is_import_module(node.func) and node.args:
            if isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str):
                yield node.lineno, node.args[0].value
        elif isinstance(node, ast.Assign) and _is_lazy_map(node):
            for value in node.value.values:
                if isinstance(value, ast.Constant) and isinstance(value.value, str):
                    yield value.lineno, value.value


def _is_lazy_map(node: ast.Assign) -> bool:
    names = [t.id for t in node.targets if isinstance(t, ast.Name)]
    return "_LAZY" in names and isinstance(node.value, ast.Dict)


def _is_import_module(func: ast.expr) -> bool:
    name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
    return name == "import_module"


def modules(root: Path) -> list[Path]:
    """Every module file of the four packages under ``root``."""
    return sorted(path for package in PACKAGES for path in (root / package).rglob("*.py"))


def violations(root: Path) -> list[str]:
    """``file:line: importer (its layer) imports imported (its layer)`` for every import that
    goes up or sideways."""
    found = []
    for path in modules(root):
        importer = module_name(root, path)
        own = layer(importer)
        for line, imported in imports(root, path):
            theirs = layer(imported)
            if theirs is not None and theirs != own and theirs not in BELOW[own]:
                found.append(
                    f"{path.relative_to(root)}:{line}: {importer} ({own}) imports {imported} "
                    f"({theirs}), which is not below it"
                )
    return found


def test_every_import_goes_down_the_layers():
    found = violations(ROOT)
    assert not found, "imports against docs/conventions.md's layers:\n" + "\n".join(found)


def test_every_layer_has_its_modules():
    """The check sees the real tree: each layer has the modules the docs give it."""
    names = {module_name(ROOT, path) for path in modules(ROOT)}
    by_layer = {name: layer(name) for name in names}
    assert {
        "doors.params": LIBRARY,
        "doors.urdf.__main__": LIBRARY,
        "doors.engine": LIBRARY,
        "planning.rollout": PLANNING,
        "doors.data.store": PIPELINE,
        "doors.generate": PIPELINE,
        "learning.train": LEARNING,
        "bench.physics": BENCH,
    }.items() <= by_layer.items()
    assert set(by_layer.values()) == set(BELOW)


def write(root: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)


def test_each_kind_of_import_against_the_layers_is_named(tmp_path):
    """A tree in which every kind of import goes the wrong way once, beside allowed ones."""
    write(
        tmp_path,
        {
            "doors/__init__.py": '_LAZY = {"Render": "doors.data.render"}\n',
            "doors/params.py": "def f():\n    from doors.data import store\n",
            "doors/cli.py": "from doors import generate, params\n",
            "doors/urdf/__init__.py": "from ..data.store import open_store\n",
            "doors/data/__init__.py": "",
            "doors/data/render.py": "import numpy\nimport planning.actions\nimport doors.params\n",
            "doors/data/store.py": "from . import render\nimport learning\n",
            "doors/generate.py": "from doors.data import store\n",
            "planning/__init__.py": "",
            "planning/actions.py": "import doors.params\nfrom doors.data.store import open_store\n",
            "learning/__init__.py": "",
            "learning/train.py": (
                "import importlib\nimport doors.data.store, planning\n"
                'importlib.import_module("bench.physics")\n'
            ),
            "bench/__init__.py": "",
            "bench/physics.py": "import learning.train, doors.generate\n",
        },
    )
    assert violations(tmp_path) == [
        "doors/__init__.py:1: doors (the door library) imports doors.data.render (the data "
        "pipeline), which is not below it",
        "doors/cli.py:1: doors.cli (the door library) imports doors.generate (the data "
        "pipeline), which is not below it",
        "doors/data/store.py:2: doors.data.store (the data pipeline) imports learning "
        "(learning), which is not below it",
        "doors/params.py:2: doors.params (the door library) imports doors.data.store (the data "
        "pipeline), which is not below it",
        "doors/urdf/__init__.py:1: doors.urdf (the door library) imports doors.data.store (the "
        "data pipeline), which is not below it",
        "learning/train.py:3: learning.train (learning) imports bench.physics (bench), which "
        "is not below it",
        "planning/actions.py:2: planning.actions (planning) imports doors.data.store (the data "
        "pipeline), which is not below it",
    ]


INSIDE_LEARNING = {
    "learning.report": ("learning.adapt",),
    "learning.driver": ("learning.evaluate",),
    "learning.training": ("learning.train", "learning.experiments"),
}
"""Imports inside learning/ that go one way only: the report reads ``adapt.json`` and never
imports the deployment; what evaluation and deployment share (learning.driver) reads the
protocols of learning.interface, not learning.evaluate; the training harness (learning.training)
is used by the command lines, never the other way."""


def learning_violations(root: Path) -> list[str]:
    """``file:line: importer imports imported`` for each import of :data:`INSIDE_LEARNING`."""
    found = []
    for path in modules(root):
        importer = module_name(root, path)
        for prefix, forbidden in INSIDE_LEARNING.items():
            if importer != prefix and not importer.startswith(prefix + "."):
                continue
            for line, imported in imports(root, path):
                if any(imported == f or imported.startswith(f + ".") for f in forbidden):
                    found.append(f"{path.relative_to(root)}:{line}: {importer} imports {imported}")
    return found


def test_the_report_never_imports_the_deployment_nor_the_driver_evaluation():
    found = learning_violations(ROOT)
    assert not found, "imports against learning's one-way rules:\n" + "\n".join(found)


def test_the_one_way_rules_inside_learning_are_named(tmp_path):
    write(
        tmp_path,
        {
            "learning/__init__.py": "",
            "learning/adapt/__init__.py": "",
            "learning/adapt/config.py": "",
            "learning/evaluate.py": "",
            "learning/interface.py": "",
            "learning/report/__init__.py": "",
            "learning/report/adapt.py": "from learning.adapt.config import X\n",
            "learning/driver.py": (
                "from learning.interface import P\nfrom learning import evaluate\n"
            ),
            "learning/train.py": "from learning.training.loop import execute\n",
            "learning/training/__init__.py": "",
            "learning/training/loop.py": "from learning.train import build_parser\n",
        },
    )
    assert learning_violations(tmp_path) == [
        "learning/driver.py:2: learning.driver imports learning.evaluate",
        "learning/report/adapt.py:1: learning.report.adapt imports learning.adapt.config",
        "learning/training/loop.py:1: learning.training.loop imports learning.train",
    ]


def test_no_product_module_is_named_like_a_test():
    named = [p for p in modules(ROOT) if p.name.startswith("test_") or p.name.endswith("_test.py")]
    assert not named, f"product modules named like pytest's tests: {named}"
