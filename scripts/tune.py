"""`odobench tune` as a script (the job lives in odobench.commands.tune)."""

from odobench.commands.common import run
from odobench.commands.tune import main

if __name__ == "__main__":
    run(main)
