"""Malformed params.yaml documents, generated (hypothesis): any key of the shipped file (shared
sections, profile overrides, nested ranges) removed, given a value of another type or out of
range, or joined by an unknown key. For every document the study's check either refuses it (one
line naming the file) or accepts it, and then every setting holds exactly the file's value —
never a traceback, never a value changed on the way (``"5"`` for ``5``, ``True`` for ``"yes"``)."""

import copy
import math
import tempfile
from pathlib import Path

import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from flyover.core.errors import InputError
from flyover.core.paramsfile import merged_sections
from flyover.pipeline.params import load

SHIPPED = yaml.safe_load((Path(__file__).resolve().parents[2] / "params.yaml").read_text())
FOLDER = Path(tempfile.mkdtemp(prefix="fuzz-params-"))
ODD_VALUES = (
    None,
    True,
    False,
    0,
    1,
    -1,
    2,
    3,
    7,
    2.5,
    -0.5,
    1e12,
    10**12,
    math.nan,
    math.inf,
    -math.inf,
    "",
    "text",
    "3",
    "yes",
    [],
    [0],
    [1, 2],
    ["hv"],
    ["igd+"],
    ["count"],
    ["x", 1],
    [[20, 300]],
    {},
    {"x": 1},
    {"pop_size": [20, 300]},
)


def key_paths(node, prefix=()):
    """Every key path of the document, parents before children."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield prefix + (key,)
            yield from key_paths(value, prefix + (key,))


PATHS = list(key_paths(SHIPPED))


@st.composite
def documents(draw):
    raw = copy.deepcopy(SHIPPED)
    path = draw(st.sampled_from(PATHS))
    parent = raw
    for key in path[:-1]:
        parent = parent[key]
    how = draw(st.sampled_from(("missing", "value", "unknown key", "number")))
    if how == "missing":
        del parent[path[-1]]
    elif how == "unknown key":
        target = parent[path[-1]] if isinstance(parent[path[-1]], dict) else parent
        target[draw(st.sampled_from(("extra", "trails", "Seeds", "0")))] = draw(st.sampled_from(ODD_VALUES))
    elif how == "number":
        parent[path[-1]] = draw(st.integers(-(10**6), 10**6) | st.floats(allow_nan=True, allow_infinity=True))
    else:
        parent[path[-1]] = copy.deepcopy(draw(st.sampled_from(ODD_VALUES)))
    if draw(st.integers(0, 30)) == 0:  # now and then not a mapping at all
        raw = draw(st.sampled_from(([], "profile: quick", 5, None)))
    return path, how, raw


def same(parsed, written) -> bool:
    """Equal, of the same kind (a bool stays a bool, a text stays a text), lists as tuples or lists."""
    if isinstance(written, bool) or isinstance(parsed, bool):
        return type(parsed) is type(written) and parsed == written
    if isinstance(written, str) or isinstance(parsed, str):
        return type(parsed) is type(written) and parsed == written
    if isinstance(written, (list, tuple)):
        return (
            isinstance(parsed, (list, tuple))
            and len(parsed) == len(written)
            and all(same(p, w) for p, w in zip(parsed, written))
        )
    if isinstance(written, dict):
        return (
            isinstance(parsed, dict)
            and parsed.keys() == written.keys()
            and all(same(parsed[k], written[k]) for k in written)
        )
    return parsed == written


def assert_settings_are_the_file(params, raw):
    _, merged = merged_sections(raw)
    checks = [(params.algorithms, raw.get("algorithms")), (params.mode, raw.get("mode"))]
    for section, parsed in (
        ("instances", params.instances),
        ("reference", params.reference),
        ("tuning", params.tuning),
        ("evaluation", params.evaluation),
        ("report", params.report),
    ):
        written = dict(merged[section])
        if section == "instances":
            written.update(merged[section].get("generated") or {})
        for name, value in vars(parsed).items():
            checks.append((value, written.get(name)))
    for parsed, written in checks:
        if written is not None:
            assert same(parsed, written), (parsed, written)


@settings(max_examples=400, deadline=None)
@given(documents())
def test_a_malformed_params_file_is_refused_in_one_line_or_read_as_it_is(document):
    path, how, raw = document
    file = FOLDER / "params.yaml"
    file.write_text(yaml.safe_dump(raw))
    try:
        params = load(file)
    except InputError as error:
        message = str(error)
        assert message.startswith(f"{file}: ") and "\n" not in message, (path, how, message)
        assert "np." not in message and "Traceback" not in message
        return
    assert_settings_are_the_file(params, raw)


def test_the_shipped_file_is_read_as_it_is():
    assert_settings_are_the_file(load(Path(__file__).resolve().parents[2] / "params.yaml"), SHIPPED)
