"""One declaration per option: a settings dataclass's fields state their options.

A field made with :func:`option` carries, beside its default, the option's help, unit,
allowed range (:class:`Range`), command-line flag and config key. From those fields alone:

* :func:`add_options` adds the fields to an argparse group (flag, type, default, help,
  metavar, nargs, choices), each action carrying its ``Range`` (``action.range``);
* :func:`from_args` builds the settings from the parsed options;
* :func:`declared_ranges` collects the ranges of a parser's declared options, which
  ``cli.main`` checks before a stage runs (``stages.options.check_ranges``): a value out of
  range is one line naming the flag and the range, exit 2;
* :func:`config_flags` turns the validated workflow config into the same options (the
  rules call it through ``workflow/rules/common.smk``), so the config key, the flag and the
  default are written once, in the field;
* :func:`inject_schema` writes each field with a config key into the workflow's JSON schema
  (type, choices, bounds from the range, default, description) before the config is
  validated (``sts_pipeline.config_schema``), so the schema file holds no option.

The module imports nothing of the package: the core's settings modules import it.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import MISSING, dataclass
from typing import Any

#: the metadata key of a declared field
KEY = "sts_option"


@dataclass(frozen=True)
class Range:
    """The allowed values of one numeric option: ``lo``..``hi`` (``open`` ends excluded).

    ``nan`` / ``inf``: the option gives NaN or +inf a meaning (no limit), so they pass.
    """

    lo: float
    hi: float
    why: str
    lo_open: bool = False
    hi_open: bool = False
    nan: bool = False
    inf: bool = False

    def text(self) -> str:
        """The range as written in the error line and in the docs table."""
        left = "(" if self.lo_open else "["
        right = ")" if self.hi_open else "]"
        extra = [w for w, ok in (("nan", self.nan), ("inf", self.inf)) if ok]
        also = f" or {' or '.join(extra)}" if extra else ""
        return f"{left}{self.lo:.10g}, {self.hi:.10g}{right}{also}"

    def allows(self, value: float) -> bool:
        if math.isnan(value):
            return self.nan
        if math.isinf(value) and value > 0 and self.inf:
            return True
        above = value > self.lo if self.lo_open else value >= self.lo
        below = value < self.hi if self.hi_open else value <= self.hi
        return above and below


#: ``Option.cli_default`` when the option's default is the field's
SAME = object()


@dataclass(frozen=True)
class Option:
    """What a settings field declares about its option (``field.metadata[KEY]``).

    Attributes
    ----------
    help : argparse help; ``%(default)s`` (or ``%(default).4g``) shows the default
    unit : the value's unit ("1" for a fraction), for readers and the docs
    range : allowed values, checked before a stage runs (None: finite, if a number)
    flag : the command-line flag (default ``--`` + the field name with dashes)
    config : dotted key of the workflow config (``{name}`` fields filled from the job's
        wildcards, e.g. ``simulate.gains.{approach}.k_task_1_s2``; ending in a dot: the
        field's name follows, ``verdict.``); None: not in the config
    type : argparse type (default: the type of the default, float for a number)
    nargs, metavar, choices : as argparse's
    cli_default : the option's default when it is not the field's (``SAME``); None: the
        stage decides (its help says how), e.g. the approach's thesis gains
    action : an argparse action instead of a typed value (``argparse.BooleanOptionalAction``,
        or ``"store_true"``: a bare switch, which :func:`config_flags` writes as the flag alone
        when the config says true and leaves off when false)
    required : the option must be given (argparse's ``required``; no default then)
    schema : the config key's JSON-schema node when the field's type does not say it (e.g.
        ``auto`` or a YAML boolean); default: from the type, choices, nargs and range
    core : ``"module:Callable.param"`` of core functions that default the same value (a
        keyword argument), so the drift test (tests/workflow/test_config_keys.py) holds them
        to the field
    """

    help: str
    unit: str | None = None
    range: Range | None = None
    flag: str | None = None
    config: str | None = None
    type: Callable[[str], Any] | None = None
    nargs: int | str | None = None
    metavar: str | tuple[str, ...] | None = None
    choices: Sequence[str] | None = None
    cli_default: Any = SAME
    action: Any = None
    required: bool = False
    schema: Mapping[str, Any] | None = None
    core: tuple[str, ...] = ()


def optional_float(value: str) -> float | None:
    """argparse type: a float, or None for 'none'/'null' (a config without the value)."""
    if value.lower() in ("none", "null"):
        return None
    try:
        return float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number or 'none', got {value!r}") from None


def option(default: Any = MISSING, **declared: Any) -> Any:
    """A dataclass field that declares its option (the keywords of :class:`Option`)."""
    meta = {KEY: Option(**declared)}
    if default is MISSING:
        return dataclasses.field(metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def declared(cls: type) -> dict[str, tuple[dataclasses.Field, Option]]:
    """The declared fields of a settings class by field name, in field order."""
    return {f.name: (f, f.metadata[KEY]) for f in dataclasses.fields(cls) if KEY in f.metadata}


def default_of(f: dataclasses.Field, opt: Option) -> Any:
    """The option's default: ``cli_default``, else the field's (None when it has none)."""
    if opt.cli_default is not SAME:
        return opt.cli_default
    if f.default is not MISSING:
        return f.default
    return None


def flag_of(name: str, opt: Option, prefix: str = "") -> str:
    return opt.flag or "--" + (prefix + name).replace("_", "-")


def dest_of(name: str, opt: Option, prefix: str = "") -> str:
    return flag_of(name, opt, prefix).removeprefix("--").replace("-", "_")


def _type_of(f: dataclasses.Field, opt: Option, default: Any) -> Callable[[str], Any] | None:
    if opt.type is not None or opt.choices is not None:
        return opt.type
    sample = f.default if f.default is not MISSING else default
    if isinstance(sample, tuple):
        sample = sample[0] if sample else None
    if isinstance(sample, bool) or isinstance(sample, str):
        return None
    if isinstance(sample, int):
        return int
    return float


def add_options(
    group: argparse._ActionsContainer,
    cls: type,
    *,
    only: Iterable[str] | None = None,
    exclude: Iterable[str] = (),
    prefix: str = "",
    what: str | None = None,
) -> None:
    """Add the declared fields of ``cls`` to ``group``: all in field order but ``exclude``,
    or ``only`` these in that order. Each action keeps the field's range (``action.range``)
    and its declaration (``action.declared``: class, field name). ``what`` fills the
    ``{what}`` of a help shared by stages (what the stage builds).
    """
    fields = declared(cls)
    names = [n for n in fields if n not in set(exclude)] if only is None else only
    for name in names:
        f, opt = fields[name]
        default = default_of(f, opt)
        text = opt.help if what is None else opt.help.replace("{what}", what)
        kwargs: dict[str, Any] = {"dest": dest_of(name, opt, prefix), "help": text}
        if opt.required:
            kwargs["required"] = True
        if opt.action is not None:
            kwargs |= {"action": opt.action, "default": default}
        else:
            kwargs["default"] = list(default) if isinstance(default, tuple) else default
            kind = _type_of(f, opt, default)
            for key, value in (("type", kind), ("nargs", opt.nargs),
                               ("metavar", opt.metavar), ("choices", opt.choices)):  # fmt: skip
                if value is not None:
                    kwargs[key] = value
        action = group.add_argument(flag_of(name, opt, prefix), **kwargs)
        action.range, action.declared = opt.range, (cls, name)


def from_args(cls: type, args: argparse.Namespace, *, prefix: str = "", **given: Any) -> Any:
    """``cls`` from the parsed options of its declared fields (lists become tuples, a None
    option leaves the field's default) and ``given`` (the fields the stage decides)."""
    values = dict(given)
    for name, (_, opt) in declared(cls).items():
        if name in values:
            continue
        value = getattr(args, dest_of(name, opt, prefix))
        if value is None:
            continue
        values[name] = tuple(value) if isinstance(value, list) else value
    return cls(**values)


def declared_ranges(parser: argparse.ArgumentParser) -> dict[str, Range]:
    """dest -> Range of the declared options of ``parser`` (added by :func:`add_options`)."""
    return {a.dest: a.range for a in parser._actions if getattr(a, "range", None) is not None}


def config_key(name: str, opt: Option) -> str | None:
    """The field's dotted config key (None: the option is not in the config)."""
    if opt.config is None or not opt.config.endswith("."):
        return opt.config
    return opt.config + name


_ABSENT = object()


def config_value(config: Mapping, key: str) -> Any:
    """The value at the dotted ``key`` of ``config``, or ``_ABSENT``."""
    node: Any = config
    for part in key.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return _ABSENT
        node = node[part]
    return node


def word(value: Any) -> str:
    """A config value as the command-line word(s) of its option (a list: one word per item;
    a boolean as YAML spells it)."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, list | tuple):
        return " ".join(word(v) for v in value)
    return str(value)


def config_flags(
    config: Mapping,
    cls: type,
    names: Iterable[str] | None = None,
    *,
    keys: Mapping[str, str] | None = None,
    prefix: str = "",
    exclude: Iterable[str] = (),
) -> str:
    """The options ``names`` of ``cls`` (in that order; None: every field with a config key
    but ``exclude``, in field order) from their config keys: ``--flag value``; a key the
    config lacks gives the option's default; a None value, no option; a
    ``"store_true"`` switch, its flag alone when true (nothing when false).

    ``keys`` fill the ``{name}`` fields of the config keys (a job's wildcards).
    """
    fields = declared(cls)
    if names is None:
        skip = set(exclude)
        names = [n for n, (_, o) in fields.items() if config_key(n, o) and n not in skip]
    words = []
    for name in names:
        f, opt = fields[name]
        if config_key(name, opt) is None:
            raise KeyError(f"{cls.__name__}.{name} has no config key")
        value = config_value(config, config_key(name, opt).format(**(keys or {})))
        if value is _ABSENT:
            value = default_of(f, opt)
        if value is None:
            continue
        if opt.action == "store_true":  # a switch: the flag alone, or nothing
            if value:
                words.append(flag_of(name, opt, prefix))
            continue
        words.append(f"{flag_of(name, opt, prefix)} {word(value)}")
    return " ".join(words)


# ---------------------------------------------------------------- the workflow's schema
def _number(x: float) -> float | int:
    return int(x) if float(x).is_integer() else float(x)


def _described(opt: Option, default: Any) -> str:
    """The help as argparse shows it (``%(default)s`` filled), for the schema's description."""
    text = opt.help.replace("{what}", "the stage differentiates them")
    try:
        text = text % {"default": default}
    except (KeyError, TypeError, ValueError):
        pass
    return text + (f" [{opt.unit}]" if opt.unit and opt.unit != "1" else "")


def schema_node(f: dataclasses.Field, opt: Option) -> dict[str, Any]:
    """The JSON-schema node of the field's config key: type (or ``opt.schema``), choices,
    the range as bounds (of each item of a list), the option's default, the help."""
    default = default_of(f, opt)
    if opt.schema is not None:
        node: dict[str, Any] = dict(opt.schema)
    else:
        sample = f.default if f.default is not MISSING else default
        kind = _type_of(f, opt, default)
        if opt.choices is not None:
            item: dict[str, Any] = {"enum": list(opt.choices)}
        elif opt.action is not None or isinstance(sample, bool):
            item = {"type": "boolean"}
        elif kind is int:
            item = {"type": "integer"}
        elif kind is float:
            item = {"type": "number"}
        else:
            item = {"type": "string"}
        r = opt.range
        if r is not None and "type" in item:
            item[("exclusiveMinimum" if r.lo_open else "minimum")] = _number(r.lo)
            item[("exclusiveMaximum" if r.hi_open else "maximum")] = _number(r.hi)
        if opt.nargs is not None:
            node = {"type": "array", "items": item}
            if isinstance(opt.nargs, int):
                node |= {"minItems": opt.nargs, "maxItems": opt.nargs}
        else:
            node = item
        if default is None and "type" in node:  # null: the option is left off (the stage's)
            node["type"] = [node["type"], "null"]
    if default is not None:
        node["default"] = list(default) if isinstance(default, tuple) else default
    node["description"] = _described(opt, default)
    return node


def _child(node: dict, part: str) -> dict | None:
    """The schema node under ``node`` for one part of a dotted key: a name (an object block
    made when absent), ``[]`` (a list's items) or ``{name}`` (any name: the
    ``additionalProperties`` node; None where the schema names them one by one)."""
    if part == "[]":
        return node["items"]
    if part.startswith("{"):
        sub = node.get("additionalProperties")
        return sub if isinstance(sub, dict) else None
    props = node["properties"] = node.get("properties") or {}
    if part not in props:
        props[part] = {"type": "object", "additionalProperties": False, "default": {}}
    return props[part]


def inject_schema(schema: dict, classes: Iterable[type]) -> dict:
    """``schema`` (changed in place and returned) with a property per declared field with a
    config key (:func:`schema_node`), the blocks on the way made as closed objects
    (``additionalProperties: false``) where the schema has none. A key whose ``{name}`` part
    the schema lists by name (``simulate.gains.{approach}``) is left to the schema. A key
    the schema already has is declared twice: ``ValueError``."""
    for cls in classes:
        for name, (f, opt) in declared(cls).items():
            key = config_key(name, opt)
            if key is None:
                continue
            *parents, last = key.split(".")
            node: dict | None = schema
            for part in parents:
                node = _child(node, part)
                if node is None:
                    break
            if node is None:
                continue
            props = node["properties"] = node.get("properties") or {}
            if last in props:
                raise ValueError(f"config key {key}: in the schema and declared by "
                                 f"{cls.__name__}.{name}")  # fmt: skip
            props[last] = schema_node(f, opt)
    return schema
