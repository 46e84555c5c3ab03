"""One JSON file format for every learner (no pickle).

A model file is one JSON object::

    {"format": "workbench.<ClassName>/<version>",
     "params": {...},     # get_params(deep=False), the constructor's hyper-parameters
     "fitted": {...}}     # every learned attribute (public, name ending in "_")

Values are JSON numbers, strings, booleans, null, lists and objects; a numpy array is stored as
``{"__ndarray__": nested lists, "dtype": "float64", "shape": [...]}`` and comes back with its
dtype and shape, a tuple as ``{"__tuple__": [...]}``. Floats are written with ``repr`` precision,
so a loaded model predicts exactly what the saved one did. A ``random_state`` that is not an int
(a ``RandomState`` object) is stored as null: the fitted model is kept, refitting it is then not
reproducible.

``load`` refuses a file of another class, of a newer format version (written by a newer
workbench) or of an older one (a layout this version does not read) with a ``ModelFileError``
naming the file, the tag found and the tag expected.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
from sklearn.utils.validation import check_is_fitted

_TAG = re.compile(r"workbench\.(?P<name>[A-Za-z_][A-Za-z0-9_]*)/(?P<version>[0-9]+)")


class ModelFileError(ValueError):
    """A model file is not JSON, or its format tag is not the one the loading class reads."""

    def __init__(self, path, message: str, found=None, expected: str | None = None):
        super().__init__(f"{path}: {message}")
        self.path, self.found, self.expected = path, found, expected


def _encode(value, name: str):
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "biuf":
            raise TypeError(f"{name}: a {value.dtype} array cannot be saved as JSON")
        return {"__ndarray__": value.tolist(), "dtype": value.dtype.str, "shape": list(value.shape)}
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, tuple):
        return {"__tuple__": [_encode(v, f"{name}[{i}]") for i, v in enumerate(value)]}
    if isinstance(value, list):
        return [_encode(v, f"{name}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, dict):
        if not all(isinstance(k, str) for k in value):
            raise TypeError(f"{name}: only dicts with str keys can be saved as JSON")
        return {k: _encode(v, f"{name}.{k}") for k, v in value.items()}
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise TypeError(f"{name}: a {type(value).__name__} cannot be saved as JSON")


def _decode(value):
    if isinstance(value, list):
        return [_decode(v) for v in value]
    if isinstance(value, dict):
        if "__ndarray__" in value:
            return np.asarray(value["__ndarray__"], dtype=np.dtype(value["dtype"])).reshape(value["shape"])
        if "__tuple__" in value:
            return tuple(_decode(v) for v in value["__tuple__"])
        return {k: _decode(v) for k, v in value.items()}
    return value


class JsonModel:
    """Mixin of the learners (with ``sklearn.base.BaseEstimator``): ``save(path)`` and
    ``load(path)`` in the JSON format of this module, format tag ``workbench.<ClassName>/<version>``.

    A subclass sets ``_format_version`` (raise it when the meaning or layout of its saved
    attributes changes) and ``_fitted_attributes`` (the learned attributes ``check_is_fitted``
    requires), and may override ``_check_loaded`` to validate what a file restored.
    """

    _format_version: int = 1
    _fitted_attributes: tuple[str, ...] = ()

    @classmethod
    def format_tag(cls) -> str:
        """The format tag of this class's model files, e.g. ``"workbench.SEDS/1"``."""
        return f"workbench.{cls.__name__}/{cls._format_version}"

    def _check_fitted(self) -> None:
        """``sklearn.exceptions.NotFittedError`` unless fitted (or loaded)."""
        check_is_fitted(self, list(self._fitted_attributes) or None)

    def _learned(self) -> dict:
        return {k: v for k, v in vars(self).items() if k.endswith("_") and not k.startswith("_")}

    def save(self, path) -> Path:
        """Write the hyper-parameters and the learned attributes to ``path`` (JSON).

        Parameters
        ----------
        path : str or Path
            File to write (replaced if it exists).

        Returns
        -------
        path : Path
            The file written.

        Raises
        ------
        sklearn.exceptions.NotFittedError
            Before ``fit`` (or ``load``).
        """
        self._check_fitted()
        params = self.get_params(deep=False)
        if "random_state" in params and not (params["random_state"] is None
                                            or isinstance(params["random_state"], (int, np.integer))):
            params["random_state"] = None  # a RandomState object: keep the fitted model only
        doc = {"format": self.format_tag(), "params": _encode(params, "params"),
               "fitted": _encode(self._learned(), "fitted")}
        path = Path(path)
        path.write_text(json.dumps(doc))
        return path

    @classmethod
    def load(cls, path):
        """A model saved by ``save``.

        Parameters
        ----------
        path : str or Path
            A file written by ``save`` of this class.

        Returns
        -------
        model : an instance of this class, fitted.

        Raises
        ------
        ModelFileError
            The file is not JSON, holds another class's model, was written by a newer format
            version or holds an older layout (the message names the file, the tag found and the
            tag expected).
        """
        expected = cls.format_tag()
        try:
            doc = json.loads(Path(path).read_text())
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ModelFileError(path, f"not a JSON model file ({exc}); expected format tag "
                                       f"{expected!r}", None, expected) from exc
        found = doc.get("format") if isinstance(doc, dict) else None
        match = _TAG.fullmatch(found) if isinstance(found, str) else None
        if match is None or match["name"] != cls.__name__:
            raise ModelFileError(path, f"not a saved {cls.__name__}: format tag {found!r} found, "
                                       f"{expected!r} expected", found, expected)
        version = int(match["version"])
        if version != cls._format_version:
            why = ("written by a newer workbench" if version > cls._format_version
                   else "an older layout this workbench does not read: fit the model again")
            raise ModelFileError(path, f"format tag {found!r} found, {expected!r} expected ({why})",
                                 found, expected)
        if not isinstance(doc.get("params"), dict) or not isinstance(doc.get("fitted"), dict):
            raise ModelFileError(path, f"a {found} file without its 'params' and 'fitted' objects",
                                 found, expected)
        try:
            model = cls(**_decode(doc["params"]))
        except TypeError as exc:
            raise ModelFileError(path, f"params do not fit {cls.__name__} ({exc})", found,
                                 expected) from exc
        for key, value in _decode(doc["fitted"]).items():
            if not key.endswith("_") or key.startswith("_"):
                raise ModelFileError(path, f"fitted: {key!r} is not a learned attribute", found,
                                     expected)
            setattr(model, key, value)
        missing = [a for a in cls._fitted_attributes if not hasattr(model, a)]
        if missing:
            raise ModelFileError(path, f"fitted: missing {', '.join(missing)}", found, expected)
        try:
            model._check_loaded()
        except ValueError as exc:
            raise ModelFileError(path, f"inconsistent model ({exc})", found, expected) from exc
        return model

    def _check_loaded(self) -> None:
        """Validate the restored learned attributes (raise ValueError); nothing by default."""


def load_model(path, classes):
    """A model saved by ``save`` of any of ``classes``, chosen by the file's format tag (e.g. an
    action's dynamical system, a SEDS or an LPVDS).

    Raises
    ------
    ModelFileError
        The file is not JSON, or its tag names none of the classes (or a version they do not read).
    """
    names = ", ".join(repr(c.format_tag()) for c in classes)
    try:
        doc = json.loads(Path(path).read_text())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ModelFileError(path, f"not a JSON model file ({exc}); expected one of {names}", None, names) from exc
    found = doc.get("format") if isinstance(doc, dict) else None
    match = _TAG.fullmatch(found) if isinstance(found, str) else None
    for cls in classes:
        if match is not None and match["name"] == cls.__name__:
            return cls.load(path)
    raise ModelFileError(path, f"format tag {found!r} found, one of {names} expected", found, names)
