"""Counts the architecture notes quote (docs/architecture.md, "Counts"), for the checkout it runs in.

    python benchmarks/architecture_counts.py [--root DIR]

- record fields typed bare (``dict``, ``list``, ``tuple``, ``Any``, optionally ``| None``) in the
  dataclasses of flyover/pipeline/records*.py;
- ``x["key"]`` lookups in the pipeline, tuning and reports code (and the files with most);
- the modules that write a configurator's name (``"mac"``, ``"random"``) as a string;
- each stage's import closure (the files its dvc.yaml code list holds).
"""

from __future__ import annotations

import argparse
import ast
import re
import tokenize
from pathlib import Path

BARE = re.compile(r"(dict|list|tuple|Any)( \| None)?")
LOOKUP = re.compile(r'\w\[\s*"[a-z_]+"\s*\]')
STAGES = ("instances", "reference", "tune", "evaluate", "report")


def is_dataclass(cls: ast.ClassDef) -> bool:
    return any("dataclass" in ast.unparse(d) for d in cls.decorator_list)


def bare_fields(root: Path) -> list[str]:
    out = []
    for file in sorted((root / "flyover" / "pipeline").glob("records*.py")):
        for cls in (n for n in ast.walk(ast.parse(file.read_text())) if isinstance(n, ast.ClassDef)):
            if is_dataclass(cls):
                out += [
                    f"{cls.name}.{ast.unparse(s.target)}: {ast.unparse(s.annotation)}"
                    for s in cls.body
                    if isinstance(s, ast.AnnAssign) and BARE.fullmatch(ast.unparse(s.annotation))
                ]
    return out


def names_a_configurator(file: Path) -> bool:
    """Does the file hold the string "mac" or "random" (in code, not in a comment)?"""
    with tokenize.open(file) as text:
        return any(
            t.type == tokenize.STRING and t.string.strip("'\"") in ("mac", "random")
            for t in tokenize.generate_tokens(text.readline)
        )


def code_files(root: Path) -> list[Path]:
    return [f for d in ("flyover", "tuning", "reports") for f in sorted((root / d).rglob("*.py"))]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", type=Path, default=Path(__file__).resolve().parents[1])
    root = parser.parse_args(argv).root.resolve()
    bare = bare_fields(root)
    print(f"record fields typed bare: {len(bare)}" + "".join(f"\n  {b}" for b in bare))
    lookups = {f.relative_to(root).as_posix(): len(LOOKUP.findall(f.read_text())) for f in code_files(root)}
    top = sorted(((n, f) for f, n in lookups.items() if n), reverse=True)[:5]
    print(f'x["key"] lookups: {sum(lookups.values())} (most: ' + ", ".join(f"{f} {n}" for n, f in top) + ")")
    naming = [f.relative_to(root).as_posix() for f in code_files(root) if names_a_configurator(f)]
    print(f"modules writing a configurator's name: {len(naming)} ({', '.join(naming)})")
    from flyover.pipeline.sources import closure

    sizes = {stage: len(closure(f"flyover.pipeline.stages.{stage}", root=root)) for stage in STAGES}
    print("stage import closures (files): " + ", ".join(f"{s} {n}" for s, n in sizes.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
