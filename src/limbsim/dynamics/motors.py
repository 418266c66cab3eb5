"""A small motor and gear catalogue, and the choice of the smallest motor that covers a joint.

The default catalogue is seed 002 Table 2.16: the brushless micro-motors the
thesis picked (diameter, length, rotor inertia Ia) from the Faulhaber catalogue
(its reference [30]). The thesis prints no rated torque, only the torque I·α each
motor was chosen to deliver ("Par mecánico"), so that torque is taken as the motor's
rating, peak and continuous alike (for a size used on two joints, the larger of the
two). A user catalogue is a CSV file with the columns of :data:`CSV_COLUMNS` (and,
for drive-train sizing, those of :data:`ELECTRICAL_COLUMNS`).

For drive-train sizing (:mod:`limbsim.dynamics.drive_sizing`) each motor also has
electrical data: torque constant, resistance, inductance, nominal voltage, peak and
continuous (thermal) current, top speed. Where a datasheet gives them they are its
(``Motor.source`` cites it); the thesis prints none, so for the other sizes they are
ASSUMED (``Motor.assumed``) by one rule, anchored on the one datasheet that matches a
Table 2.16 size (Faulhaber 0308 B, whose rated torque 0.013 mNm is Table 2.16's
1.33e-5 N·m): rated torque = Table 2.16's, stall torque = 2 × rated (0308 B: 0.026 vs
0.013 mNm), nominal voltage and no-load speed of the size class, hence
K_t = U_N / ω_0, R = K_t U_N / M_stall, I_cont = M_rated / K_t, I_peak = U_N / R.

:data:`GEARS` holds direct drive, planetary gearheads and self-locking worm gears
(ratio, forward and backward efficiency; sources per entry).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

from ..models.drive_train import DriveTrain

__all__ = ["Motor", "Gear", "THESIS_CATALOGUE", "DRIVE_CATALOGUE", "GEARS", "read_catalogue", "smallest_motor",
           "CSV_COLUMNS", "ELECTRICAL_COLUMNS", "worm_gear"]

#: Columns of a catalogue CSV file (SI units, lengths in mm as in Table 2.16).
CSV_COLUMNS = ("name", "diameter_mm", "length_mm", "rotor_inertia", "peak_torque", "continuous_torque")
#: Optional columns of a catalogue CSV file, needed by drive-train sizing (SI: N·m/A, Ω, H, V, A, rad/s).
ELECTRICAL_COLUMNS = ("torque_constant", "resistance", "inductance", "nominal_voltage", "peak_current",
                      "continuous_current", "max_speed")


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
    torque_constant, resistance, inductance : float
        K_t [N·m/A], terminal resistance [Ω], inductance [H]; NaN when unknown.
    nominal_voltage, peak_current, continuous_current : float
        [V], [A] (peak), [A] (thermal rating); NaN when unknown.
    max_speed : float
        Largest speed [rad/s]; NaN when unknown.
    source : str
        Where the electrical data come from.
    assumed : bool
        True when the electrical data are assumed (module docstring), not a datasheet's.
    """

    name: str
    diameter_mm: float
    length_mm: float
    rotor_inertia: float
    peak_torque: float
    continuous_torque: float
    torque_constant: float = math.nan
    resistance: float = math.nan
    inductance: float = 0.0
    nominal_voltage: float = math.nan
    peak_current: float = math.nan
    continuous_current: float = math.nan
    max_speed: float = math.nan
    source: str = ""
    assumed: bool = False

    @property
    def electrical(self) -> bool:
        """True when the motor has the electrical data drive-train sizing needs."""
        return all(math.isfinite(v) for v in (self.torque_constant, self.resistance, self.nominal_voltage,
                                               self.peak_current, self.continuous_current))

    def drive_train(self, gear: "Gear") -> DriveTrain:
        """This motor through `gear` as a :class:`~limbsim.models.drive_train.DriveTrain`.

        Examples
        --------
        >>> d = DRIVE_CATALOGUE[1].drive_train(GEARS[0])
        >>> d.motor, d.ratio, d.voltage_limit
        ('Faulhaber 0308 H 003 B', 1.0, 3.0)
        """
        speed = self.max_speed if math.isfinite(self.max_speed) else math.inf
        return DriveTrain(
            torque_constant=self.torque_constant, resistance=self.resistance, inductance=self.inductance,
            rotor_inertia=self.rotor_inertia, voltage_limit=self.nominal_voltage, current_limit=self.peak_current,
            continuous_current=self.continuous_current, speed_limit=speed, ratio=gear.ratio,
            efficiency=gear.efficiency, efficiency_backward=gear.efficiency_backward,
            motor=self.name, gear=gear.name, source=f"{self.source}; gear: {gear.source}")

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


_RPM = 2 * math.pi / 60  # rad/s per rpm
_DATASHEET_0308 = ("Faulhaber datasheet 'Brushless DC-Servomotors, Series 0308 ... B', edition 2020-02-18, "
                   "0308 H 003 B (https://5dok.net/document/qvl1l93r-brushless-dc-servomotors.html)")
_DATASHEET_3564 = ("Faulhaber datasheet 'Brushless DC-Servomotors 47,1 mNm, Series 3564 ... B', 3564 K 024 B "
                   "(https://paperzz.com/doc/7763922/47-1-mnm-brushless-dc)")


def _assumed(motor: Motor, voltage: float, no_load_rpm: float) -> Motor:
    """A Table 2.16 size with electrical data by the module docstring's rule (ASSUMED, not a datasheet)."""
    kt = voltage / (no_load_rpm * _RPM)
    stall = 2.0 * motor.peak_torque
    resistance = kt * voltage / stall
    return Motor(motor.name, motor.diameter_mm, motor.length_mm, motor.rotor_inertia, motor.peak_torque,
                 motor.continuous_torque, torque_constant=kt, resistance=resistance, nominal_voltage=voltage,
                 peak_current=voltage / resistance, continuous_current=motor.continuous_torque / kt,
                 max_speed=1.5 * no_load_rpm * _RPM, assumed=True,
                 source=(f"ASSUMED: rated torque from seed 002 Table 2.16, stall = 2 x rated, U_N = {voltage:g} V, "
                         f"n_0 = {no_load_rpm:g} rpm, top speed 1.5 n_0"))


#: Motors with electrical data for drive-train sizing: the Table 2.16 sizes (the 0308 B from its
#: datasheet, the others ASSUMED by the module docstring's rule: 3 V and 60 000 rpm for Ø ≤ 5 mm as the
#: 0308 B's 61 000 rpm, 12 V and 10 000 rpm above) and one larger datasheet motor.
DRIVE_CATALOGUE: tuple[Motor, ...] = (
    _assumed(THESIS_CATALOGUE[0], 3.0, 60000.0),
    Motor("Faulhaber 0308 H 003 B", 3.0, 8.0, 2e-11, 2.6e-5, 1.3e-5, torque_constant=3.2e-4, resistance=34.0,
          inductance=60e-6, nominal_voltage=3.0, peak_current=3.0 / 34.0, continuous_current=0.056,
          max_speed=96000 * _RPM, source=_DATASHEET_0308),
    _assumed(THESIS_CATALOGUE[2], 3.0, 60000.0),
    _assumed(THESIS_CATALOGUE[3], 12.0, 10000.0),
    _assumed(THESIS_CATALOGUE[4], 12.0, 10000.0),
    _assumed(THESIS_CATALOGUE[5], 12.0, 10000.0),
    _assumed(THESIS_CATALOGUE[6], 12.0, 10000.0),
    Motor("Faulhaber 3564 K 024 B", 35.0, 64.0, 34e-7, 0.371, 0.044, torque_constant=0.02012, resistance=1.2,
          inductance=194e-6, nominal_voltage=24.0, peak_current=20.0, continuous_current=2.50,
          max_speed=27000 * _RPM, source=_DATASHEET_3564),
)


@dataclass(frozen=True)
class Gear:
    """A transmission of the catalogue.

    Attributes
    ----------
    name : str
    ratio : float
        Motor speed / joint speed.
    efficiency, efficiency_backward : float
        Forward η_f and backward η_b (≤ 0: self-locking).
    source : str
    """

    name: str
    ratio: float
    efficiency: float
    efficiency_backward: float
    source: str

    @property
    def back_drivable(self) -> bool:
        """True when the load can turn the motor (η_b > 0)."""
        return self.efficiency_backward > 0


def worm_gear(ratio: float, lead_angle_deg: float, friction: float) -> Gear:
    """A worm (or lead-screw) stage from its lead angle λ and friction coefficient μ.

    ``η_f = tan λ / tan(λ + ρ)``, ``η_b = tan(λ − ρ) / tan λ`` with ρ = atan μ (Shigley's
    *Mechanical Engineering Design*, worm-gear and power-screw efficiency): self-locking
    (η_b ≤ 0) when λ ≤ ρ.

    Examples
    --------
    >>> g = worm_gear(20.0, 4.0, 0.1)
    >>> round(g.efficiency, 3), round(g.efficiency_backward, 3)
    (0.409, -0.427)
    """
    lam, rho = math.radians(lead_angle_deg), math.atan(friction)
    return Gear(f"worm {ratio:g}:1 (lead {lead_angle_deg:g} deg, mu {friction:g})", ratio,
                math.tan(lam) / math.tan(lam + rho), math.tan(lam - rho) / math.tan(lam),
                "ASSUMED geometry; efficiencies by Shigley's worm formula")


def _planetary(stages: int) -> Gear:
    # 0.9 per stage: Faulhaber's FAQ gives 70 % for its 3-stage 16/7 43:1 head (0.9³ = 0.73); ASSUMED otherwise.
    return Gear(f"planetary {4**stages}:1 ({stages} stages)", 4.0**stages, 0.9**stages, 0.9**stages,
                "ASSUMED 4:1 and 0.9 per stage (Faulhaber gearhead FAQ: 16/7 43:1, 3 stages, 70 %, "
                "https://www.faulhaber.com/en/support/gearheads/gearhead-faq/)")


def _series(first: Gear, second: Gear) -> Gear:
    return Gear(f"{first.name} + {second.name}", first.ratio * second.ratio, first.efficiency * second.efficiency,
                first.efficiency_backward * second.efficiency_backward, f"{first.source}; {second.source}")


_WORM = worm_gear(20.0, 4.0, 0.1)
#: Direct drive, planetary heads of 1-6 stages, and a self-locking worm alone or after a planetary head.
GEARS: tuple[Gear, ...] = (
    Gear("direct", 1.0, 1.0, 1.0, "no gear"),
    *(_planetary(k) for k in range(1, 7)),
    _WORM,
    *(_series(_planetary(k), _WORM) for k in range(1, 5)),
)


def read_catalogue(path: str | Path) -> tuple[Motor, ...]:
    """Read a catalogue CSV with a header row naming :data:`CSV_COLUMNS` (and, optionally, the
    :data:`ELECTRICAL_COLUMNS` drive-train sizing needs, and a ``source`` column).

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
        optional = [c for c in ELECTRICAL_COLUMNS if c in (reader.fieldnames or [])]
        for row_number, row in enumerate(reader, start=2):
            values = {}
            for column in (*CSV_COLUMNS[1:], *optional):
                try:
                    values[column] = float(row[column])
                except (TypeError, ValueError):
                    raise ValueError(f"{path}: row {row_number}, column {column!r}: not a number: "
                                     f"{row[column]!r}") from None
                zero_ok = column in ("rotor_inertia", "inductance")
                too_small = values[column] < 0 if zero_ok else values[column] <= 0
                if too_small or not math.isfinite(values[column]):
                    raise ValueError(f"{path}: row {row_number}, column {column!r} must be finite and "
                                     f"{'>= 0' if zero_ok else '> 0'}, got {values[column]}")
            motors.append(Motor(row["name"], **values, source=row.get("source") or f"{path.name}, row {row_number}"))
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
