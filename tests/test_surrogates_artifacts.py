"""Saved surrogates load only from arrays and JSON; a corrupt or mismatched file is a clear ArtifactError."""

from __future__ import annotations

import json
import pickle
import shutil

import numpy as np
import pytest
import torch

from hydrobearing.errors import ArtifactError
from hydrobearing.surrogates import BearingSurrogate, load
from hydrobearing.surrogates._io import sha256, write_manifest
from hydrobearing.surrogates.synthetic import synthetic_frame


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    frame = synthetic_frame(300, seed=4)
    root = tmp_path_factory.mktemp("models")
    nn = BearingSurrogate("nn", {"hidden_layers": [8], "max_epochs": 3, "device": "cpu"}).fit(frame)
    pce = BearingSurrogate("pce", {"orders": [2], "solvers": ["lstsq"]}).fit(frame)
    return {"nn": nn.save(root / "nn"), "pce": pce.save(root / "pce")}


@pytest.fixture
def copy(saved, tmp_path):
    def make(kind):
        target = tmp_path / kind
        shutil.copytree(saved[kind], target)
        return target

    return make


def _rewrite_checksum(directory, meta_name, key, data_name):
    meta = json.loads((directory / meta_name).read_text())
    meta[key] = sha256(directory / data_name)
    (directory / meta_name).write_text(json.dumps(meta))
    _reseal(directory)


def _reseal(directory):
    # An attacker who can write the files can rewrite the manifest too: the checks behind it must hold alone.
    write_manifest(directory)


class _Exploit:
    """An object whose unpickling would run code: the loader must never get that far."""

    def __reduce__(self):
        return (exec, ("open('PWNED', 'w').write('x')",))


def test_saved_files_are_json_and_arrays_only(saved):
    names = sorted(p.name for p in saved["pce"].iterdir())
    assert names == ["checksums.json", "pce.json", "pce_arrays.npz", "surrogate.json"]
    with np.load(saved["pce"] / "pce_arrays.npz", allow_pickle=False) as data:
        assert data["exponents"].dtype == np.int64
    assert sorted(p.name for p in saved["nn"].iterdir()) == [
        "checksums.json",
        "nn.json",
        "nn_weights.pt",
        "surrogate.json",
    ]
    state = torch.load(saved["nn"] / "nn_weights.pt", weights_only=True)
    assert all(isinstance(v, torch.Tensor) for v in state.values())


def test_truncated_weights_are_refused_by_checksum(copy):
    d = copy("nn")
    data = (d / "nn_weights.pt").read_bytes()
    (d / "nn_weights.pt").write_bytes(data[: len(data) // 2])
    with pytest.raises(ArtifactError, match="corrupt or was changed after saving"):
        load(d)  # the manifest sees it first
    _reseal(d)
    with pytest.raises(ArtifactError, match="corrupt or was replaced"):
        load(d)  # and nn.json's own checksum behind it


def test_pickled_code_in_the_weights_is_never_run(copy, tmp_path, monkeypatch):
    d = copy("nn")
    monkeypatch.chdir(tmp_path)
    with open(d / "nn_weights.pt", "wb") as fh:
        pickle.dump({"0.weight": _Exploit()}, fh, protocol=2)
    _rewrite_checksum(d, "nn.json", "weights_sha256", "nn_weights.pt")  # an attacker can fix the checksum
    with pytest.raises(ArtifactError, match="cannot read network weights"):
        load(d)
    assert not (tmp_path / "PWNED").exists()


def test_torch_zip_with_an_object_is_refused_by_weights_only(copy, tmp_path, monkeypatch):
    d = copy("nn")
    monkeypatch.chdir(tmp_path)
    torch.save({"0.weight": _Exploit()}, d / "nn_weights.pt")
    _rewrite_checksum(d, "nn.json", "weights_sha256", "nn_weights.pt")
    with pytest.raises(ArtifactError, match="cannot read network weights"):
        load(d)
    assert not (tmp_path / "PWNED").exists()


def test_weights_of_another_architecture_are_refused(copy):
    d = copy("nn")
    torch.save({"0.weight": torch.zeros(3, 3), "0.bias": torch.zeros(3)}, d / "nn_weights.pt")
    _rewrite_checksum(d, "nn.json", "weights_sha256", "nn_weights.pt")
    with pytest.raises(ArtifactError, match="do not match the architecture"):
        load(d)


def test_pce_arrays_of_the_wrong_shape_are_refused(copy):
    d = copy("pce")
    with open(d / "pce_arrays.npz", "wb") as fh:
        np.savez(fh, exponents=np.zeros((5, 2), dtype=np.int64), coefficients=np.zeros((5, 10)))
    _rewrite_checksum(d, "pce.json", "arrays_sha256", "pce_arrays.npz")
    with pytest.raises(ArtifactError, match=r"do not match pce\.json"):
        load(d)


def test_pce_arrays_holding_objects_are_refused(copy):
    d = copy("pce")
    with open(d / "pce_arrays.npz", "wb") as fh:
        np.savez(fh, exponents=np.array([_Exploit()], dtype=object), coefficients=np.zeros(1))
    _rewrite_checksum(d, "pce.json", "arrays_sha256", "pce_arrays.npz")
    with pytest.raises(ArtifactError, match="malformed"):
        load(d)


def test_missing_or_foreign_metadata_is_refused(copy, tmp_path):
    d = copy("pce")
    (d / "surrogate.json").write_text("{not json")
    _reseal(d)
    with pytest.raises(ArtifactError, match="not valid JSON"):
        load(d)
    (d / "surrogate.json").write_text(json.dumps({"format": "something-else/1"}))
    _reseal(d)
    with pytest.raises(ArtifactError, match=r"is not a hydrobearing\.surrogate/1 artifact"):
        BearingSurrogate.load(d)
    (d / "pce.json").unlink()
    _reseal(d)
    with pytest.raises(ArtifactError):
        BearingSurrogate.load(d)
    with pytest.raises(ArtifactError, match="no surrogate at"):
        load(tmp_path / "does-not-exist")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ArtifactError, match="holds no hydrobearing surrogate"):
        load(tmp_path / "empty")


def test_metadata_that_disagrees_with_the_regressor_is_refused(copy):
    d = copy("nn")
    meta = json.loads((d / "surrogate.json").read_text())
    meta["outputs"] = meta["outputs"][:-1]
    meta["targets"] = meta["targets"][:-1]
    (d / "surrogate.json").write_text(json.dumps(meta))
    _reseal(d)
    with pytest.raises(ArtifactError, match="outputs"):
        load(d)
