"""No module of the libraries or the pipeline uses another module's private (``_name``) names.

What another module needs is public where it is defined. Every library and pipeline file is
parsed (nothing is imported) and two uses are refused: ``from flyover.x import _name`` and
``module._name`` where ``module`` is a project module bound by an import. A private attribute
of an object (``search._cache``) cannot be told from the source alone and is not checked.
Tests and benchmarks may reach into a module: they test and time its parts.
"""

import ast
from pathlib import Path

import pytest

from tests.flyover.test_import_rules import ROOT, module_name, project_files

SCANNED = ("flyover", "instances", "solvers", "tuning", "reports")


def private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def absolute(node: ast.ImportFrom, package: str) -> str:
    """The module ``node`` imports from, a relative import resolved against ``package``."""
    if not node.level:
        return node.module or ""
    parts = package.split(".")
    anchor = parts[: len(parts) - node.level + 1]
    return ".".join([*anchor, node.module] if node.module else anchor)


def reach_ins(file: Path, root: Path = ROOT) -> list[str]:
    where = file.relative_to(root)
    own = module_name(file, root) or ""
    package = own if file.name == "__init__.py" else own.rpartition(".")[0]
    tree = ast.parse(file.read_text(), str(file))
    modules = set()  # local names bound to project modules
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = absolute(node, package)
            if base.split(".")[0] != "flyover" or base == own:
                continue
            for alias in node.names:
                if private(alias.name):
                    found.append(f"{where}:{node.lineno}: imports {alias.name} from {base}")
                else:
                    modules.add(alias.asname or alias.name)  # it may be a module (from flyover import pipeline)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "flyover":
                    modules.add(alias.asname or alias.name.split(".")[0])
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and private(node.attr) and isinstance(node.value, ast.Name):
            if node.value.id in modules:
                found.append(f"{where}:{node.lineno}: reads {node.value.id}.{node.attr}")
    return found


def test_no_module_uses_the_private_names_of_another():
    files = [f for f in project_files() if f.relative_to(ROOT).parts[0] in SCANNED]
    assert len(files) > 50, "the scan found too few files to be looking at the project"
    problems = [problem for file in files for problem in reach_ins(file)]
    assert not problems, "private names used across modules (make them public where defined):\n" + "\n".join(problems)


# -- the scan itself can fail -----------------------------------------------------------------


@pytest.mark.parametrize(
    "source, expected",
    [
        ("from flyover.solvers.exact.graph import _states\n", "imports _states from flyover.solvers.exact.graph"),
        ("def f():\n    from flyover.solvers.exact.dijkstra import trace, _solution\n", "imports _solution"),
        ("from flyover.solvers.exact import pareto\npareto._run()\n", "reads pareto._run"),
        ("import flyover.solvers.emo.run as run\nrun._front\n", "reads run._front"),
        ("from . import _kernels\n", "imports _kernels from flyover.solvers"),
    ],
)
def test_the_scan_finds_a_reach_in(tmp_path, source, expected):
    found = scan(tmp_path, source)
    assert len(found) == 1 and expected in found[0], found


@pytest.mark.parametrize(
    "source",
    [
        "from flyover.solvers.exact.graph import plain_states\n",
        "from flyover.solvers.emo import __version__\n",
        "from numpy import _core\n",  # another project's privates are its business
        "import flyover.solvers.emo.run as run\nsearch = run.solve\nsearch._cache\n",
        "def _own():\n    pass\n\n_own()\n",
    ],
)
def test_the_scan_accepts_public_and_own_names(tmp_path, source):
    assert scan(tmp_path, source) == []


def scan(root: Path, source: str) -> list[str]:
    file = root / "solvers" / "x.py"
    file.parent.mkdir(parents=True, exist_ok=True)
    file.write_text(source)
    return reach_ins(file, root)
