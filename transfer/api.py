"""Package-level conveniences of ``transfer``: an object from the numbers a user knows.

:func:`make_column` is what ``scalegrasp plan --shape S --h-object-mm H --mu MU`` builds: the
cross-section of that height (:func:`transfer.column.section_from_height`) as a
:class:`transfer.column.Column` with friction coefficient ``mu`` (:meth:`Column.from_mu`).
"""

from __future__ import annotations

from transfer.column import Column, section_from_height


def make_column(
    shape: str,
    /,
    *,
    h_object_mm: float,
    mu: float,
    mass_kg: float = 0.04,
    length_mm: float = 100.0,
    surface: str = "",
) -> Column:
    """The column object of ``shape`` whose height on the table is ``h_object_mm``.

    Args:
        shape: ``circle``, ``hexagon``, ``triangle`` (regular) or ``rectangle`` / ``square``
            (a square section, as the dissertation's rectangular objects).
        h_object_mm: Height of the object on the table H_object [mm], > 0.
        mu: Friction coefficient finger-object mu = tan(alpha), > 0.
        mass_kg: Mass m_B [kg], > 0.
        length_mm: Length along the axis [mm], > 0.
        surface: Free label (``paper``, ``rubber``, ...), for reports.

    Returns:
        The object, friction angle ``alpha_deg = atan(mu)`` [deg].

    Raises:
        InvalidObject: Unknown shape (the message lists the valid ones) or a non-positive value.

    Examples:
        >>> from transfer import make_column
        >>> col = make_column("hexagon", h_object_mm=24.0, mu=0.4)
        >>> col.shape, round(col.h_object_mm, 6), round(col.alpha_deg, 2)
        ('hexagon', 24.0, 21.8)
        >>> round(col.circumference_mm, 2)         # 6 sides of 24 / sqrt(3) mm
        83.14
    """
    section = section_from_height(shape, h_object_mm)
    return Column.from_mu(section, mu, mass_kg=mass_kg, length_mm=length_mm, surface=surface)
