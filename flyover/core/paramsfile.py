"""The one reader of params.yaml: the YAML document, the chosen profile and its sections merged
over the shared ones. Every command and stage that reads the file reads it here; what each
setting may hold is checked by the module that uses it (``flyover.pipeline.params`` for the
whole file before a study, ``flyover.tuning.space`` for the tuning ranges and objectives).

Layout: shared sections (``instances``, ``reference``, ``tuning``, ``evaluation``, ``report``),
``profiles.<name>.<section>`` overrides, and ``profile`` naming the default profile.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from flyover.core.errors import InputError

SECTIONS = ("instances", "reference", "tuning", "evaluation", "report")
TOP_KEYS = ("profile", "algorithms", "operators", "mode", "only", "profiles", *SECTIONS)
DEFAULT_PROFILE = "quick"
# Bounds on a params file, checked before its values are used (the shipped one is a few KB and a
# few hundred values): a larger file, or anchors and aliases that expand to more values (a "billion
# laughs" document of 1 KB), is refused at once, never expanded, copied or formatted.
MAX_BYTES = 1_000_000
MAX_VALUES = 100_000


def read_yaml(path) -> object:
    """The parsed document; a missing, unreadable or invalid file is a one-line error naming it."""
    path = Path(path)
    try:
        with open(path, "rb") as file:
            data = file.read(MAX_BYTES + 1)
        if len(data) > MAX_BYTES:
            raise InputError(f"is larger than {MAX_BYTES:,} bytes: not a params file", str(path))
        text = data.decode("utf-8")
    except FileNotFoundError:
        raise InputError("no such file", str(path)) from None
    except IsADirectoryError:
        raise InputError("is a directory, not a params file", str(path)) from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"cannot read: {getattr(error, 'strerror', None) or error}", str(path)) from None
    try:
        document = yaml.load(text, Loader=_UniqueKeys)  # noqa: S506 (a SafeLoader)
    except _DuplicateKey as duplicate:
        raise InputError(str(duplicate), str(path)) from None
    except yaml.YAMLError as error:
        raise InputError(f"not valid YAML ({str(error).strip().splitlines()[0]})", str(path)) from None
    except RecursionError:
        raise InputError("nests too deeply: not a params file", str(path)) from None
    try:
        _count_values(document)
    except InputError as error:
        raise error.at(path) from None
    return document


class _DuplicateKey(Exception):
    pass


class _UniqueKeys(yaml.SafeLoader):
    """YAML's safe loader, refusing a mapping that names a key twice (where PyYAML keeps the last
    silently, and DVC, reading the same file, refuses it with a message of its own)."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key, line = self.construct_object(key_node, deep=True), key_node.start_mark.line + 1
                if not isinstance(key, (str, int, float, bool)):
                    continue  # a key that is a list or mapping: the loader's own error
                if key in seen:
                    raise _DuplicateKey(f"key {key!r} appears twice in one mapping (lines {seen[key]} and {line})")
                seen[key] = line
        return super().construct_mapping(node, deep)


def _count_values(document) -> int:
    """The number of values the document holds once its aliases are expanded, without expanding
    them (each shared node counted once per use); too many, or an alias inside itself, is refused."""
    sizes: dict[int, int] = {}
    open_nodes: set[int] = set()

    def size(node) -> int:
        if not isinstance(node, (dict, list)):
            return 1
        key = id(node)
        if key in sizes:
            return sizes[key]
        _require(key not in open_nodes, "holds an alias inside itself (a recursive anchor)")
        open_nodes.add(key)
        children = [*node.keys(), *node.values()] if isinstance(node, dict) else node
        total = 1
        for child in children:
            total += size(child)
            _require(total <= MAX_VALUES, f"expands to more than {MAX_VALUES:,} values (anchors and aliases)")
        open_nodes.discard(key)
        sizes[key] = total
        return total

    try:
        return size(document)
    except RecursionError:
        raise InputError("nests too deeply: not a params file") from None


def merged_sections(raw, profile: str | None = None) -> tuple[str | None, dict]:
    """(profile name, {section: the shared section with the profile's overrides merged in}); a
    file without profiles is its shared sections (profile None)."""
    _require(isinstance(raw, dict), "the file must be a mapping of sections")
    for key in raw:
        _require(key in TOP_KEYS, f"unknown key {key} (known: {', '.join(sorted(TOP_KEYS))})")
    if "profiles" not in raw and "profile" not in raw and profile is None:  # a file of shared sections only
        return None, {section: _merge(raw.get(section) or {}, {}, section) for section in SECTIONS}
    profiles = raw.get("profiles") or {}
    _require(isinstance(profiles, dict) and profiles, "profiles: must map profile names to sections")
    name = profile if profile is not None else raw.get("profile", DEFAULT_PROFILE)
    _require(
        isinstance(name, str) and name in profiles, f"unknown profile {name!r} (known: {', '.join(map(str, profiles))})"
    )
    chosen = profiles[name] or {}
    _require(isinstance(chosen, dict), f"profiles.{name}: must be a mapping")
    for key in chosen:
        _require(key in SECTIONS, f"unknown key profiles.{name}.{key} (known: {', '.join(sorted(SECTIONS))})")
    sections = {section: _merge(raw.get(section) or {}, chosen.get(section) or {}, section) for section in SECTIONS}
    return name, sections


def read(path, profile: str | None = None) -> tuple[str | None, dict, dict]:
    """(profile name, merged sections, the document) of the file at ``path``."""
    raw = read_yaml(path)
    try:
        name, sections = merged_sections(raw, profile)
    except InputError as error:
        raise error.at(path) from None
    assert isinstance(raw, dict)  # merged_sections refuses any other document
    return name, sections, raw


def _merge(shared, override, where: str) -> dict:
    _require(isinstance(shared, dict), f"{where}: must be a mapping")
    _require(isinstance(override, dict), f"profiles.*.{where}: must be a mapping")
    merged = dict(shared)
    for key, value in override.items():
        both_maps = isinstance(value, dict) and isinstance(merged.get(key), dict)
        merged[key] = _merge(merged[key], value, f"{where}.{key}") if both_maps else value
    return merged


def _require(condition, problem: str) -> None:
    if not condition:
        raise InputError(problem)
