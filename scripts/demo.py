"""`odobench demo` as a script (the job lives in odobench.commands.demo)."""

from odobench.commands.common import run
from odobench.commands.demo import main

if __name__ == "__main__":
    run(main)
