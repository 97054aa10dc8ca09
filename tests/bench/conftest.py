"""The benchmark harness (scripts/bench) is a developer tool, not part of the installed
package: its tests import it as the package ``bench`` from scripts/."""

import sys
from pathlib import Path

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"
if str(SCRIPTS) not in sys.path:
    sys.path.insert(0, str(SCRIPTS))
