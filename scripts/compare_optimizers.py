"""`odobench optimizers` as a script (the job lives in odobench.commands.optimizers)."""

from odobench.commands.common import run
from odobench.commands.optimizers import main

if __name__ == "__main__":
    run(main)
