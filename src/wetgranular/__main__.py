"""``python -m wetgranular`` and the ``wetgranular`` command run the command-line interface."""

import sys


def main() -> None:
    """Console entry point: :func:`wetgranular.cli.run`, loaded here.

    Loading the command line takes up to a second (its imports); a Ctrl-C then gives the same
    one line (``interrupted``) and exit code 130 as a Ctrl-C later, not a traceback.
    """
    try:
        from .cli import run
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        sys.exit(130)
    run()


if __name__ == "__main__":
    main()
