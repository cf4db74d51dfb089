"""The ``drake-mapp`` command line: the parser (:mod:`~drake_mapp.cli.parser`), the commands
(:mod:`~drake_mapp.cli.commands`) and the entry point (:mod:`~drake_mapp.cli.main`)."""

from drake_mapp.cli.main import (
    EXIT_BAD_INPUT,
    EXIT_FAILED,
    EXIT_OK,
    _parser,
    build_parser,
    default_scenario,
    main,
    run,
)

__all__ = ["main", "run", "build_parser", "default_scenario", "EXIT_OK", "EXIT_FAILED", "EXIT_BAD_INPUT", "_parser"]
