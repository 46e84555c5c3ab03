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
naming the file, the tag found and the tag expected; and a truncated or edited file (not JSON, a
parameter or learned attribute missing, of the wrong type or shape) naming the file and the field
(``params.n_components``, ``fitted.means_``). ``read_json`` gives the same errors for the other
JSON files a model directory holds (indexes, action files). ``ModelFileError`` is a
``WorkbenchError``: a `workbench` command prints it on one line and exits 2.
"""

from __future__ import annotations

import inspect
import json
import re
from pathlib import Path

import numpy as np
from sklearn.utils.validation import check_is_fitted

from workbench.errors import WorkbenchError

_TAG = re.compile(r"workbench\.(?P<name>[A-Za-z_][A-Za-z0-9_]*)/(?P<version>[0-9]+)")


class ModelFileError(WorkbenchError, ValueError):
    """A model file is not JSON, its format tag is not the one the loading class reads, or a field
    of it is missing or malformed (the message names the file and the field)."""

    def __init__(self, path, message: str, found=None, expected: str | None = None):
        super().__init__(f"{path}: {message}")
        self.path, self.message, self.found, self.expected = path, message, found, expected

    def __reduce__(self):  # raised in a worker process, it comes back whole
        return type(self), (self.path, self.message, self.found, self.expected)


def read_json(path, what: str = "JSON file", expected: str | None = None):
    """The JSON document of ``path``; a ModelFileError naming the file if it is missing, unreadable
    or not JSON (e.g. truncated). ``expected``: the format tag the error reports."""
    try:
        return json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise ModelFileError(path, f"no such file (expected a {what})", None, expected) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ModelFileError(path, f"not a {what} ({type(exc).__name__}: {exc}; truncated or "
                                   f"edited?)", None, expected) from None


_JSON_TYPES = {dict: "an object", list: "a list", str: "a string", int: "an integer", float: "a number",
               bool: "true or false"}


def field_of(doc, path, key: str, kind: type, where: str = ""):
    """``doc[key]``, checked to be of ``kind`` (int accepted for float); a ModelFileError naming the
    file and the field (``where`` + key) if it is missing or of another type."""
    name = f"{where}{key}"
    if not isinstance(doc, dict) or key not in doc:
        raise ModelFileError(path, f"{name}: missing (expected {_JSON_TYPES.get(kind, kind.__name__)})")
    value = doc[key]
    ok = (isinstance(value, (int, float)) and not isinstance(value, bool) if kind is float
          else isinstance(value, int) and not isinstance(value, bool) if kind is int else isinstance(value, kind))
    if not ok:
        raise ModelFileError(path, f"{name}: expected {_JSON_TYPES.get(kind, kind.__name__)}, got {value!r:.60}")
    return value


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


def _decode(value, name: str = ""):
    """The value ``_encode`` wrote; ValueError naming the field (``name``) if it is malformed."""
    if isinstance(value, list):
        return [_decode(v, f"{name}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, dict):
        if "__ndarray__" in value:
            try:
                dtype = np.dtype(value["dtype"])
                if dtype.kind not in "biuf":
                    raise TypeError(f"dtype {dtype} is not numeric")
                return np.asarray(value["__ndarray__"], dtype=dtype).reshape(value["shape"])
            except (KeyError, TypeError, ValueError) as exc:
                raise ValueError(f"{name}: expected {{__ndarray__: nested lists of numbers, dtype, shape}} "
                                 f"({type(exc).__name__}: {exc})") from None
        if "__tuple__" in value:
            if not isinstance(value["__tuple__"], list):
                raise ValueError(f"{name}: expected {{__tuple__: a list}}")
            return tuple(_decode(v, f"{name}[{i}]") for i, v in enumerate(value["__tuple__"]))
        return {k: _decode(v, f"{name}.{k}") for k, v in value.items()}
    return value


def _check_params(cls, params: dict, path, found, expected) -> None:
    """Every saved parameter one of the constructor's and of its default's JSON type (a default of
    None or of another kind accepts anything; a parameter left out takes its default, as for a file
    saved before it existed); a ModelFileError naming the first that is not."""
    signature = inspect.signature(cls.__init__)
    defaults = {n: p.default for n, p in signature.parameters.items() if n != "self"}
    for name, value in params.items():
        if name not in defaults:
            raise ModelFileError(path, f"params.{name}: params do not fit {cls.__name__} (no such parameter; "
                                       f"it has {', '.join(defaults)})", found, expected)
        kind = next((t for t in (bool, int, float, str) if type(defaults[name]) is t), None)
        if kind is not None and value is not None:
            try:
                field_of(params, path, name, kind, "params.")
            except ModelFileError as exc:
                raise ModelFileError(path, exc.message, found, expected) from None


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
        doc = read_json(path, f"JSON model file of format {expected!r}", expected)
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
        try:
            params, fitted = (field_of(doc, path, key, dict) for key in ("params", "fitted"))
        except ModelFileError as exc:
            raise ModelFileError(path, exc.message, found, expected) from None
        try:
            params = {k: _decode(v, f"params.{k}") for k, v in params.items()}
            fitted = {k: _decode(v, f"fitted.{k}") for k, v in fitted.items()}
        except ValueError as exc:
            raise ModelFileError(path, str(exc), found, expected) from None
        _check_params(cls, params, path, found, expected)
        try:
            model = cls(**params)
        except (TypeError, ValueError) as exc:
            raise ModelFileError(path, f"params do not fit {cls.__name__} ({exc})", found,
                                 expected) from exc
        for key, value in fitted.items():
            if not key.endswith("_") or key.startswith("_"):
                raise ModelFileError(path, f"fitted.{key}: not a learned attribute", found,
                                     expected)
            setattr(model, key, value)
        for name in cls._fitted_attributes:
            if name not in fitted:
                raise ModelFileError(path, f"fitted.{name}: missing", found, expected)
            value = fitted[name]
            numeric = (isinstance(value, np.ndarray) and value.dtype.kind in "biuf"
                       or isinstance(value, (int, float)) and not isinstance(value, bool))
            if not numeric:
                raise ModelFileError(path, f"fitted.{name}: expected a numeric array or number, got "
                                           f"{type(value).__name__}", found, expected)
        try:
            model._check_loaded()
        except (ValueError, TypeError, IndexError, AttributeError) as exc:
            raise ModelFileError(path, f"fitted: inconsistent model ({exc})", found, expected) from exc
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
    doc = read_json(path, f"JSON model file (one of {names})", names)
    found = doc.get("format") if isinstance(doc, dict) else None
    match = _TAG.fullmatch(found) if isinstance(found, str) else None
    for cls in classes:
        if match is not None and match["name"] == cls.__name__:
            return cls.load(path)
    raise ModelFileError(path, f"format tag {found!r} found, one of {names} expected", found, names)
