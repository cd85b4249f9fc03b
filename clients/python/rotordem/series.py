"""Result series as numpy arrays with units."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional

import numpy as np

__all__ = ["Series"]

# Column order of the result files (api/HDF5_LAYOUT.md); the server's JSON lists columns by
# name, so they are put back in this order, unknown ones after.
COLUMN_ORDER = ["t", "x", "y", "vx", "vy", "spin_angle", "spin_rate", "normal_force",
                "tangential_force", "penetration", "phase", "force_x", "force_y", "eccentricity"]


@dataclass
class Series:
    """One series of one speed (an element's orbit or Poincaré section, a pair's contact forces).

    Attributes:
        name: the element (orbit, poincare) or pair (``inner:outer``, contact-forces).
        kind: ``orbit``, ``poincare`` or ``contact-forces``.
        speed_index: k, the speed's index in run order.
        speed_rpm: the speed [rpm].
        columns: the column names in the file's order, ``t`` first (``t, x, y, vx, vy,
            spin_angle, spin_rate`` for an orbit).
        units: the unit of each column, same order (UDUNITS-2: ``s``, ``m``, ``m/s``, ``1``).
        data: a float64 array of shape (samples, len(columns)); integer columns (a contact's
            ``phase``) are converted exactly, JSON nulls (non-finite values) become NaN.
        codes: for code columns, the names of the codes (``phase``: separated, stick, slip).
        total: samples stored on the server for this series (``len(data)`` when the whole
            series was read with stride 1).
    """

    name: str
    kind: str
    speed_index: int
    speed_rpm: Optional[float]
    columns: List[str]
    units: List[str]
    data: "np.ndarray[Any, np.dtype[np.float64]]"
    codes: Dict[str, List[str]] = field(default_factory=dict)
    total: int = 0

    def __getitem__(self, column: str) -> "np.ndarray[Any, np.dtype[np.float64]]":
        """The samples of one column, e.g. ``series["x"]``."""
        try:
            return self.data[:, self.columns.index(column)]
        except ValueError:
            raise KeyError(f"no column {column!r}; columns: {', '.join(self.columns)}") from None

    def unit(self, column: str) -> str:
        """The unit of one column."""
        try:
            return self.units[self.columns.index(column)]
        except ValueError:
            raise KeyError(f"no column {column!r}; columns: {', '.join(self.columns)}") from None

    def __len__(self) -> int:
        return int(self.data.shape[0])

    def to_xarray(self) -> Any:
        """An ``xarray.Dataset`` over the dimension ``t`` (needs xarray installed).

        Every column but ``t`` becomes a variable with ``units`` and ``long_name`` attributes.
        """
        try:
            import xarray as xr
        except ImportError as e:  # pragma: no cover - depends on the machine
            raise ImportError("to_xarray() needs xarray (Debian: apt-get install "
                              "python3-xarray)") from e
        coords = {"t": ("t", self["t"], {"units": self.unit("t"), "long_name": "time"})} \
            if "t" in self.columns else {}
        variables = {}
        for i, c in enumerate(self.columns):
            if c == "t":
                continue
            attrs: Dict[str, Any] = {"units": self.units[i], "long_name": f"{c} of {self.name}"}
            if c in self.codes:
                attrs["flag_meanings"] = " ".join(self.codes[c])
                attrs["flag_values"] = list(range(len(self.codes[c])))
            variables[c] = ("t" if "t" in self.columns else "sample", self.data[:, i], attrs)
        return xr.Dataset(variables, coords=coords,
                          attrs={"name": self.name, "kind": self.kind,
                                 "speed_index": self.speed_index,
                                 "speed_rpm": np.nan if self.speed_rpm is None
                                 else self.speed_rpm})

    @classmethod
    def from_pages(cls, name: str, kind: str, speed_index: int, speed_rpm: Optional[float],
                   pages: List[Mapping[str, Any]]) -> "Series":
        """Joins the ``columns`` objects of successive slice responses of one series."""
        columns: List[str] = []
        units: List[str] = []
        codes: Dict[str, List[str]] = {}
        chunks: Dict[str, List[Any]] = {}
        total = 0
        for page in pages:
            total = int(page.get("total", total))
            for c, entry in page["columns"].items():
                if c not in chunks:
                    columns.append(c)
                    units.append(str(entry.get("unit", "")))
                    chunks[c] = []
                    if "codes" in entry:
                        codes[c] = [str(x) for x in entry["codes"]]
                chunks[c].extend(entry["values"])
        unit_of = dict(zip(columns, units))
        arrival = list(columns)
        columns.sort(key=lambda c: (COLUMN_ORDER.index(c) if c in COLUMN_ORDER
                                    else len(COLUMN_ORDER), arrival.index(c)))
        units = [unit_of[c] for c in columns]
        n = len(chunks[columns[0]]) if columns else 0
        data = np.empty((n, len(columns)), dtype=np.float64)
        for j, c in enumerate(columns):
            values = chunks[c]
            if len(values) != n:
                raise ValueError(f"column {c} has {len(values)} samples, {columns[0]} has {n}")
            data[:, j] = np.array([np.nan if v is None else v for v in values], dtype=np.float64)
        return cls(name, kind, speed_index, speed_rpm, columns, units, data, codes, total)
