"""How a filter's seven σ's were chosen: Table 1's (untuned) or tuned on one of the datasets."""

from enum import StrEnum

from odobench.sim.datasets import Dataset


class Tuning(StrEnum):
    """A ``str`` (its value keys the sweeps' JSON and CSV: "none", "DSE", "DSA")."""

    NONE = "none"
    DSE = "DSE"
    DSA = "DSA"

    @property
    def dataset(self) -> Dataset | None:
        """The dataset tuned on; None for Table 1's σ's."""
        return None if self is Tuning.NONE else Dataset(self.value)

    @property
    def candidate(self) -> str:
        """The name in the comparison's results: "table1", "DSE-tuned", "DSA-tuned"."""
        return "table1" if self is Tuning.NONE else f"{self.value}-tuned"


OPTIMIZED = (Tuning.DSE, Tuning.DSA)  # the tunings that run an optimizer, in this order
