"""`odobench datasets` as a script (the job lives in odobench.commands.datasets)."""

from odobench.commands.common import run
from odobench.commands.datasets import main

if __name__ == "__main__":
    run(main)
