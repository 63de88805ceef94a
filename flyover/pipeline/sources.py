"""The project's own source files a module runs: its import closure, read from the code.

Every ``import`` and ``from ... import`` of a project file counts, at module top or inside a
function (a stage imports most of its work inside functions), and so does every package
``__init__.py`` that importing a module runs. Nothing is imported: the files are parsed. The
closure of a stage module is what ``dvc.yaml`` must list as that stage's code dependencies
(tests/pipeline/test_dependencies.py holds the two equal), and the closure of the function that
computes a cached result is what that result's key hashes (:func:`code_of`).
"""

from __future__ import annotations

import ast
import functools
import inspect
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
# flyover.<library> installs from the repository's root folder of that name (pyproject.toml)
LIBRARIES = ("instances", "solvers", "tuning", "reports")


def module_file(name: str, root: Path = ROOT) -> Path | None:
    """The project file of the dotted module ``name`` (relative to ``root``), or None."""
    parts = name.split(".")
    if parts[0] != "flyover":
        return None
    if len(parts) > 1 and parts[1] in LIBRARIES:
        parts = parts[1:]
    base = Path(*parts)
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if (root / candidate).is_file():
            return candidate
    return None


def module_name(file: Path) -> str:
    """The dotted name a project file (relative to the root) installs as."""
    parts = list(file.with_suffix("").parts)
    if parts[0] in LIBRARIES:
        parts = ["flyover", *parts]
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imported_names(tree: ast.AST, package: str) -> list[str]:
    """The absolute names each import of ``tree`` may refer to; ``from a import b`` gives both
    ``a`` and ``a.b`` (b may be a module)."""
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: against the file's package
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            names += [base, *(f"{base}.{alias.name}" for alias in node.names)]
    return names


def _files_of(name: str, root: Path) -> list[Path]:
    """The module's file and the ``__init__.py`` of every package above it."""
    parts = name.split(".")
    found = (module_file(".".join(parts[:i]), root) for i in range(1, len(parts) + 1))
    return [f for f in found if f is not None]


@functools.cache
def _imports_of(file: Path, root: Path) -> tuple[Path, ...]:
    tree = ast.parse((root / file).read_text(), str(file))
    name = module_name(file)
    package = name if file.name == "__init__.py" else name.rpartition(".")[0]
    return tuple(f for imported in imported_names(tree, package) for f in _files_of(imported, root))


def closure(*modules: str, root: Path = ROOT) -> tuple[str, ...]:
    """The project files (paths relative to ``root``, sorted) that running ``modules`` may
    execute: theirs and, transitively, those of everything they import."""
    todo = [f for m in modules for f in _files_of(m, root)]
    seen: set[Path] = set()
    while todo:
        file = todo.pop()
        if file not in seen:
            seen.add(file)
            todo += _imports_of(file, root)
    return tuple(sorted(f.as_posix() for f in seen))


def code_of(function, root: Path = ROOT) -> tuple[str, ...]:
    """The sources a result computed by ``function`` depends on: its own module's file and the
    closure of every module the function imports (in its body, where the work starts)."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(function)))
    # from its file, not function.__module__: a stage run as ``python -m`` is ``__main__``
    own = Path(inspect.getsourcefile(function) or "").resolve().relative_to(root.resolve())
    package = module_name(own).rpartition(".")[0]
    names = [n for n in imported_names(tree, package) if module_file(n, root)]
    return tuple(sorted({own.as_posix(), *closure(*names, root=root)}))


CODE_MARKER = "# the stage's code: its import closure"


def synced_dvc_yaml(text: str, root: Path = ROOT) -> str:
    """dvc.yaml's text with each stage's code list (the lines after ``CODE_MARKER``) replaced by
    the stage module's closure; comments and every other line stay as they are."""
    lines, out, stage = text.splitlines(keepends=True), [], None
    i = 0
    while i < len(lines):
        line = lines[i]
        out.append(line)
        if line.startswith("  ") and not line.startswith("   ") and line.rstrip().endswith(":"):
            stage = line.strip().rstrip(":")
        i += 1
        if line.strip().startswith(CODE_MARKER):
            indent = line[: len(line) - len(line.lstrip())]
            while i < len(lines) and lines[i].strip().startswith("- ") and lines[i].strip()[2:].endswith(".py"):
                i += 1
            out += [f"{indent}- {f}\n" for f in closure(f"flyover.pipeline.stages.{stage}", root=root)]
    return "".join(out)


if __name__ == "__main__":  # python -m flyover.pipeline.sources: rewrite dvc.yaml's code lists
    dvc_yaml = ROOT / "dvc.yaml"
    dvc_yaml.write_text(synced_dvc_yaml(dvc_yaml.read_text()))
