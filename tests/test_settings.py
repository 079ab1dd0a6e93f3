"""sts_pipeline.settings: a field's declaration gives the option, the settings, the range
check and the workflow's flags (issue 27)."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import pytest

from sts_pipeline import settings
from sts_pipeline.control.settings import IntegratorSettings, QpSettings
from sts_pipeline.errors import InputError
from sts_pipeline.settings import Range, add_options, config_flags, from_args, option
from sts_pipeline.stages.options import check_ranges
from sts_pipeline.verdict import VerdictLimits


@dataclass(frozen=True, kw_only=True)
class Toy:
    approach: str = option(choices=("one", "two"), cli_default="one", help="which")
    rate_hz: float = option(
        100.0, unit="Hz", range=Range(1, 1000, "a rate"), config="toy.rate_hz",
        help="rate (default %(default)s Hz)",
    )  # fmt: skip
    gains: tuple[float, ...] = option(
        (1.0, 2.0), flag="--k", nargs="+", type=float, config="toy.{approach}.k", help="gains"
    )
    target: float = option(3.0, cli_default=None, config="toy.target", help="the stage's")
    strict: bool = option(False, config="toy.strict", choices=("true", "false"), help="y/n")
    verbose: bool = option(False, action="store_true", config="toy.verbose", help="a switch")
    plain: int = 7  # not an option


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser()
    add_options(p, Toy)
    return p


def test_the_options_are_the_fields():
    p = parser()
    flags = [a.option_strings[0] for a in p._actions[1:]]
    assert flags == ["--approach", "--rate-hz", "--k", "--target", "--strict", "--verbose"]
    args = p.parse_args([])
    assert (args.approach, args.rate_hz, args.k, args.target) == ("one", 100.0, [1.0, 2.0], None)
    assert "rate (default 100.0 Hz)" in p.format_help()


def test_settings_from_the_options():
    args = parser().parse_args(["--approach", "two", "--k", "5", "6", "7", "--rate-hz", "50"])
    got = from_args(Toy, args)
    # a list becomes a tuple, a None option (--target) leaves the field's default
    assert got == Toy(approach="two", rate_hz=50.0, gains=(5.0, 6.0, 7.0), target=3.0)
    assert from_args(Toy, args, target=1.5).target == 1.5


def test_the_range_is_checked_from_the_declaration():
    p = parser()
    check_ranges("toy", p.parse_args(["--rate-hz", "1000"]), p)
    with pytest.raises(InputError, match=r"--rate-hz must be in \[1, 1000\], got 2000 \(a rate\)"):
        check_ranges("toy", p.parse_args(["--rate-hz", "2000"]), p)
    # without the parser the option has no range: only finiteness is checked
    check_ranges("toy", p.parse_args(["--rate-hz", "2000"]))


def test_config_flags():
    config = {"toy": {"rate_hz": 20, "one": {"k": [1, 2.5]}, "target": None, "strict": True}}
    names = ("rate_hz", "gains", "target", "strict")
    got = config_flags(config, Toy, names, keys={"approach": "one"})
    assert got == "--rate-hz 20 --k 1 2.5 --strict true"  # None: no option; YAML's spelling
    # a key the config lacks: the declared default (gains of "two" are not in the config)
    got = config_flags(config, Toy, ("gains", "rate_hz"), keys={"approach": "two"})
    assert got == "--k 1.0 2.0 --rate-hz 20"
    assert config_flags({}, Toy, ("target",)) == ""  # the stage decides: no option
    assert config_flags(config, Toy, keys={"approach": "one"}, exclude=("gains",)) == (
        "--rate-hz 20 --strict true"
    )
    with pytest.raises(KeyError, match="approach has no config key"):
        config_flags(config, Toy, ("approach",))


def test_a_switch_is_its_flag_alone():
    """A ``store_true`` option: the flag alone when the config says true, nothing when false
    or absent (its default), and the parser reads it back."""
    assert config_flags({"toy": {"verbose": True}}, Toy, ("verbose",)) == "--verbose"
    assert config_flags({"toy": {"verbose": False}}, Toy, ("verbose",)) == ""
    assert config_flags({}, Toy, ("verbose",)) == ""
    p = parser()
    assert p.parse_args(["--verbose"]).verbose is True
    assert p.parse_args([]).verbose is False
    node = settings.schema_node(*settings.declared(Toy)["verbose"])
    assert node["type"] == "boolean" and node["default"] is False


def test_a_required_option_has_no_default():
    @dataclass(frozen=True, kw_only=True)
    class Person:
        height_m: float = option(required=True, range=Range(0.5, 2.5, "h"), help="height")

    p = argparse.ArgumentParser()
    add_options(p, Person)
    assert p.parse_args(["--height-m", "1.7"]).height_m == 1.7
    with pytest.raises(SystemExit):
        p.parse_args([])


def test_verdict_keys_end_in_the_field_name():
    config = {"verdict": {"knee_min_rad": -0.1}}
    got = config_flags(config, VerdictLimits, ("knee_min_rad", "hip_min_rad"), prefix="verdict_")
    assert got == f"--verdict-knee-min-rad -0.1 --verdict-hip-min-rad {VerdictLimits().hip_min_rad}"


@pytest.mark.parametrize("cls", [QpSettings, IntegratorSettings, VerdictLimits])
def test_the_cli_defaults_build_the_core_defaults(cls):
    """An option left off the command line and a field left to its default are one value."""
    p = argparse.ArgumentParser()
    add_options(p, cls, prefix="verdict_" if cls is VerdictLimits else "")
    prefix = "verdict_" if cls is VerdictLimits else ""
    assert from_args(cls, p.parse_args([]), prefix=prefix) == cls()


def test_every_declared_option_has_help_and_numbers_a_range():
    for cls in (QpSettings, IntegratorSettings, VerdictLimits):
        for name, (f, opt) in settings.declared(cls).items():
            assert opt.help, name
            if isinstance(settings.default_of(f, opt), float):
                assert opt.range is not None, name
