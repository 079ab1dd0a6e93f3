"""Config keys against the options they become.

A settings field that declares its option (sts_pipeline/settings.py; the classes of
``config_schema.DECLARED``) is the one declaration of its default, range, flag and config
key: the CLI, the core and the workflow's schema (``config_schema.config_schema`` writes the
field into it) read it; the tests below derive each declared key's default and bounds from
the field and compare the built schema, every stage option offering it, the core defaults it
names (``option(core=...)``) and the values of every config/*.yaml with them. For the
options not declared that way, one table (sts_pipeline/stages/config_keys.py) names, for
every config key, the stage option and the core defaults of the same thing. From both: the
schema's bounds lie inside the option's range, so a config the schema accepts never fails a
job's range check; the schema's default is the option's default and every core default is
too, so a stand-alone ``sts <stage>`` run, a core call and the workflow agree. The values
are read from their declarations, never copied here."""

from __future__ import annotations

import argparse
import ast
import functools
import importlib
import inspect
import math
from pathlib import Path

import pytest
import yaml

from sts_pipeline import cli, guards, settings
from sts_pipeline.config_schema import DECLARED, config_schema
from sts_pipeline.stages.config_keys import CONFIG_KEYS, WORKFLOW_KEYS, ConfigKey
from sts_pipeline.stages.options import Range, stage_ranges

REPO = Path(__file__).resolve().parents[2]
SCHEMA_FILE = REPO / "workflow/schemas/config.schema.yaml"
#: the schema the workflow validates with: the file plus every declared option
SCHEMA = config_schema(SCHEMA_FILE)
CONFIGS = sorted((REPO / "config").glob("*.yaml"))
MODULES = {name: module for name, module, _ in cli.STAGES}


def node(path: tuple[str, ...]) -> dict:
    n = SCHEMA
    for part in path:
        if part == "*":
            n = n["additionalProperties"]
        elif part == "[]":
            n = n["items"]
        else:
            n = n["properties"][part]
    return n


def schema_default(path: tuple[str, ...]):
    """The key's schema default (a list item's: its list's), or ``inspect.Parameter.empty``."""
    n = node(path)
    if "default" in n:
        return n["default"]
    if path[-1] == "[]" and "default" in node(path[:-1]):
        return node(path[:-1])["default"]
    return inspect.Parameter.empty


def numeric(n: dict) -> bool:
    kinds = n.get("type", [])
    kinds = kinds if isinstance(kinds, list) else [kinds]
    return "number" in kinds or "integer" in kinds


def bounds(n: dict) -> tuple[float, bool, float, bool]:
    """(lo, lo_open, hi, hi_open) of a schema number; a missing end is infinite."""
    lo, lo_open = n.get("minimum", n.get("exclusiveMinimum", -math.inf)), "exclusiveMinimum" in n
    hi, hi_open = n.get("maximum", n.get("exclusiveMaximum", math.inf)), "exclusiveMaximum" in n
    return float(lo), lo_open, float(hi), hi_open


def inside(schema: tuple[float, bool, float, bool], cli_range: Range) -> bool:
    lo, lo_open, hi, hi_open = schema
    low_ok = lo > cli_range.lo or (lo == cli_range.lo and (lo_open or not cli_range.lo_open))
    high_ok = hi < cli_range.hi or (hi == cli_range.hi and (hi_open or not cli_range.hi_open))
    return low_ok and high_ok


@functools.cache
def parser_of(stage: str) -> argparse.ArgumentParser:
    """The parser of ``sts <stage>``, as cli.main builds it."""
    parser = argparse.ArgumentParser()
    importlib.import_module(MODULES[stage]).add_arguments(parser)
    if stage in guards.GUARDED_STAGES:
        guards.add_limit_arguments(parser)
    return parser


def actions(stage: str) -> dict[str, argparse.Action]:
    """The options of ``sts <stage>`` by dest."""
    return {a.dest: a for a in parser_of(stage)._actions}


def as_option(action: argparse.Action, value):
    """What argparse makes of the config value the workflow passes (common.smk: a list of
    plates as one comma list, other lists as one word per item; null: no option)."""
    if value is None:
        return action.default
    if isinstance(value, list) and action.nargs in (None, "?"):
        value = ",".join(str(v) for v in value)
    convert = action.type or str
    if isinstance(value, list):
        return [convert(str(v)) for v in value]
    return convert(str(value))


def same(a, b) -> bool:
    """Equal, numbers to the schema's written precision (7 significant digits)."""
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in (a, b)):
        return math.isclose(a, b, rel_tol=1e-6)
    return a == b


def core_default(ref: str):
    """The default of ``"module:Callable.param"`` (a dataclass field is a class parameter)."""
    module, qualname = ref.split(":")
    owner, param = qualname.rsplit(".", 1)
    obj = importlib.import_module(module)
    for part in owner.split("."):
        obj = getattr(obj, part)
    default = inspect.signature(obj).parameters[param].default
    assert default is not inspect.Parameter.empty, f"{ref} has no default"
    return default


def ids(entry: ConfigKey) -> str:
    return f"{entry.key}->{entry.stage}--{entry.dest}"


@pytest.mark.parametrize("entry", [e for e in CONFIG_KEYS if numeric(node(e.path))], ids=ids)
def test_schema_bounds_lie_inside_the_cli_range(entry):
    rule = stage_ranges(entry.stage, parser_of(entry.stage))[entry.dest]
    got = bounds(node(entry.path))
    assert inside(got, rule), f"{entry.key}: schema {got} outside {ids(entry)} {rule.text()}"


@pytest.mark.parametrize("entry", CONFIG_KEYS, ids=ids)
def test_the_option_exists(entry):
    assert entry.dest in actions(entry.stage), f"sts {entry.stage} has no option {entry.dest}"


DEFAULTED = [
    e for e in CONFIG_KEYS if not e.unlike and schema_default(e.path) is not inspect.Parameter.empty
]


@pytest.mark.parametrize("entry", DEFAULTED, ids=ids)
def test_schema_default_is_the_option_default(entry):
    """A key left out of the config and an option left off the command line mean one value."""
    action = actions(entry.stage)[entry.dest]
    if action.required:
        return  # the stage cannot run without the value: nothing to disagree with
    want = as_option(action, schema_default(entry.path))
    assert same(want, action.default), (
        f"{entry.key}: schema default {schema_default(entry.path)!r} is {want!r} as "
        f"--{entry.dest.replace('_', '-')}, but sts {entry.stage}'s default is "
        f"{action.default!r}"
    )


CORE = [(e, ref) for e in CONFIG_KEYS for ref in e.core]


@pytest.mark.parametrize(("entry", "ref"), CORE, ids=[f"{ids(e)}:{r}" for e, r in CORE])
def test_core_default_is_the_option_default(entry, ref):
    """The core's default of an option (settings field, keyword argument) is the CLI's."""
    cli_default = actions(entry.stage)[entry.dest].default
    got = core_default(ref)
    assert same(got, cli_default), (
        f"{ref} defaults to {got!r}, sts {entry.stage} --{entry.dest.replace('_', '-')} "
        f"to {cli_default!r} ({entry.key})"
    )


# ---------------------------------------------------------------- declared options
def _declared_fields():
    """(class, field, Option) of every declared field of ``DECLARED`` with a config key."""
    out = []
    for cls in DECLARED:
        for field_name, (f, opt) in settings.declared(cls).items():
            if settings.config_key(field_name, opt) is not None:
                out.append((cls, f, opt))
    return out


DECLARED_FIELDS = _declared_fields()


def schema_paths(key: str) -> list[tuple[str, ...]]:
    """The schema paths of a declared key: a ``{name}`` part is every name the schema
    lists there (``*`` under additionalProperties), only where the rest of the key exists."""
    paths: list[tuple[str, ...]] = [()]
    for part in key.split("."):
        grown = []
        for path in paths:
            n = node(path)
            if part == "[]":
                names = ["[]"] if isinstance(n.get("items"), dict) else []
            elif part.startswith("{"):
                names = list(n.get("properties", {}))
                names += ["*"] if isinstance(n.get("additionalProperties"), dict) else []
            else:
                names = [part] if part in n.get("properties", {}) else []
            grown += [(*path, name) for name in names]
        paths = grown
    return paths


def _declared_ids(item) -> str:
    cls, f, opt = item
    return f"{cls.__name__}.{f.name}"


def _items(n: dict) -> dict:
    """A list's item node, else the node."""
    return n["items"] if n.get("type") == "array" and isinstance(n.get("items"), dict) else n


@pytest.mark.parametrize("item", DECLARED_FIELDS, ids=_declared_ids)
def test_declared_key_is_in_the_schema(item):
    cls, f, opt = item
    key = settings.config_key(f.name, opt)
    assert schema_paths(key), f"{cls.__name__}.{f.name}: config key {key} is not in the schema"


@pytest.mark.parametrize("item", DECLARED_FIELDS, ids=_declared_ids)
def test_schema_bounds_lie_inside_the_declared_range(item):
    cls, f, opt = item
    for path in schema_paths(settings.config_key(f.name, opt)):
        n = _items(node(path))
        if not numeric(n):
            continue
        assert opt.range is not None, f"{cls.__name__}.{f.name}: a number without a range"
        got = bounds(n)
        assert inside(got, opt.range), (
            f"{'.'.join(path)}: schema {got} outside {cls.__name__}.{f.name} {opt.range.text()}"
        )


@pytest.mark.parametrize("item", DECLARED_FIELDS, ids=_declared_ids)
def test_schema_default_is_the_declared_default(item):
    """The key left out of the config, the option left off the command line and the field
    left to its default mean one value: the field's. (A None option default means the stage
    decides, e.g. the approach's thesis gains: nothing to compare.)"""
    cls, f, opt = item
    want = settings.default_of(f, opt)
    if want is None:
        return
    for path in schema_paths(settings.config_key(f.name, opt)):
        got = schema_default(path)
        if got is inspect.Parameter.empty:
            continue
        assert same(got, want), (
            f"{'.'.join(path)}: schema default {got!r}, {cls.__name__}.{f.name} {want!r}"
        )


@functools.cache
def _all_actions() -> list[tuple[str, argparse.Action]]:
    return [(stage, a) for stage in MODULES for a in parser_of(stage)._actions]


@pytest.mark.parametrize("item", DECLARED_FIELDS, ids=_declared_ids)
def test_declared_option_is_a_stage_option_with_its_default_and_range(item):
    """Some stage offers the declared option, with the field's default and range."""
    cls, f, opt = item
    found = [(s, a) for s, a in _all_actions() if getattr(a, "declared", None) == (cls, f.name)]
    assert found, f"{cls.__name__}.{f.name}: no stage offers it"
    want = settings.default_of(f, opt)
    for stage, action in found:
        default = tuple(action.default) if isinstance(action.default, list) else action.default
        flag = action.option_strings[0]
        assert same(default, want), f"sts {stage} {flag}: default {default!r}, field {want!r}"
        assert action.range == opt.range, f"sts {stage} {flag}: range"


def _declared_schema_keys() -> set[str]:
    keys = set()
    for _, f, opt in DECLARED_FIELDS:
        for path in schema_paths(settings.config_key(f.name, opt)):
            keys |= {".".join(path), ".".join(path) + ".[]"}
    return keys


def _schema_keys() -> tuple[set[str], set[str]]:
    """(numeric keys, keys with a default) of the schema, dotted."""
    numbers, defaults = set(), set()

    def walk(n: dict, path: tuple[str, ...]) -> None:
        if numeric(n):
            numbers.add(".".join(path))
        if "default" in n and not isinstance(n["default"], dict):
            defaults.add(".".join(path))
        for key, sub in n.get("properties", {}).items():
            walk(sub, (*path, key))
        if isinstance(n.get("additionalProperties"), dict):
            walk(n["additionalProperties"], (*path, "*"))
        if isinstance(n.get("items"), dict):
            walk(n["items"], (*path, "[]"))

    walk(SCHEMA, ())
    return numbers, defaults


def test_every_numeric_config_key_is_in_the_table():
    """A numeric schema key not in CONFIG_KEYS is one the table forgot (or a new one)."""
    numbers, _ = _schema_keys()
    mapped = {e.key for e in CONFIG_KEYS} | _declared_schema_keys()
    # rise: an index into the detected rises (sts sagittal --rise, no range)
    unmapped = {k for k in numbers - mapped if not k.endswith(".rise")}
    assert unmapped == set()


def test_every_schema_default_is_in_the_table_or_read_by_the_workflow_only():
    """A default with a twin in a stage is compared above; the rest the workflow reads."""
    _, defaults = _schema_keys()
    mapped = {e.key for e in CONFIG_KEYS} | {e.key.removesuffix(".[]") for e in CONFIG_KEYS}
    mapped |= _declared_schema_keys()
    assert defaults - mapped - set(WORKFLOW_KEYS) == set()
    assert set(WORKFLOW_KEYS) <= defaults, "a WORKFLOW_KEYS entry the schema has no default for"


def test_core_keyword_cut_offs_are_the_one_definition():
    """Every keyword argument ``lowpass_hz`` of the package with a default defaults to
    ``signal.KINEMATICS_LOWPASS_HZ`` (the one definition; settings fields that record the
    cut-off applied are not defaults of an option)."""
    literal = []
    for path in sorted((REPO / "sts_pipeline").rglob("*.py")):
        for fn in ast.walk(ast.parse(path.read_text())):
            if not isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            a = fn.args
            positional = a.args[len(a.args) - len(a.defaults) :]
            pairs = [*zip(positional, a.defaults, strict=True),
                     *zip(a.kwonlyargs, a.kw_defaults, strict=True)]  # fmt: skip
            for arg, default in pairs:
                if arg.arg != "lowpass_hz" or default is None:
                    continue
                if not (isinstance(default, ast.Name) and default.id == "KINEMATICS_LOWPASS_HZ"):
                    literal.append(f"{path.relative_to(REPO)}:{fn.lineno} {fn.name}")
    assert literal == []


CORE_OF_DECLARED = [(cls, f, opt, ref) for cls, f, opt in DECLARED_FIELDS for ref in opt.core]


@pytest.mark.parametrize(
    ("cls", "f", "opt", "ref"), CORE_OF_DECLARED,
    ids=[f"{c.__name__}.{f.name}:{r}" for c, f, _, r in CORE_OF_DECLARED],
)  # fmt: skip
def test_core_default_is_the_declared_default(cls, f, opt, ref):
    """A core keyword that repeats a declared option's default (named in ``option(core=)``)
    defaults to the field's value."""
    got, want = core_default(ref), settings.default_of(f, opt)
    assert same(got, want), f"{ref} defaults to {got!r}, {cls.__name__}.{f.name} to {want!r}"


def _config_values(config: dict, key: str) -> list[tuple[str, object]]:
    """(dotted key, value) of every value a config gives the declared ``key`` (``{name}`` and
    ``[]`` parts: each entry)."""
    found: list[tuple[str, object]] = [("", config)]
    for part in key.split("."):
        grown = []
        for where, n in found:
            if part == "[]" and isinstance(n, list):
                grown += [(f"{where}[{i}]", v) for i, v in enumerate(n)]
            elif part.startswith("{") and isinstance(n, dict):
                grown += [(f"{where}.{k}".lstrip("."), v) for k, v in n.items()]
            elif isinstance(n, dict) and part in n:
                grown.append((f"{where}.{part}".lstrip("."), n[part]))
        found = grown
    return found


@pytest.mark.parametrize("config_file", CONFIGS, ids=lambda p: p.name)
def test_config_values_lie_in_the_declared_ranges(config_file):
    """Every value a shipped config gives a declared option is in the field's range and
    choices (the schema holds them too; this reads the field itself)."""
    config = yaml.safe_load(config_file.read_text())
    bad = []
    for cls, f, opt in DECLARED_FIELDS:
        for where, value in _config_values(config, settings.config_key(f.name, opt)):
            values = value if isinstance(value, list) else [value]
            for v in values:
                if v is None:
                    continue
                if opt.choices is not None and opt.schema is None and v not in opt.choices:
                    bad.append(f"{where}: {v!r} not in {cls.__name__}.{f.name} choices")
                if opt.range is not None and not isinstance(v, bool) and not opt.range.allows(v):
                    bad.append(f"{where}: {v!r} outside {opt.range.text()}")
    assert bad == [], f"{config_file.name}: {bad}"


@pytest.mark.parametrize("config_file", CONFIGS, ids=lambda p: p.name)
def test_shipped_configs_validate(config_file):
    from sts_pipeline.config_schema import config_problem

    config = yaml.safe_load(config_file.read_text())
    assert config_problem(config, SCHEMA_FILE, [config_file.name]) is None


def test_the_schema_file_holds_no_declared_option():
    """The file keeps structure only: a declared key written there too is refused."""
    from sts_pipeline.settings import inject_schema

    raw = yaml.safe_load(SCHEMA_FILE.read_text())
    assert "lowpass_hz" not in raw["properties"].get("kinematics", {}).get("properties", {})
    raw["properties"]["contact"] = {"type": "object", "properties": {"starts": {}}}
    with pytest.raises(ValueError, match="contact.starts: in the schema and declared by"):
        inject_schema(raw, DECLARED)
