"""`odobench simulate` as a script (the job lives in odobench.commands.simulate)."""

from odobench.commands.common import run
from odobench.commands.simulate import main

if __name__ == "__main__":
    run(main)
