"""`odobench view` as a script (the job lives in odobench.commands.view)."""

from odobench.commands.common import run
from odobench.commands.view import main

if __name__ == "__main__":
    run(main)
