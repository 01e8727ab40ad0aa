"""The human hand's 16 parts in MANO's topology, by name.

MANO's thumb chain (CMC, MCP, IP joints) gives three thumb segments; they are
named like the fingers' phalanges (proximal, intermediate, distal) so every digit
has the same three names. Code names parts, never numbers them.
"""

from __future__ import annotations

DIGITS = ("thumb", "index", "middle", "ring", "little")
PHALANGES = ("proximal", "intermediate", "distal")
HUMAN_PARTS: tuple[str, ...] = ("palm",) + tuple(f"{d}_{p}" for d in DIGITS for p in PHALANGES)

assert len(HUMAN_PARTS) == 16
