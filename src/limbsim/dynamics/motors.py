"""A small motor catalogue and the choice of the smallest motor that covers a joint.

The default catalogue is seed 002 Table 2.16: the brushless micro-motors the
thesis picked (diameter, length, rotor inertia Ia). The thesis prints no rated
torque, only the torque I·α each motor was chosen to deliver ("Par mecánico"),
so that torque is taken as the motor's rating, peak and continuous alike (for a
size used on two joints, the larger of the two). A user catalogue is a CSV file
with the columns of :data:`CSV_COLUMNS`.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Motor", "THESIS_CATALOGUE", "read_catalogue", "smallest_motor", "CSV_COLUMNS"]

#: Columns of a catalogue CSV file (SI units, lengths in mm as in Table 2.16).
CSV_COLUMNS = ("name", "diameter_mm", "length_mm", "rotor_inertia", "peak_torque", "continuous_torque")


@dataclass(frozen=True)
class Motor:
    """One motor of a catalogue.

    Attributes
    ----------
    name : str
    diameter_mm, length_mm : float
        Size [mm]; "smallest" means smallest volume D²L.
    rotor_inertia : float
        Ia [kg·m²].
    peak_torque, continuous_torque : float
        Ratings [N·m]: the peak covers the joint's peak torque, the continuous its RMS torque.
    """

    name: str
    diameter_mm: float
    length_mm: float
    rotor_inertia: float
    peak_torque: float
    continuous_torque: float

    @property
    def volume(self) -> float:
        """D²·L [mm³] (proportional to the motor's volume)."""
        return self.diameter_mm**2 * self.length_mm


#: Seed 002 Table 2.16 (Ia printed in units of 1e-7 kg·m²; ratings = the thesis's "par mecánico").
THESIS_CATALOGUE: tuple[Motor, ...] = (
    Motor("D1.9xL5.5 (falange superior)", 1.9, 5.5, 0.00007e-7, 2.77241e-06, 2.77241e-06),
    Motor("D3xL8 (falange media)", 3.0, 8.0, 2e-4 * 1e-7, 1.32573e-05, 1.32573e-05),
    Motor("D5xL15 (falange inferior)", 5.0, 15.0, 0.002e-7, 6.2374e-05, 6.2374e-05),
    Motor("D15xL12 (palma, muñeca)", 15.0, 12.0, 0.09e-7, 0.022577115, 0.022577115),
    Motor("D15xL25 (antebrazo-pronación)", 15.0, 25.0, 2.2e-7, 0.001038405, 0.001038405),
    Motor("D22xL45.6 (antebrazo-flexión)", 22.0, 45.6, 2.7e-7, 0.3682802, 0.3682802),
    Motor("D24xL94.5 (brazo, hombro)", 24.0, 94.5, 5.7e-7, 2.5577084, 2.5577084),
)


def read_catalogue(path: str | Path) -> tuple[Motor, ...]:
    """Read a catalogue CSV with a header row naming :data:`CSV_COLUMNS`.

    Raises
    ------
    ValueError
        Naming the file, the row and the column of a missing or bad value.
    """
    path = Path(path)
    motors = []
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        missing = [c for c in CSV_COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise ValueError(f"{path}: catalogue columns missing: {missing} (need {list(CSV_COLUMNS)})")
        for row_number, row in enumerate(reader, start=2):
            values = {}
            for column in CSV_COLUMNS[1:]:
                try:
                    values[column] = float(row[column])
                except (TypeError, ValueError):
                    raise ValueError(f"{path}: row {row_number}, column {column!r}: not a number: "
                                     f"{row[column]!r}") from None
                too_small = values[column] < 0 if column == "rotor_inertia" else values[column] <= 0
                if too_small or values[column] != values[column]:
                    raise ValueError(f"{path}: row {row_number}, column {column!r} must be "
                                     f"{'>= 0' if column == 'rotor_inertia' else '> 0'}, got {values[column]}")
            motors.append(Motor(row["name"], **values))
    if not motors:
        raise ValueError(f"{path}: the catalogue has no motors")
    return tuple(motors)


def smallest_motor(peak_torque: float, rms_torque: float, catalogue=THESIS_CATALOGUE) -> Motor | None:
    """The smallest motor (by D²L) whose ratings cover a joint's peak and RMS torque, or None.

    Examples
    --------
    >>> smallest_motor(1e-5, 5e-6).name
    'D3xL8 (falange media)'
    >>> smallest_motor(10.0, 1.0) is None
    True
    """
    fits = [m for m in catalogue if m.peak_torque >= peak_torque and m.continuous_torque >= rms_torque]
    return min(fits, key=lambda m: m.volume) if fits else None
