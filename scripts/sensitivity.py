"""`odobench sensitivity` as a script (the job lives in odobench.commands.sensitivity)."""

from odobench.commands.common import run
from odobench.commands.sensitivity import main

if __name__ == "__main__":
    run(main)
