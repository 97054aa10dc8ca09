"""`odobench compare` as a script (the job lives in odobench.commands.compare)."""

from odobench.commands.common import run
from odobench.commands.compare import main

if __name__ == "__main__":
    run(main)
