"""Writers stay inside their folder (issue 24, class 2): names from params.yaml are plain file
names, a symbolic link planted in a folder a writer fills is replaced rather than followed, and a
temporary name fits the 255-byte limit whatever the output's legal name."""

import os

import pytest

from flyover.cli import main
from flyover.core.errors import InputError
from flyover.core.io import NAME_MAX, atomic_path, write_json
from flyover.instances import load, save
from tests.conftest import tiny_instance


def one_line(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_a_symlink_planted_in_the_dataset_folder_is_replaced_and_its_target_kept(tmp_path, capsys):
    """Defect 14: `instances dataset --out DIR` overwrote the target of DIR/TestCase1_1.mat."""
    from flyover.instances import dataset

    other = tmp_path / "thesis.tex"
    other.write_text("mine")
    out = tmp_path / "dataset"
    out.mkdir()
    (out / "TestCase1_1.mat").symlink_to(other)
    dataset.write(out, ["TestCase1_1"])
    assert other.read_text() == "mine"
    assert not (out / "TestCase1_1.mat").is_symlink()
    assert load(out / "TestCase1_1.mat") == dataset.rebuild("TestCase1_1")


def test_a_writer_told_not_to_follow_links_replaces_the_link(tmp_path):
    other = tmp_path / "other.json"
    other.write_text("keep")
    link = tmp_path / "data.json"
    link.symlink_to(other)
    write_json(link, {"a": 1}, follow_links=False)
    assert other.read_text() == "keep" and not link.is_symlink() and link.read_text() == '{\n "a": 1\n}\n'


@pytest.mark.parametrize("length", [250, NAME_MAX])
def test_a_legal_long_name_is_written(tmp_path, length):
    """Defect 15: a 250-byte name gave "File name too long" (the temporary name was longer)."""
    target = tmp_path / ("x" * (length - 4) + ".mat")
    save(tiny_instance(1), target)
    assert load(target).shape == (4, 4)
    assert [p.name for p in tmp_path.iterdir()] == [target.name]


def test_a_long_multibyte_name_keeps_its_temporary_within_the_limit(tmp_path):
    target = tmp_path / ("é" * 125 + ".json")  # 255 bytes
    with atomic_path(target) as tmp:
        assert len(os.fsencode(tmp.name)) <= NAME_MAX
        tmp.write_text("{}")
    assert target.read_text() == "{}"


@pytest.mark.parametrize("name", ["../../../x/y", "a/b", "..", ".", "", "a\\b", "x" * 201, "nul\0l"])
def test_public_names_that_are_not_plain_file_names_are_refused_up_front(name):
    """Defect 13: `public: ["../../../x/y"]` made the instances stage write x/y.mat outside the project."""
    import copy

    import yaml

    from flyover.pipeline.params import parse
    from tests.pipeline.test_plan import ROOT

    raw = copy.deepcopy(yaml.safe_load((ROOT / "params.yaml").read_text()))
    raw["profiles"]["quick"]["instances"]["public"] = ["TestCase1_1", name]
    with pytest.raises(InputError, match="is not a plain file name") as caught:
        parse(raw, "quick")
    assert len(str(caught.value)) < 300


def test_a_plain_name_is_accepted():
    import copy

    import yaml

    from flyover.pipeline.params import parse
    from tests.pipeline.test_plan import ROOT

    raw = copy.deepcopy(yaml.safe_load((ROOT / "params.yaml").read_text()))
    raw["profiles"]["quick"]["instances"]["public"] = ["TestCase1_1", "My City-2.v3"]
    assert parse(raw, "quick").instances.public == ("TestCase1_1", "My City-2.v3")


def test_the_instances_stage_copies_public_files_through_the_atomic_writer(tmp_path, monkeypatch):
    """The instances stage copied a public file with a plain copyfile (half a file on a full disk,
    through any link planted in its folder)."""
    import copy

    from flyover.pipeline.params import parse
    from flyover.pipeline.stages import instances
    from tests.pipeline.test_stages import RAW

    monkeypatch.chdir(tmp_path)
    calls = []
    real = instances.copy_file
    monkeypatch.setattr(instances, "copy_file", lambda *a, **k: calls.append(k) or real(*a, **k))
    public = tmp_path / "public"
    public.mkdir()
    save(tiny_instance(2), public / "Mine.mat")
    raw = copy.deepcopy(RAW)
    raw["instances"]["public_dir"] = str(public)
    raw["profiles"]["tiny"]["instances"].update(public=["Mine"], generated={}, reconstructed={})
    index = instances.build(parse(raw, "tiny"))
    assert calls == [{"follow_links": False}]
    assert [e.name for e in index.instances] == ["Mine"]


@pytest.mark.parametrize(
    "address, good",
    [
        ("tcp://127.0.0.1:8786", True),
        ("tls://scheduler.lab.example:8786", True),
        ("localhost:8786", True),
        ("tcp://[::1]:8786", True),
        ("inproc://x", False),
        ("ucx://host:1", False),
        ("tcp://host", False),
        ("tcp://host:99999", False),
        ("/tmp/dask.sock", False),
        ("tcp://host:8786/../x", False),
        ("tcp://" + "h" * 5000 + ":1", False),
    ],
)
def test_the_dask_scheduler_setting_must_be_a_tcp_or_tls_address(address, good):
    """`tuning.dask_scheduler` accepted any text (it reached Dask, which exchanges pickled data)."""
    import copy

    import yaml

    from flyover.pipeline.params import parse
    from tests.pipeline.test_plan import ROOT

    raw = copy.deepcopy(yaml.safe_load((ROOT / "params.yaml").read_text()))
    raw["tuning"]["dask_scheduler"] = address
    if good:
        assert parse(raw, "quick").tuning.dask_scheduler == address
    else:
        with pytest.raises(InputError, match="is not a scheduler address") as caught:
            parse(raw, "quick")
        assert len(str(caught.value)) < 300
