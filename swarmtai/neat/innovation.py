"""Historical markings (Stanley & Miikkulainen 2002, §3.1).

Every new connection gets the next innovation number and every new node the next node id. Within
one generation the same structural mutation gets the same numbers: adding the link ``a -> b``
twice yields one innovation; splitting the same connection twice yields the same node id and the
same two link innovations. :meth:`InnovationTracker.new_generation` forgets these coincidences.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class InnovationTracker:
    """The innovation counter, the node-id counter and this generation's mutations."""

    next_innovation: int
    next_node: int
    links: dict[tuple[int, int], int] = field(default_factory=dict)
    splits: dict[int, tuple[int, int, int]] = field(default_factory=dict)

    def link(self, src: int, dst: int) -> int:
        """Innovation number of a new link ``src -> dst`` (the same one within a generation)."""
        key = (src, dst)
        if key not in self.links:
            self.links[key] = self.next_innovation
            self.next_innovation += 1
        return self.links[key]

    def split(self, innovation: int) -> tuple[int, int, int]:
        """(node id, in-link innovation, out-link innovation) for splitting a connection."""
        if innovation not in self.splits:
            node = self.next_node
            self.next_node += 1
            self.splits[innovation] = (node, self.next_innovation, self.next_innovation + 1)
            self.next_innovation += 2
        return self.splits[innovation]

    def new_generation(self) -> None:
        self.links.clear()
        self.splits.clear()

    def to_dict(self) -> dict[str, Any]:
        return {
            "next_innovation": self.next_innovation,
            "next_node": self.next_node,
            "links": [[s, d, i] for (s, d), i in self.links.items()],
            "splits": [[c, *v] for c, v in self.splits.items()],
        }

    @classmethod
    def from_dict(cls, obj: dict[str, Any]) -> InnovationTracker:
        return cls(
            next_innovation=int(obj["next_innovation"]),
            next_node=int(obj["next_node"]),
            links={(int(s), int(d)): int(i) for s, d, i in obj["links"]},
            splits={int(c): (int(n), int(a), int(b)) for c, n, a, b in obj["splits"]},
        )
