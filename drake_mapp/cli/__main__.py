"""``python -m drake_mapp.cli``: the same as the ``drake-mapp`` command."""

from drake_mapp.cli.main import run

run()
