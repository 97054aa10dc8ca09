"""`odobench budget` as a script (the job lives in odobench.commands.budget)."""

from odobench.commands.budget import main
from odobench.commands.common import run

if __name__ == "__main__":
    run(main)
