"""The house rule of docs/architecture.md, read from the source: one top-level name, imports only downwards.

Every project .py file is parsed (no import runs), and every ``import``/``from ... import`` in it,
at module top or inside a function, is checked:

- no bare ``import instances|solvers|tuning|reports`` (they install as ``flyover.<name>``);
- a module of one layer imports only from its own layer or the layers below it:
  errors/io <- instances <- solvers <- tuning <- reports <- pipeline, cli, demo.
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
LIBRARIES = ("instances", "solvers", "tuning", "reports")

# Layer of each importable module prefix, lowest first. The longest matching prefix wins.
LAYERS = {
    "flyover.core": 0,  # the ground floor: errors, io, paramsfile, guarded
    "flyover.instances": 1,
    "flyover.solvers": 2,
    "flyover.tuning": 3,
    "flyover.reports": 4,
    "flyover": 5,  # the top: pipeline, cli, demo, __main__
}
LAYER_NAMES = ["errors/io", "instances", "solvers", "tuning", "reports", "pipeline/cli/demo"]


def project_files() -> list[Path]:
    skip = {".venv", ".git", "data", "build", ".dvc"}
    return sorted(
        p for p in ROOT.rglob("*.py") if not skip.intersection(p.relative_to(ROOT).parts) and ".egg-info" not in str(p)
    )


def module_name(file: Path, root: Path = ROOT) -> str | None:
    """The dotted name a library file installs as, or None for tests, benchmarks and scripts."""
    parts = list(file.relative_to(root).with_suffix("").parts)
    if parts[0] in LIBRARIES:
        parts = ["flyover", *parts]
    elif parts[0] != "flyover":
        return None
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def layer_of(module: str) -> int | None:
    for prefix in sorted(LAYERS, key=len, reverse=True):
        if module == prefix or module.startswith(prefix + "."):
            return LAYERS[prefix]
    return None


def imported_modules(file: Path, root: Path = ROOT) -> list[tuple[int, str]]:
    """(line, absolute module name) of each import in the file; ``from a import b`` yields a.b."""
    tree = ast.parse(file.read_text(), str(file))
    package = module_name(file, root)
    if package is not None and file.name != "__init__.py":
        package = package.rpartition(".")[0]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: resolve against the file's package
                anchor = (package or "").split(".")
                anchor = anchor[: len(anchor) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            # a.b for each name: the name may be a module (``from flyover import pipeline``)
            found += [(node.lineno, f"{base}.{alias.name}") for alias in node.names]
    return found


def violations(file: Path, root: Path = ROOT) -> list[str]:
    where = file.relative_to(root)
    own = module_name(file, root)
    own_layer = layer_of(own) if own else None
    found = {}  # line -> its first problem: one message per import statement
    for line, module in imported_modules(file, root):
        if line in found:
            continue
        top = module.split(".")[0]
        if top in LIBRARIES:
            found[line] = f"{where}:{line}: bare import of {top!r} ({module}); write flyover.{module}"
            continue
        target = layer_of(module)
        if own_layer is not None and target is not None and target > own_layer:
            found[line] = (
                f"{where}:{line}: {LAYER_NAMES[own_layer]} imports {module} "
                f"({LAYER_NAMES[target]}), which sits above it"
            )
    return [found[line] for line in sorted(found)]


def test_every_project_file_imports_only_downwards():
    files = project_files()
    assert len(files) > 50, "the scan found too few files to be looking at the project"
    problems = [v for file in files for v in violations(file)]
    assert not problems, "imports against the layers of docs/architecture.md:\n" + "\n".join(problems)


# -- the scan itself can fail -----------------------------------------------------------------


@pytest.mark.parametrize(
    "source, rel, expected",
    [
        ("import solvers\n", "tests/x.py", "bare import of 'solvers'"),
        ("from reports.tables import x\n", "benchmarks/x.py", "bare import of 'reports' (reports.tables.x)"),
        ("from flyover.solvers.paths import read_paths\n", "instances/cli.py", "instances imports flyover.solvers"),
        ("def f():\n    from flyover.reports import tables\n", "tuning/x.py", "tuning imports flyover.reports"),
        ("from flyover.pipeline.params import load\n", "reports/x.py", "reports imports flyover.pipeline"),
        ("from flyover import pipeline\n", "solvers/x.py", "solvers imports flyover.pipeline"),
        ("from ...tuning import space\n", "solvers/emo/x.py", "solvers imports flyover.tuning"),
        ("from . import stats\n", "instances/cli.py", None),
        ("import flyover.instances\n", "flyover/core/io.py", "errors/io imports flyover.instances"),
    ],
)
def test_scan_reports_a_backward_import(tmp_path, source, rel, expected):
    assert_scan(tmp_path, source, rel, expected)


@pytest.mark.parametrize(
    "source, rel",
    [
        ("from flyover.instances.model import Instance\n", "solvers/x.py"),
        ("from flyover.core.errors import InputError\n", "instances/x.py"),
        ("from flyover.tuning.space import PARAMETERS\n", "flyover/pipeline/params.py"),
        ("from flyover.solvers.emo import ALGORITHMS\n", "reports/x.py"),
        ("from flyover.solvers.paths import FlightPath\n", "tests/x.py"),
    ],
)
def test_scan_accepts_a_downward_import(tmp_path, source, rel):
    assert_scan(tmp_path, source, rel, None)


def assert_scan(root: Path, source: str, rel: str, expected: str | None):
    file = root / rel
    file.parent.mkdir(parents=True, exist_ok=True)
    file.write_text(source)
    found = violations(file, root)
    if expected is None:
        assert found == []
    else:
        assert len(found) == 1 and expected in found[0], found


def _all_imports(file: Path, module: str, known: set[str]) -> set[str]:
    """The project modules ``file`` imports anywhere: at its top or inside a function."""
    package = module if file.name == "__init__.py" else module.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(file.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
            found |= {f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names}
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
    return (found & known) - {module}


def import_cycles(files) -> list[list[str]]:
    """The groups of modules that import each other, through any chain of imports (Tarjan)."""
    modules = {module_name(f): f for f in files if module_name(f)}
    graph = {m: _all_imports(f, m, set(modules)) for m, f in modules.items()}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    cycles = []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = stack[stack.index(v) :]
            del stack[stack.index(v) :]
            if len(group) > 1:
                cycles.append(sorted(group))

    for v in graph:
        if v not in index:
            visit(v)
    return cycles


def test_no_two_modules_import_each_other_through_any_import():
    assert import_cycles(project_files()) == []


def test_a_cycle_through_a_function_level_import_is_found(tmp_path, monkeypatch):
    import tests.flyover.test_import_rules as rules

    (tmp_path / "solvers").mkdir()
    a, b = tmp_path / "solvers" / "a.py", tmp_path / "solvers" / "b.py"
    a.write_text("from flyover.solvers import b\n")
    b.write_text("def f():\n    from flyover.solvers.a import x\n")
    names = {a: "flyover.solvers.a", b: "flyover.solvers.b"}
    monkeypatch.setattr(rules, "module_name", lambda file, root=ROOT: names[file])
    assert import_cycles([a, b]) == [["flyover.solvers.a", "flyover.solvers.b"]]
    b.write_text("def f():\n    pass\n")
    assert import_cycles([a, b]) == []
