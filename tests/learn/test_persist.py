"""The JSON model format (workbench.learn.persist): values and dtypes round-trip, clear errors."""

import json

import numpy as np
import pytest
from sklearn.base import BaseEstimator

from workbench.learn.persist import JsonModel, ModelFileError


class Toy(JsonModel, BaseEstimator):
    _fitted_attributes = ("w_",)

    def __init__(self, alpha=1.0, random_state=None, names=("a",)):
        self.alpha, self.random_state, self.names = alpha, random_state, names

    def fit(self):
        self.w_ = np.array([[0.1, 1 / 3], [np.pi, -1e-300]])
        self.counts_ = np.arange(6, dtype=np.int32).reshape(2, 3)
        self.mask_ = np.array([True, False])
        self.empty_ = np.zeros((0, 3), np.float32)
        self.range_ = (0.5, 2.0)
        self.n_iter_ = np.int64(7)
        self.ok_ = True
        self._private = "not saved"
        return self


def test_round_trip_keeps_values_dtypes_shapes_and_tuples(tmp_path):
    m = Toy(alpha=0.25, random_state=3, names=["x", "y"]).fit()
    path = m.save(tmp_path / "toy.json")
    doc = json.loads(path.read_text())
    assert doc["format"] == "workbench.Toy/1" and "_private" not in doc["fitted"]
    back = Toy.load(path)
    assert back.get_params() == m.get_params()
    for k in ("w_", "counts_", "mask_", "empty_"):
        a, b = getattr(m, k), getattr(back, k)
        assert a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b)
    assert back.range_ == (0.5, 2.0) and isinstance(back.range_, tuple)
    assert back.n_iter_ == 7 and back.ok_ is True and not hasattr(back, "_private")


def test_random_state_object_is_stored_as_null(tmp_path):
    m = Toy(random_state=np.random.RandomState(0)).fit()
    assert Toy.load(m.save(tmp_path / "t.json")).random_state is None


@pytest.mark.parametrize("text, match", [
    ("not json", r"not a JSON model file"),
    ('{"format": "workbench.Toy/0", "params": {}, "fitted": {}}',
     r"'workbench\.Toy/0' found, 'workbench\.Toy/1' expected \(an older"),
    ('{"format": "workbench.Toy/2", "params": {}, "fitted": {}}',
     r"'workbench\.Toy/2' found, 'workbench\.Toy/1' expected \(written by"),
    ('{"format": "workbench.Other/1", "params": {}, "fitted": {}}',
     r"not a saved Toy: format tag 'workbench\.Other/1' found"),
    ('[1, 2]', r"not a saved Toy: format tag None found"),
    ('{"format": "workbench.Toy/1", "params": {"beta": 1}, "fitted": {"w_": 1}}', r"params do not fit Toy"),
    ('{"format": "workbench.Toy/1", "params": {}, "fitted": {}}', r"fitted\.w_: missing"),
    ('{"format": "workbench.Toy/1", "params": {}, "fitted": {"w_": 1, "w": 2}}', r"fitted\.w: not a learned"),
])
def test_bad_files_are_refused_with_the_file_named(tmp_path, text, match):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(ModelFileError, match=match) as err:
        Toy.load(path)
    assert str(err.value).startswith(str(path)) and err.value.expected == "workbench.Toy/1"
