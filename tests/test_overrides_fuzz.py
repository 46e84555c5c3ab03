"""Generated Hydra override sets for `workbench record` (issue 18, item 6): each gives a composed
config that passes the pre-run check, or our one-line error (``workbench.cli.user_error``: what
`workbench` prints before it exits 2), never a traceback.

Keys come from the composed structured config (every leaf), values of every JSON/Hydra type and of
wrong ranges, keys with typos, ``+``/``++``/``~`` prefixes, and the config groups' options (real and
misspelt). A full Hydra compose costs ~1-3 s here, so the examples run through the same steps at
less cost (``fast_check``): the config of their group options is composed once by Hydra's
``compose`` (cached), and the key=value overrides are parsed by Hydra's override parser and applied
by Hydra's own ``_apply_overrides_to_config`` (what ``compose`` does after the defaults list), then
``workbench.cli.check_composed``. ``test_the_fast_path_agrees_with_precheck`` checks on generated
examples that it says what ``workbench.cli.precheck`` (the real path) says, and a few real
subprocess runs check the exit code (marked slow: ~8 s each). ``make test`` runs ``FUZZ_EXAMPLES`` (300) examples; the
10,000 of the issue: ``WORKBENCH_FUZZ_EXAMPLES=10000 pytest tests/test_overrides_fuzz.py``.
"""

from __future__ import annotations

import copy
import os
import subprocess
import traceback
from functools import cache

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from omegaconf import OmegaConf

from tests.conftest import VENV_BIN, make_config
from workbench.cli import check_composed, composition_error, precheck, sweeps, user_error

FUZZ_EXAMPLES = int(os.environ.get("WORKBENCH_FUZZ_EXAMPLES", "300"))
GROUPS = {"cell": ["gantry", "modular", "precision", "precision_oblique", "precision_fine"],
          "demo": ["pick_insert", "amp", "precision"],
          "experiment": ["pick_insert", "amp_hmm", "precision_align", "precision_align_fine", "precision_coil",
                         "insertion_stiffness"]}


def _leaves(node, prefix=""):
    for key, value in node.items():
        if isinstance(value, dict) and value:
            yield from _leaves(value, f"{prefix}{key}.")
        else:
            yield f"{prefix}{key}"


KEYS = sorted(_leaves(OmegaConf.to_container(make_config(), resolve=False)))


def _typo(word: str, i: int) -> str:
    i %= max(1, len(word))
    return word[:i] + word[i + 1:] if len(word) > 1 else word + "x"


TEXT = st.text(alphabet="abcxyz_-./:0123456789 ${}[]'\"=,\\", max_size=12)
SCALARS = st.one_of(
    st.integers(min_value=-10**12, max_value=10**12).map(str),
    st.sampled_from(["0", "-1", "1e999", "nan", "inf", "-inf", "0.0", "1e-12", "true", "false", "null",
                     "''", "[]", "{}", "???", "${seed}", "${nope}", "'${oc.env:HOME}'"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    TEXT.map(lambda t: "'" + t.replace("'", "") + "'"),
    TEXT,
)
VALUES = st.one_of(SCALARS, st.lists(SCALARS, max_size=3).map(lambda v: "[" + ",".join(v) + "]"),
                   st.dictionaries(st.sampled_from(["a", "rate", "x"]), SCALARS, max_size=2).map(
                       lambda d: "{" + ",".join(f"{k}:{v}" for k, v in d.items()) + "}"))


@st.composite
def override(draw) -> str:
    kind = draw(st.sampled_from(["key", "key", "key", "typo", "group", "prefix", "unknown"]))
    if kind == "group":
        group = draw(st.sampled_from(sorted(GROUPS)))
        option = draw(st.one_of(st.sampled_from(GROUPS[group]), st.sampled_from(GROUPS[group]).map(
            lambda o: _typo(o, 2)), TEXT))
        return f"{group}={option}"
    key = draw(st.sampled_from(KEYS))
    if kind == "typo":
        parts = key.split(".")
        j = draw(st.integers(0, len(parts) - 1))
        parts[j] = _typo(parts[j], draw(st.integers(0, 20)))
        key = ".".join(parts)
    elif kind == "unknown":
        key = draw(st.sampled_from(["nope", "record.nope", "cell.cameras.nope.rate", "physics.dtt"]))
    prefix = draw(st.sampled_from(["+", "++", "~"])) if kind in ("prefix", "unknown") else ""
    if prefix == "~" and draw(st.booleans()):
        return f"~{key}"
    return f"{prefix}{key}={draw(VALUES)}"


OVERRIDE_SETS = st.lists(override(), min_size=1, max_size=4)


@cache
def _base(groups: tuple[str, ...]):
    """The config of these group options, by Hydra's compose (the real path); or its error."""
    try:
        return make_config(*groups), None
    except Exception as exc:  # noqa: BLE001 - classified by the caller, as precheck does
        from hydra.errors import HydraException
        from omegaconf.errors import OmegaConfBaseException

        if isinstance(exc, (ValueError, TypeError)) and not isinstance(exc, (HydraException, OmegaConfBaseException)):
            return None, composition_error(list(groups), exc)
        return None, exc


def fast_check(args: list[str]) -> None:
    """What ``precheck("record", args)`` checks, with the group options' compose cached (see module)."""
    from hydra._internal.config_loader_impl import ConfigLoaderImpl
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parsed = OverridesParser.create().parse_overrides(args)
    groups = tuple(o.input_line for o in parsed if o.key_or_group in GROUPS)
    base, error = _base(groups)
    if error is not None:
        raise error
    cfg = copy.deepcopy(base)
    ConfigLoaderImpl._apply_overrides_to_config([o for o in parsed if o.key_or_group not in GROUPS], cfg)
    check_composed("record", cfg, args)


def outcome(check, args: list[str]) -> str:
    """"ok", or the one-line message `workbench record` would print; fails on a would-be traceback."""
    try:
        check(args)
    except Exception as exc:  # noqa: BLE001 - sorted below, as workbench.cli.run_app sorts it
        message = user_error(exc, "record", None)
        assert message is not None, f"workbench record {' '.join(args)}: a traceback\n{traceback.format_exc()}"
        assert message.strip() and "\n" not in message, f"not one line: {message!r}"
        return message
    return "ok"


@settings(max_examples=FUZZ_EXAMPLES, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(OVERRIDE_SETS)
def test_generated_overrides_compose_and_pass_or_give_a_structured_error(args):
    if sweeps(args):  # a sweep (a comma, range(...)): each job is checked as it runs
        event("a sweep: checked per job")
        return
    result = outcome(fast_check, args)
    event("passes the check" if result == "ok" else f"error: {result.split(':')[0][:40]}")


@settings(max_examples=12, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(OVERRIDE_SETS)
def test_the_fast_path_agrees_with_precheck(args):
    if sweeps(args):
        return
    assert outcome(fast_check, args) == outcome(lambda a: precheck("record", a), args)


@pytest.mark.slow
@pytest.mark.parametrize("args, message", [
    (["demos=two"], "demos"),
    (["physics.dt=-1"], "physics.dt"),
    (["+record.nope=1"], "record.nope: not a setting"),
    (["cell=gantri"], "cell=gantri: no such option"),
    (["cell=0"], "cell: Config group override must be a string"),  # found by the generated overrides
    (["record.rates.state='${nope}'"], "nope"),
])
def test_the_command_exits_2_with_one_line(tmp_path, args, message):
    out = subprocess.run([str(VENV_BIN / "workbench"), "record", *args, f"out_dir={tmp_path}"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=300)
    lines = [line for line in out.stderr.splitlines() if line.startswith("workbench record: error:")]
    assert out.returncode == 2 and len(lines) == 1 and message in lines[0], out.stderr[-2000:]
    assert "Traceback" not in out.stderr and not any(tmp_path.iterdir())  # and no run folder
