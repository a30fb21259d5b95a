"""The option registry against its front ends: the CLI's flags (`--help` of calibrate, noise,
inspect), Python's keywords (signatures), the type stubs (__init__.pyi) and the README's
option tables. The registry is plumb/options/option_registry.hpp; plumb._plumb lists it."""

import ast
import inspect
import pathlib
import re

import pytest

import plumb
from conftest import SOURCE_DIR

REG = {
    "calibrate": plumb._plumb._calibrate_options(),
    "read": plumb._plumb._read_options(),
    "noise": plumb._plumb._noise_options(),
}
# Flags only the CLI has: the files it writes, its summary formats, its positional log.
CLI_ONLY = {"-h", "--help", "-o", "--output", "--report", "--json", "--compare", "--csv",
            "--plot", "--progress", "--px4", "--ardupilot",
            # the calibration store the CLI adds the session to (Python: plumb.Store.add)
            "--store", "--device", "--keep-refused"}
# noise's -q,--quiet is the CLI's own (calibrate's quiet is the registry's).
NOISE_CLI_ONLY = CLI_ONLY | {"-q", "--quiet"}


def help_flags(cli, command):
    text = cli(command, "--help").stdout
    flags = set()
    for line in text.splitlines():
        m = re.match(r"^  ((?:-\w,)?--[\w-]+)", line)
        if m:
            flags.update(m.group(1).split(","))
    return flags


def registry_flags(options):
    flags = set()
    for o in options:
        flags.update(o["cli"].split(","))
    return flags


def test_no_name_declared_twice():
    for name, options in REG.items():
        names = [o["name"] for o in options] + [n for o in options for n in o["other_names"]]
        assert len(names) == len(set(names)), name
    together = REG["calibrate"] + REG["read"]
    assert len({o["name"] for o in together}) == len(together)


SPLIT = [o for o in REG["read"] if o["group"] == "split"]


@pytest.mark.parametrize("command,options,only", [
    ("calibrate", REG["calibrate"] + REG["read"], CLI_ONLY),
    ("noise", REG["noise"] + SPLIT, NOISE_CLI_ONLY)])
def test_every_cli_flag_is_in_the_registry(cli, command, options, only):
    flags = help_flags(cli, command)
    assert flags - only <= registry_flags(options), command
    assert registry_flags(options) <= flags, command


def test_cli_help_shows_the_registry_defaults_and_choices(cli):
    text = cli("calibrate", "--help").stdout
    for o in REG["calibrate"]:
        if o["kind"] == "choice":
            assert "{" + ",".join(o["choices"]) + "}" in text, o["name"]
            for alias in o["aliases"]:
                assert alias in text  # mentioned in the help, not listed as a choice


@pytest.mark.parametrize("function,options,extra", [
    (plumb.calibrate, REG["calibrate"], {"log"}),
    (plumb.noise, [o for o in REG["noise"] if o["group"] != "split"], {"log"}),
    (plumb.read_log, REG["read"], {"path"})])
def test_every_python_keyword_is_in_the_registry(function, options, extra):
    params = inspect.signature(function).parameters
    assert set(params) - extra == {o["name"] for o in options}
    for o in options:
        assert params[o["name"]].default == o["default"], o["name"]


def stub_keywords():
    tree = ast.parse((SOURCE_DIR / "python" / "plumb" / "__init__.pyi").read_text())
    return {f.name: [a.arg for a in f.args.kwonlyargs] for f in tree.body
            if isinstance(f, ast.FunctionDef)}


@pytest.mark.parametrize("function,options", [
    ("calibrate", REG["calibrate"]), ("noise", REG["noise"]), ("read_log", REG["read"])])
def test_stubs_are_the_registry(function, options):
    assert stub_keywords()[function] == [o["name"] for o in options]


def readme_table(heading):
    text = (SOURCE_DIR / "README.md").read_text()
    part = text.split(heading, 1)[1]
    table = "|" + part.split("\n\n|", 1)[1].split("\n\n", 1)[0]
    return re.findall(r"^\| `([^`-][^`]*)`", table, re.M), table


@pytest.mark.parametrize("heading,option", [
    ("### Beyond 9 parameters: `--acc-model`", "acc_model"),
    ("### Slow tumbles and poses that miss a direction: `--acc-data`", "acc_data")])
def test_readme_option_tables_are_the_registry(heading, option):
    o = next(o for o in REG["calibrate"] if o["name"] == option)
    rows, table = readme_table(heading)
    assert rows == o["choices"]
    assert f"(default" in table.split(f"`{o['default']}`", 1)[1].split("|", 1)[0]
    for alias in o["aliases"]:
        assert f"`{alias}`" in table


def test_store_keywords_are_the_history_registry(cli):
    names = [o["name"] for o in plumb._plumb._history_options()]
    assert names == ["alpha", "drift_alpha", "drift_z"]
    tree = ast.parse((SOURCE_DIR / "python" / "plumb" / "__init__.pyi").read_text())
    store = next(c for c in tree.body if isinstance(c, ast.ClassDef) and c.name == "Store")
    for f in store.body:
        if isinstance(f, ast.FunctionDef) and f.name in ("repeatability", "drift"):
            assert [a.arg for a in f.args.kwonlyargs] == names, f.name
    flags = help_flags(cli, "history")
    assert registry_flags(plumb._plumb._history_options()) <= flags
    assert flags - registry_flags(plumb._plumb._history_options()) == {
        "-h", "--help", "--device", "--all", "--report"}
