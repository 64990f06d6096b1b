"""python -m rockassess.cli: the command line, as the console script runs it."""

from . import console

console()
