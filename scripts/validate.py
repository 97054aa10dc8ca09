"""`odobench validate` as a script (the job lives in odobench.commands.validate)."""

from odobench.commands.common import run
from odobench.commands.validate import main

if __name__ == "__main__":
    run(main)
