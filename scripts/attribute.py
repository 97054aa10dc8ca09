"""`odobench attribute` as a script (the job lives in odobench.commands.attribute)."""

from odobench.commands.attribute import main
from odobench.commands.common import run

if __name__ == "__main__":
    run(main)
