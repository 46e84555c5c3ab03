"""One scikit-learn estimator contract for every learner: get_params / set_params / clone,
hyper-parameters checked in fit, NotFittedError before fit, JSON save / load (one format tag
spelling), no global logging side effects."""

from __future__ import annotations

import json
import logging

import numpy as np
import pytest
from sklearn.base import BaseEstimator, clone
from sklearn.exceptions import NotFittedError

from workbench.control.stiffness import StiffnessProfile
from workbench.learn.baselines import GMRSequence, LWRSequence
from workbench.learn.coupled import CoupledGMR
from workbench.learn.hmm import SkillHMM
from workbench.learn.lpvds import LPVDS
from workbench.learn.persist import JsonModel, ModelFileError
from workbench.learn.seds import SEDS

SEQUENCES = [[12, 5, 2, 3, 1, 5], [12, 5, 3, 2, 1, 5], [12, 5, 2, 3, 1, 1, 5]]


def _spirals(n=3, T=40, d=2, seed=0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, T)
    out = []
    for _ in range(n):
        r, a = rng.uniform(2.0, 3.0) * np.exp(-4.0 * t), rng.uniform(0, 2 * np.pi) + 2 * t
        x = np.column_stack([r * np.cos(a), r * np.sin(a)] + [r * 0.5] * (d - 2))
        out.append(x - x[-1])
    return out


def _forces(motions, seed=1):
    rng = np.random.default_rng(seed)
    return [np.cumsum(rng.normal(0, 1, m.shape), axis=0) for m in motions]


STATES = _spirals()
MOTIONS = _spirals(d=3)
QUERY_X = np.random.default_rng(2).uniform(-3, 3, (20, 2))
PROGRESS = np.linspace(0.0, 3.0, 15)


# name -> (unfitted estimator, fit(est), predictions(est) -> list of arrays, unfitted calls, bad param)
CASES = {
    "SEDS": (lambda: SEDS(n_components=2, max_iter=20, random_state=0),
             lambda m: m.fit(STATES, dt=0.1),
             lambda m: [m.predict(QUERY_X), m.rollout(QUERY_X[0], 0.1, 5), m.responsibilities(QUERY_X)],
             lambda m: [lambda: m.predict(QUERY_X), lambda: m.rollout(QUERY_X[0], 0.1, 5),
                        lambda: m.responsibilities(QUERY_X), lambda: m.is_stable()],
             ("eps", 0.0)),
    "LPVDS": (lambda: LPVDS(n_components=2, random_state=0),
              lambda m: m.fit(STATES, dt=0.1),
              lambda m: [m.predict(QUERY_X), m.rollout(QUERY_X[0], 0.1, 5), m.responsibilities(QUERY_X)],
              lambda m: [lambda: m.predict(QUERY_X), lambda: m.rollout(QUERY_X[0], 0.1, 5),
                         lambda: m.responsibilities(QUERY_X), lambda: m.is_stable(), lambda: m.step(QUERY_X)],
              ("eps", 0.0)),
    "CoupledGMR": (lambda: CoupledGMR(n_components=2, random_state=0),
                   lambda m: m.fit(STATES, [np.linalg.norm(s, axis=1, keepdims=True) ** 2 for s in STATES]),
                   lambda m: [*m.predict(PROGRESS, return_cov=True), *m.band(PROGRESS), m.infer(STATES[0])],
                   lambda m: [lambda: m.predict(PROGRESS), lambda: m.infer(STATES[0]),
                              lambda: m.band(PROGRESS), lambda: m.progress(STATES[0])],
                   ("n_init", 0)),
    "SkillHMM": (lambda: SkillHMM(n_states=5, n_iter=20, random_state=0),
                 lambda m: m.fit(SEQUENCES),
                 lambda m: [np.array(m.generate(7)), np.array(m.most_likely(7)), np.array(m.score(SEQUENCES))],
                 lambda m: [lambda: m.generate(7), lambda: m.most_likely(7), lambda: m.score(SEQUENCES)],
                 ("n_states", 0)),
    "GMRSequence": (lambda: GMRSequence(n_components=4, random_state=0),
                    lambda m: m.fit(SEQUENCES),
                    lambda m: [m.predict(np.arange(8)), np.array(m.generate(8))],
                    lambda m: [lambda: m.predict(np.arange(8)), lambda: m.generate(8)],
                    ("n_components", -1)),
    "LWRSequence": (lambda: LWRSequence(bandwidth=0.8),
                    lambda m: m.fit(SEQUENCES),
                    lambda m: [m.predict(np.arange(8)), np.array(m.generate(8))],
                    lambda m: [lambda: m.predict(np.arange(8)), lambda: m.generate(8)],
                    ("bandwidth", 0.0)),
    "StiffnessProfile": (lambda: StiffnessProfile(n_components=2, random_state=0),
                         lambda m: m.fit(MOTIONS, _forces(MOTIONS)),
                         lambda m: [*m.predict(PROGRESS, return_cov=True),
                                    m.factor(MOTIONS[0][3], None, None, None)],
                         lambda m: [lambda: m.predict(PROGRESS), lambda: m.infer(MOTIONS[0]),
                                    lambda: m.factor(MOTIONS[0][3], None, None, None)],
                         ("window", 0)),
}
NAMES = list(CASES)


@pytest.fixture(scope="module")
def fitted():
    return {name: case[1](case[0]()) for name, case in CASES.items()}


@pytest.mark.parametrize("name", NAMES)
def test_params_and_clone(name):
    est = CASES[name][0]()
    assert isinstance(est, BaseEstimator) and isinstance(est, JsonModel)
    params = est.get_params()
    assert vars(est) == params  # the constructor only stores its arguments
    twin = clone(est)
    assert twin is not est and twin.get_params() == params
    assert type(est)(**params).get_params() == params
    key = next(iter(params))
    twin.set_params(**{key: params[key]})
    assert twin.get_params() == params
    assert repr(est).startswith(type(est).__name__ + "(")


@pytest.mark.parametrize("name", NAMES)
def test_clone_of_a_fitted_model_is_unfitted_and_refits_the_same(name, fitted):
    make, fit, predict, unfitted_calls, _ = CASES[name]
    twin = clone(fitted[name])
    assert not [k for k in vars(twin) if k.endswith("_")]
    for a, b in zip(predict(fit(twin)), predict(fitted[name])):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("name", NAMES)
def test_unfitted_raises_not_fitted_error(name, tmp_path):
    est = CASES[name][0]()
    for call in CASES[name][3](est) + [lambda: est.save(tmp_path / "m.json")]:
        with pytest.raises(NotFittedError, match="not fitted"):
            call()
    assert not (tmp_path / "m.json").exists()


@pytest.mark.parametrize("name", NAMES)
def test_bad_hyper_parameter_is_named_in_fit(name):
    make, fit, *_, (param, value) = CASES[name]
    est = make().set_params(**{param: value})  # accepted by the constructor / set_params ...
    with pytest.raises(ValueError, match=rf"^{param}: expected"):  # ... refused by fit
        fit(est)


@pytest.mark.parametrize("name", NAMES)
def test_save_load_round_trip(name, fitted, tmp_path):
    model = fitted[name]
    cls = type(model)
    path = model.save(tmp_path / "m.json")
    doc = json.loads(path.read_text())
    assert doc["format"] == cls.format_tag() == f"workbench.{name}/{cls._format_version}"
    assert doc["params"] == json.loads(json.dumps(model.get_params()))
    back = cls.load(path)
    assert type(back) is cls and back.get_params() == model.get_params()
    learned = {k: v for k, v in vars(model).items() if k.endswith("_") and not k.startswith("_")}
    assert learned and set(learned) <= set(vars(back))
    for k, v in learned.items():
        w = getattr(back, k)
        assert type(w) is type(v), k
        if isinstance(v, np.ndarray):
            assert w.dtype == v.dtype and w.shape == v.shape, k
            np.testing.assert_array_equal(w, v)
        else:
            assert w == v, k
    for a, b in zip(CASES[name][2](model), CASES[name][2](back)):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("name", NAMES)
def test_wrong_class_or_newer_version_is_refused(name, fitted, tmp_path):
    model = fitted[name]
    cls = type(model)
    path = model.save(tmp_path / "m.json")
    doc = json.loads(path.read_text())
    other = next(n for n in NAMES if n != name)
    for tag, why in ((f"workbench.{other}/1", "not a saved"),
                     (f"workbench.{name}/{cls._format_version + 1}", "newer"),
                     (f"workbench.{name.lower()}/1", "not a saved")):
        bad = tmp_path / "bad.json"
        bad.write_text(json.dumps({**doc, "format": tag}))
        with pytest.raises(ModelFileError) as err:
            cls.load(bad)
        msg = str(err.value)
        assert str(bad) in msg and repr(tag) in msg and repr(cls.format_tag()) in msg and why in msg
        assert isinstance(err.value, ValueError) and err.value.found == tag
    # another class's file, as saved by that class
    other_model = fitted[other]
    with pytest.raises(ModelFileError, match=f"not a saved {name}"):
        cls.load(other_model.save(tmp_path / "other.json"))


def test_no_global_logging_side_effects():
    from workbench.eval.bleu import bleu

    names = ("hmmlearn", "hmmlearn.base", "sacrebleu", "")
    before = {n: logging.getLogger(n).level for n in names}
    SkillHMM(n_states=5, n_iter=5, random_state=0).fit(SEQUENCES)
    bleu([1, 2], [[1, 2, 3]], order=4, smoothing="none")
    assert {n: logging.getLogger(n).level for n in names} == before


def _edit(doc, where: str, key: str, value=None, delete: bool = False) -> dict:
    doc = json.loads(json.dumps(doc))
    if delete:
        del doc[where][key]
    else:
        doc[where][key] = value
    return doc


@pytest.mark.parametrize("name", NAMES)
def test_truncated_or_edited_files_name_the_file_and_field(name, fitted, tmp_path):
    """Issue 18 item 6: a truncated file, a learned attribute missing or of the wrong type, a broken
    array, a parameter of the wrong type: each a ModelFileError (a WorkbenchError: `workbench` prints
    it and exits 2) naming the file and the field."""
    from workbench.cli import user_error
    from workbench.errors import WorkbenchError

    model = fitted[name]
    cls = type(model)
    path = model.save(tmp_path / "m.json")
    text = path.read_text()
    doc = json.loads(text)
    attr = cls._fitted_attributes[0]
    int_param = next(k for k, v in doc["params"].items() if type(v) is int)
    cases = [(text[: len(text) // 2], "truncated"),
             (_edit(doc, "fitted", attr, "oops"), f"fitted.{attr}: expected a numeric array"),
             (_edit(doc, "fitted", attr, delete=True), f"fitted.{attr}: missing"),
             (_edit(doc, "fitted", attr, {"__ndarray__": [[1]], "dtype": "nope", "shape": [1]}), f"fitted.{attr}: expected"),
             (_edit(doc, "params", int_param, "three"), f"params.{int_param}: expected an integer"),
             (_edit(doc, "params", "colour", 1), "params.colour: params do not fit")]
    for content, match in cases:
        bad = tmp_path / "bad.json"
        bad.write_text(content if isinstance(content, str) else json.dumps(content))
        with pytest.raises(ModelFileError) as err:
            cls.load(bad)
        assert str(err.value).startswith(f"{bad}: ") and match in str(err.value), (match, str(err.value))
        assert isinstance(err.value, WorkbenchError) and user_error(err.value, "evaluate", None) == str(err.value)
