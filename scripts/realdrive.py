"""`odobench realdrive` as a script (the job lives in odobench.commands.realdrive)."""

from odobench.commands.common import run
from odobench.commands.realdrive import main

if __name__ == "__main__":
    run(main)
