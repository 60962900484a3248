"""Running the command line in-process for the tests: its status and output, and
the contract for bad input (status 2, one line on stderr, nothing on stdout)."""

from __future__ import annotations

from flexcraft.cli import main


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    """``flexcraft ARGV``: (exit status, stdout, stderr)."""
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(capsys, *argv: str) -> str:
    """``flexcraft ARGV`` must fail with status 2, print nothing on stdout and one
    line (no traceback) on stderr; that line is returned."""
    code, out, err = run_cli(capsys, *argv)
    assert code == 2 and out == "", (code, out)
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err
