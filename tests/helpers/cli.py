"""Run ``flutterbench.cli.main`` and return the one line it writes to stderr."""
from flutterbench.cli import main


def one_line(capsys, argv, kind="error"):
    """Run the CLI; return its one stderr line (``flutterbench...: <kind>: ...``).

    ``kind='error'``: exit code 2, nothing on stdout, exactly one stderr line
    containing ``': error: '`` (an argparse error names the sub-command:
    ``flutterbench solve: error: ...``).  ``kind='warning'``: exit code 0
    and every stderr line a ``flutterbench: warning: `` line (returned
    joined).  Never a traceback.
    """
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse errors
        code = exc.code
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert "Traceback" not in err
    if kind == "error":
        assert code == 2, (code, out, err)
        assert out == "", out
        assert len(lines) == 1 and ": error: " in lines[0], err
        return lines[0]
    assert code == 0, (code, out, err)
    warn = [ln for ln in lines if ln.startswith("flutterbench: warning: ")]
    assert warn and len(warn) == len(lines), err
    return " ".join(warn)


def run_error(capsys, argv):
    """Run the CLI on a user error: exit code 2, nothing on stdout, one
    stderr line starting ``flutterbench: error: `` (returned), no traceback."""
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, (code, out, err)
    assert out == "", out
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("flutterbench: error: "), err
    assert "Traceback" not in err
    return lines[0]
