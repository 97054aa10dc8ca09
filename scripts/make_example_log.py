"""`odobench example-log` as a script (the job lives in odobench.commands.example_log)."""

from odobench.commands.common import run
from odobench.commands.example_log import main

if __name__ == "__main__":
    run(main)
