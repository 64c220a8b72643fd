"""param_loader.cli: strict argparse types and the one-line refusal (the tools using it are
tested in scripts/test/test_cli_hygiene.py)."""
import argparse
import os

import pytest

from param_loader import cli


@pytest.mark.parametrize("text", ["5x", " 5", "5 ", "1_0", "2.0", "nan", "", "0x10", "+-1"])
def test_integer_refuses_partial_or_foreign_text(text):
    with pytest.raises(argparse.ArgumentTypeError):
        cli.integer()(text)


def test_integer_range():
    assert cli.integer(minimum=1)("7") == 7 and cli.integer()("-3") == -3
    with pytest.raises(argparse.ArgumentTypeError, match=r"'0': must be in \[1, inf\)"):
        cli.integer(minimum=1)("0")


@pytest.mark.parametrize("text", ["nan", "inf", "-inf", "1e999", "5x", " 1", "1_0", "", "0x1p3"])
def test_number_refuses_non_finite_and_partial(text):
    with pytest.raises(argparse.ArgumentTypeError):
        cli.number()(text)


def test_number_range():
    assert cli.number(above=0.0)("0.5") == 0.5 and cli.number()("-1e-3") == -0.001
    with pytest.raises(argparse.ArgumentTypeError, match=r"'0': must be in \(0, inf\)"):
        cli.number(above=0.0)("0")


def test_parser_error_is_one_line_exit_2(capsys):
    ap = cli.ArgumentParser(prog="tool")
    ap.add_argument("--n", type=cli.integer(minimum=1))
    with pytest.raises(SystemExit) as e:
        ap.parse_args(["--n", "5x"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert err == "tool: argument --n: '5x': not an integer\n", err


def test_writable(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("keep")
    assert cli.cannot_write(str(tmp_path)) == "is a directory"
    assert cli.cannot_write(str(blocker / "x"))
    assert cli.cannot_write(str(blocker)) is None and blocker.read_text() == "keep"
    assert cli.cannot_write(str(tmp_path / "new")) is None and not (tmp_path / "new").exists()
    assert cli.cannot_write_dir(str(blocker / "sub"))
    assert cli.cannot_write_dir(str(tmp_path / "a" / "b")) is None
    assert os.path.isdir(tmp_path / "a" / "b")
