r"""The design report an engineer signs: a datasheet (TOML) and a site in; per indexing schedule the
largest attitude-reference sigma that meets the target with a margin, the source that limits it
(the smallest headroom), its knife edges, the assumptions that decide it, and a nonlinear Monte
Carlo that confirms it or says loudly that it does not; out as JSON, Markdown and one HTML page,
the same bytes for the same inputs (``python -m gravalign report``).

Parts (private): ``_datasheet`` (the TOML format, its units and checks, the case it makes),
``_confirm`` (the nonlinear Monte Carlo of a design through the sweep engine), ``_report`` (the
report, its rendering and its files).

Examples
--------
>>> ds = load_datasheet('[gyro]\nbias_instability = "0.001 deg/h"\n[accelerometer]\nbias_instability = "10 ug"\n')
>>> round(ds.get("accelerometer", "bias_instability") / 1e-5, 3)  # mGal: 10 micro-g
9.807
"""

from gravalign.report._confirm import confirm_design
from gravalign.report._datasheet import FIELDS, Datasheet, datasheet_case, load_datasheet, parse_quantity
from gravalign.report._report import (
    DEFAULT_SCHEDULES,
    EXAMPLE,
    FORMAT,
    DesignReport,
    design_report,
    example_report,
    write_report,
)

__all__ = [
    "DEFAULT_SCHEDULES",
    "EXAMPLE",
    "FIELDS",
    "FORMAT",
    "Datasheet",
    "confirm_design",
    "DesignReport",
    "datasheet_case",
    "design_report",
    "example_report",
    "load_datasheet",
    "parse_quantity",
    "write_report",
]
