"""What every scene class shares: a plain-data round trip and validated copies."""

from __future__ import annotations

import math
from dataclasses import asdict, replace
from typing import Any, TypeVar

from granwave.core.law import ContactLaw
from granwave.core.material import Material
from granwave.core.wall import Wall, check_wall, wall_from_data

S = TypeVar("S", bound="SceneData")

# thermo lines a run prints when the command line or the demo chooses its thermo interval
THERMO_LINES = 200


def thermo_every(steps: int, lines: int = THERMO_LINES) -> int:
    """Steps between thermo lines for a run of ``steps`` to print about ``lines`` of them."""
    return max(1, round(steps / lines))


class SceneData:
    """Mixin for a frozen scene dataclass with ``material``, ``model``, ``pag_form``,
    ``striker_radius``, ``striker_material`` and ``wall`` fields.

    Its ``__post_init__`` validates (with :meth:`_check_striker_body` for a striker and
    :func:`granwave.core.wall.check_wall`); the other methods derive the law and the striker's
    material and move between the scene and plain data.
    """

    material: Material
    model: str
    pag_form: str
    striker_radius: float | None
    striker_material: Material | None
    wall: Wall

    def _check_striker_body(self) -> None:
        """A striker's own radius and material, where given: a radius > 0 (m), a Material."""
        rs = self.striker_radius
        if rs is not None and (isinstance(rs, bool) or not 0 < rs < math.inf):
            raise ValueError(f"striker_radius must be > 0 (m), got {rs}")
        if self.striker_material is not None and not isinstance(self.striker_material,
                                                                Material):
            raise ValueError(f"striker_material must be a Material, got "
                             f"{self.striker_material!r}")

    def _check_wall(self) -> None:
        """The wall: None, ``"rigid"`` or a Material (:func:`granwave.core.wall.check_wall`)."""
        check_wall(self.wall)

    @property
    def striker_mat(self) -> Material:
        """The striker's material: ``striker_material``, or the beads'."""
        return self.material if self.striker_material is None else self.striker_material

    def law(self) -> ContactLaw:
        """The contact law of the scene's beads."""
        return self.material.law(self.model, self.pag_form)

    def to_dict(self) -> dict[str, Any]:
        """All parameters, as plain data (for storing with results).

        ``adaptive`` (the adaptive step) is left out when False and ``wall`` when None, their
        defaults, so that what such a scene stores is what it stored before the options existed.
        """
        data = asdict(self)  # type: ignore[call-overload]
        if data.get("adaptive") is False:
            del data["adaptive"]
        if data.get("wall", "") is None:
            del data["wall"]
        return data

    @classmethod
    def from_dict(cls: type[S], data: dict[str, Any]) -> S:
        """Inverse of :meth:`to_dict` (validated again)."""
        data = dict(data)
        data["material"] = Material(**data.get("material", {}))
        if isinstance(data.get("striker_material"), dict):
            data["striker_material"] = Material(**data["striker_material"])
        if "wall" in data:
            data["wall"] = wall_from_data(data["wall"])
        return cls(**data)

    def with_thermo_lines(self: S, lines: int = THERMO_LINES) -> S:
        """A copy whose run prints about ``lines`` thermo lines (:func:`thermo_every`)."""
        return self.with_(thermo_every=thermo_every(self.steps, lines))  # type: ignore[attr-defined]

    def with_(self: S, **changes: Any) -> S:
        """A copy with some parameters changed (validated again)."""
        return replace(self, **changes)  # type: ignore[type-var]
