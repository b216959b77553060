"""The paper's published Tables 3 (hard objects) and 4 (soft objects), transcribed.

Source: section 5 of Yufei Zhou, Zhongcan Li, Yanhui Li, Mingchao Zhu, "Neural network-based
variable stiffness impedance control for internal/external forces tracking of dual-arm
manipulators under uncertainties". The OCR text of both tables we worked from is damaged;
how each value was read:

- **Which block is which material.** The "Material" column is a merged cell whose labels the
  OCR moved. In Table 3 the label "Cardboard box" sits in the second block (its NNVSIC circle
  row) and the text lists "the plastic and cardboard boxes" in that order, and the first
  block has the large VDIC/VSIC overshoots that the text attributes to "a large box" (the
  0.2 m plastic cube): block 1 = plastic box, block 2 = cardboard box. In Table 4 the
  fragment "ge Method 1 35.5 ..." (spon-ge) heads block 1 and "Balloon" sits in block 2:
  block 1 = sponge, block 2 = balloon.
- **Table 3, plastic box, circle, NNVSIC**: the row reads only "47.11 161.48 3.45"
  (overshoot, IAE, RMSE); its settling time and steady-state error are lost (None).
- **Table 3, plastic box, rectangle, NNVSIC**: "1.44 4.2 <garbage> 2.88"; the garbage is a
  second OCR pass over the overshoot and IAE columns, in row order, where "2 14.57" follows
  "...222.68" (Method 3's IAE): the overshoot is 14.57; its IAE is lost (None).
- **Table 3, plastic box, rectangle, Method 3**: 42.43 and 222.68 are read from the main row.
- **Table 4, balloon, circle, Method 3**: the row is inside the garbage line,
  "Method 1 37.01 0.5 37.44 2..." in the third position with IAE 289.18 and RMSE 5.13 at the
  end of the line: (37.01, 0.5, 37.44, 289.18, 5.13). The label "Method 1" there is OCR noise
  (Method 1 is the row above it, 37.1 ...).
- Units as printed: settling time (s), steady-state error (N), overshoot (%), IAE (N s),
  RMSE (N). The paper's desired force is 40 N (Table 3) and 15 N (Table 4).

The paper's text also quotes numbers that match no table cell (a settling time of 3.52 s and
a steady-state error of about 4.5 N for the box of Fig. 14; "23.3 %, 29.8 s and 0.3 N" for
the soft objects); they are not used.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["METRIC_KEYS", "PAPER_TABLES", "PaperRow", "paper_row"]


@dataclass(frozen=True)
class PaperRow:
    """One row of Table 3 or 4 (None: lost in the OCR)."""

    settling_time_s: float | None
    steady_state_error_N: float | None
    overshoot_pct: float | None
    iae_Ns: float | None
    rmse_N: float | None


METRIC_KEYS = ("settling_time_s", "steady_state_error_N", "overshoot_pct", "iae_Ns", "rmse_N")
"""The five metrics, in the tables' column order."""

_R = PaperRow

PAPER_TABLES: dict[tuple[str, str, str], PaperRow] = {
    # Table 3: hard objects (f_d = 40 N)
    ("plastic", "circle", "cic"): _R(9.96, 51.0, 146.91, 584.98, 12.08),
    ("plastic", "circle", "vdic"): _R(4.05, 4.3, 78.19, 162.47, 3.96),
    ("plastic", "circle", "vsic"): _R(6.6, 4.5, 83.3, 172.04, 3.86),
    ("plastic", "circle", "nnvsic"): _R(None, None, 47.11, 161.48, 3.45),
    ("plastic", "rectangle", "cic"): _R(1.86, 34.0, 89.29, 449.8, 10.54),
    ("plastic", "rectangle", "vdic"): _R(4.19, 6.3, 19.81, 118.9, 3.27),
    ("plastic", "rectangle", "vsic"): _R(2.69, 7.3, 42.43, 222.68, 5.09),
    ("plastic", "rectangle", "nnvsic"): _R(1.44, 4.2, 14.57, None, 2.88),
    ("cardboard", "circle", "cic"): _R(3.22, 21.0, 74.43, 312.88, 5.84),
    ("cardboard", "circle", "vdic"): _R(3.13, 3.2, 31.76, 111.82, 2.85),
    ("cardboard", "circle", "vsic"): _R(2.2, 4.1, 45.66, 117.83, 2.82),
    ("cardboard", "circle", "nnvsic"): _R(2.02, 3.3, 21.01, 106.40, 2.62),
    ("cardboard", "rectangle", "cic"): _R(1.6, 30.7, 105.51, 812.5, 15.77),
    ("cardboard", "rectangle", "vdic"): _R(1.23, 5.7, 27.57, 100.04, 3.12),
    ("cardboard", "rectangle", "vsic"): _R(1.8, 5.5, 31.8, 113.38, 3.23),
    ("cardboard", "rectangle", "nnvsic"): _R(1.78, 3.2, 21.8, 87.11, 2.85),
    # Table 4: soft objects (f_d = 15 N)
    ("sponge", "circle", "cic"): _R(35.5, 2.1, 4.75, 148.6, 3.81),
    ("sponge", "circle", "vdic"): _R(34.4, 0.53, 30.72, 110.1, 2.92),
    ("sponge", "circle", "vsic"): _R(39.0, 0.7, 18.11, 106.0, 2.86),
    ("sponge", "circle", "nnvsic"): _R(13.9, 0.51, 18.0, 62.07, 2.58),
    ("sponge", "rectangle", "cic"): _R(38.0, 2.2, 8.25, 148.3, 3.88),
    ("sponge", "rectangle", "vdic"): _R(35.0, 0.33, 29.33, 103.5, 2.86),
    ("sponge", "rectangle", "vsic"): _R(35.0, 0.9, 23.61, 98.63, 2.73),
    ("sponge", "rectangle", "nnvsic"): _R(13.8, 0.39, 21.11, 65.83, 2.72),
    ("balloon", "circle", "cic"): _R(37.1, 1.1, 5.9, 253.15, 5.77),
    ("balloon", "circle", "vdic"): _R(14.2, 0.6, 57.54, 314.6, 5.82),
    ("balloon", "circle", "vsic"): _R(37.01, 0.5, 37.44, 289.18, 5.13),
    ("balloon", "circle", "nnvsic"): _R(12.35, 0.3, 19.76, 145.3, 4.39),
    ("balloon", "rectangle", "cic"): _R(38.2, 1.1, 4.56, 246.5, 6.25),
    ("balloon", "rectangle", "vdic"): _R(14.9, 0.5, 60.84, 326.12, 6.72),
    ("balloon", "rectangle", "vsic"): _R(15.03, 0.9, 44.88, 341.47, 6.55),
    ("balloon", "rectangle", "nnvsic"): _R(13.5, 0.2, 18.95, 175.0, 5.26),
}
"""(object, trajectory, method) -> the paper's row; methods as in modelgen.cycle_layout."""


def paper_row(obj: str, trajectory: str, method: str) -> PaperRow | None:
    """The paper's row of a case, or None when the paper has none (e.g. a variant)."""
    return PAPER_TABLES.get((obj, trajectory, method))
