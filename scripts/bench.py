"""`odobench bench` as a script (the job lives in odobench.commands.bench)."""

from odobench.commands.bench import main
from odobench.commands.common import run

if __name__ == "__main__":
    run(main)
