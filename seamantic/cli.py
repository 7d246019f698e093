"""The ``seamantic`` command. Each subcommand lives in ``seamantic/commands/<name>.py`` and defines
``add_arguments(parser)`` and ``run(args) -> int``, plus a one-line ``HELP``.

Exit codes: 0 ok; 1 when the answer is "no"; 2 for bad input or usage (one line on stderr, no
traceback unless ``--debug``).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from kb.errors import InputError

COMMANDS = ["demo", "import", "validate", "info", "classify", "layers", "query", "push", "place",
            "dress"]


def _module(name: str):
    try:
        return importlib.import_module(f"seamantic.commands.{name.replace('import', 'import_')}")
    except ModuleNotFoundError:
        return None


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="seamantic", description="seamantic: a knowledge base for virtual garments")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        module = _module(name)
        if module is None:
            continue
        cmd = sub.add_parser(name, help=module.HELP, description=module.HELP)
        cmd.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                         help="show tracebacks")
        module.add_arguments(cmd)
        cmd.set_defaults(run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except InputError as exc:
        if args.debug:
            raise
        print(f"seamantic: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
