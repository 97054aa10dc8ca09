"""`odobench sweep` as a script (the job lives in odobench.commands.sweep)."""

from odobench.commands.common import run
from odobench.commands.sweep import main

if __name__ == "__main__":
    run(main)
